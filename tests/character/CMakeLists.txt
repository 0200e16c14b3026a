# The character suite (docs/robustness.md, "Characters"): cases.json, written by make_cases.py.
# ctest runs its slice (the cases labelled "slice": every case kind, one resolution) as
# `character.<case>`, label "character" (plus "shared" for the cases that bake a team mesh: they
# exit 77, reported as skipped, when ../shared/data/meshes is missing). The whole suite is one
# command: `sdfcloth robustness tests/character/cases.json -o build/character --doc docs/robustness.md --doc-section characters`.
sdfcloth_add_robustness_cases(character ${CMAKE_CURRENT_SOURCE_DIR}/cases.json TIMEOUT 900 ONLY slice)
