# Checks that no libsdfcloth module includes a module above it. The order is read from
# docs/ARCHITECTURE.md, from its one line that starts "Layers, lowest first:" and names the
# modules in backticks, so the page and the build cannot disagree. A module may include itself
# and any module before it; every folder under libsdfcloth/include/sdfcloth and
# libsdfcloth/src must be in the list. Public includes are <sdfcloth/MODULE/...>, private ones
# "MODULE/..." (headers under libsdfcloth/src).
#
# cmake -DSOURCE_DIR=<repository root> [-DEXTRA_FILE=<file> -DEXTRA_MODULE=<module>]
#       -P cmake/CheckLayers.cmake
#   EXTRA_FILE is checked as if it were in EXTRA_MODULE (how the test shows the check fails).
# Fails (a fatal error) naming each file and include that breaks the order.

cmake_minimum_required(VERSION 3.16)

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "CheckLayers: pass -DSOURCE_DIR=<repository root>")
endif()
include("${CMAKE_CURRENT_LIST_DIR}/SdfclothLayers.cmake")
sdfcloth_read_layers("${SOURCE_DIR}/docs/ARCHITECTURE.md" _layers)

set(_lib "${SOURCE_DIR}/libsdfcloth")
file(GLOB _dirs LIST_DIRECTORIES true "${_lib}/include/sdfcloth/*" "${_lib}/src/*")
set(_errors "")
foreach(_d IN LISTS _dirs)
  if(IS_DIRECTORY "${_d}")
    get_filename_component(_m "${_d}" NAME)
    if(NOT _m IN_LIST _layers)
      string(APPEND _errors "\n  ${_d}: module '${_m}' is not in the layer line of docs/ARCHITECTURE.md")
    endif()
  endif()
endforeach()

# check_file(<file> <module>): appends to _errors every include of a module above <module>.
function(check_file file module)
  list(FIND _layers "${module}" _own)
  file(STRINGS "${file}" _incs ENCODING UTF-8 REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(_inc IN LISTS _incs)
    set(_target "")
    if(_inc MATCHES "[<\"][^>\"]*[.][.]/")
      # A path that climbs ("../scene/x.h") reaches any folder, whatever the include tree.
      string(APPEND _errors "\n  ${file}: ${_inc}: a relative include that climbs out of its folder (include <sdfcloth/MODULE/...> or \"MODULE/...\")")
      continue()
    endif()
    if(_inc MATCHES "<sdfcloth/([a-z_]+)/")
      set(_target "${CMAKE_MATCH_1}")
    elseif(_inc MATCHES "\"([a-z_]+)/")
      set(_target "${CMAKE_MATCH_1}")
    endif()
    if(_target STREQUAL "")
      continue()
    endif()
    list(FIND _layers "${_target}" _at)
    if(_at EQUAL -1)
      string(APPEND _errors "\n  ${file}: ${_inc}: '${_target}' is not a module of the layer line")
    elseif(_at GREATER _own)
      string(APPEND _errors "\n  ${file}: ${_inc}: '${module}' may not include '${_target}', which is above it")
    endif()
  endforeach()
  set(_errors "${_errors}" PARENT_SCOPE)
endfunction()

foreach(_m IN LISTS _layers)
  file(GLOB_RECURSE _files "${_lib}/include/sdfcloth/${_m}/*" "${_lib}/src/${_m}/*")
  foreach(_f IN LISTS _files)
    check_file("${_f}" "${_m}")
  endforeach()
endforeach()
if(EXTRA_FILE)
  check_file("${EXTRA_FILE}" "${EXTRA_MODULE}")
endif()

if(NOT _errors STREQUAL "")
  list(JOIN _layers " -> " _order)
  message(FATAL_ERROR "libsdfcloth's layers (${_order}) are broken:${_errors}")
endif()
