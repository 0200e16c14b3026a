# The Python module: package `sdfcloth` (python/package/sdfcloth/: __init__.py, type stubs; not
# python/sdfcloth/, which would shadow the built package for scripts in python/) around the pybind11
# extension sdfcloth._core (python/src/, one unit per library module).
#
# Build tree: ${CMAKE_BINARY_DIR}/python/sdfcloth/ holds the package, so
#   PYTHONPATH=build/python /usr/bin/python3 -c "import sdfcloth"
# works. `cmake --install` puts it in SDFCLOTH_PYTHON_INSTALL_DIR under the prefix.

if(NOT Python3_FOUND OR NOT Python3_Development_FOUND)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
endif()
if(NOT pybind11_FOUND)
  find_package(pybind11 CONFIG REQUIRED)
endif()

pybind11_add_module(sdfcloth_python MODULE
  src/module.cpp
  src/errors.cpp
  src/mesh.cpp
  src/grid.cpp
  src/scene.cpp
  src/simulation.cpp)
target_link_libraries(sdfcloth_python PRIVATE sdfcloth::sdfcloth)
target_compile_options(sdfcloth_python PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)

set(SDFCLOTH_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/sdfcloth)
set_target_properties(sdfcloth_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SDFCLOTH_PYTHON_PACKAGE_DIR})

# The pure-Python part of the package, copied beside the extension (again whenever it changes).
set(_sdfcloth_py_files __init__.py __init__.pyi py.typed)
foreach(_f ${_sdfcloth_py_files})
  configure_file(package/sdfcloth/${_f} ${SDFCLOTH_PYTHON_PACKAGE_DIR}/${_f} COPYONLY)
endforeach()

# Install: <prefix>/<the interpreter's site-packages relative to its own prefix>, e.g.
# lib/python3/dist-packages on Debian.
if(NOT DEFINED CACHE{SDFCLOTH_PYTHON_INSTALL_DIR})
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sys; print(sys.prefix)"
                  OUTPUT_VARIABLE _py_prefix OUTPUT_STRIP_TRAILING_WHITESPACE)
  file(RELATIVE_PATH _py_rel "${_py_prefix}" "${Python3_SITEARCH}")
  if(_py_rel MATCHES "^\\.\\." OR IS_ABSOLUTE "${_py_rel}" OR _py_rel STREQUAL "")
    set(_py_rel lib/python3/dist-packages)
  endif()
  set(SDFCLOTH_PYTHON_INSTALL_DIR "${_py_rel}" CACHE STRING
      "Where `cmake --install` puts the sdfcloth package, relative to the prefix")
endif()
# The installed extension finds libsdfcloth in <prefix>/<libdir>.
file(RELATIVE_PATH _py_to_lib "/p/${SDFCLOTH_PYTHON_INSTALL_DIR}/sdfcloth" "/p/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(sdfcloth_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_py_to_lib}")
install(TARGETS sdfcloth_python LIBRARY DESTINATION ${SDFCLOTH_PYTHON_INSTALL_DIR}/sdfcloth)
foreach(_f ${_sdfcloth_py_files})
  install(FILES package/sdfcloth/${_f} DESTINATION ${SDFCLOTH_PYTHON_INSTALL_DIR}/sdfcloth)
endforeach()

# pytest, label "python", run by ctest (tools/test.sh), from the build tree. The tests find the CLI and the build
# through SDFCLOTH_BUILD_DIR, the data through SDFCLOTH_SOURCE_DIR.
if(SDFCLOTH_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE _py_test_deps OUTPUT_QUIET ERROR_QUIET)
  if(_py_test_deps EQUAL 0)
    add_test(NAME python.pytest
             COMMAND ${Python3_EXECUTABLE} -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/tests -q -p no:cacheprovider
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.pytest PROPERTIES
      LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SDFCLOTH_BUILD_DIR=${CMAKE_BINARY_DIR};SDFCLOTH_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
    add_test(NAME python.install
             COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_BINARY_DIR}/python-install-test
                     -DPYTHON=${Python3_EXECUTABLE} -DINSTALL_DIR=${SDFCLOTH_PYTHON_INSTALL_DIR}
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_install_check.cmake)
    set_tests_properties(python.install PROPERTIES LABELS "python;install")
  else()
    message(WARNING "sdfcloth: ${Python3_EXECUTABLE} lacks pytest or numpy "
                    "(apt-get install python3-pytest python3-numpy): Python tests not registered")
  endif()
endif()
