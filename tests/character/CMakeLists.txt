# The character suite (docs/robustness.md, "Characters"): cases.json, written by make_cases.py.
# ctest runs its slice (the cases labelled "slice": every case kind, one resolution) as
# `character.<case>`, label "character" (plus "shared" for the cases that bake a team mesh: they
# exit 77, reported as skipped, when ../shared/data/meshes is missing). The whole suite is one
# command: `sdfcloth robustness tests/character/cases.json -o build/character --doc docs/robustness.md --doc-section characters`.
set(CHARACTER_CASES ${CMAKE_CURRENT_SOURCE_DIR}/cases.json)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/character)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CHARACTER_CASES})
file(READ ${CHARACTER_CASES} _json)
string(JSON _n LENGTH ${_json} cases)
math(EXPR _last "${_n} - 1")
foreach(i RANGE ${_last})
  string(JSON _name GET ${_json} cases ${i} name)
  string(JSON _case_labels ERROR_VARIABLE _no_labels GET ${_json} cases ${i} labels)
  if(_no_labels OR NOT _case_labels MATCHES "slice")
    continue()
  endif()
  set(_labels character)
  if(_case_labels MATCHES "shared")
    list(APPEND _labels shared)
  endif()
  add_test(NAME character.${_name}
    COMMAND $<TARGET_FILE:sdfcloth_cli> robustness ${CHARACTER_CASES} --case ${_name} -o ${PROJECT_BINARY_DIR}/character/${_name} --quiet)
  set_tests_properties(character.${_name} PROPERTIES LABELS "${_labels}" SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()
