# The stability suite (docs/robustness.md): one ctest test per case of
# cases.json, each `sdfcloth robustness cases.json --case NAME`, label "hard" (plus "shared"
# for the cases that bake a team mesh: they exit 77, reported as skipped, when
# ../shared/data/meshes is missing). Reports go to <build>/hard/<case>/robustness.md.
set(HARD_CASES ${CMAKE_CURRENT_SOURCE_DIR}/cases.json)
# The long run is the one case allowed past ~15 s (docs/robustness.md gives its time).
sdfcloth_add_robustness_cases(hard ${HARD_CASES} TIMEOUT 300 LONG "long" LONG_TIMEOUT 1800)

# The suite cannot pass silently: two cases built to fail (the velocity response, which has no
# continuous sweep, at 50 m/s onto a 2 mm plate: tunneling; a cone tip against vertex contacts
# only: penetration) must make the runner exit 1 (not 0, not 2) and report both failures.
add_test(NAME hard.runner_fails_on_a_failing_case
  COMMAND bash -c "'$<TARGET_FILE:sdfcloth_cli>' robustness '${CMAKE_CURRENT_SOURCE_DIR}/must-fail.json' -o '${PROJECT_BINARY_DIR}/hard/must-fail' --quiet; rc=$?; \
test $rc -eq 1 || { echo \"expected exit 1, got $rc\"; exit 1; }; \
test $(grep -c '\\*\\*FAIL\\*\\*' '${PROJECT_BINARY_DIR}/hard/must-fail/robustness.md') -eq 2 && \
grep -q 'impact-50-velocity,.*through the solid' '${PROJECT_BINARY_DIR}/hard/must-fail/robustness.csv' && \
grep -q 'cone-tip-vertex,.*penetration .* mm > bound' '${PROJECT_BINARY_DIR}/hard/must-fail/robustness.csv'")
set_tests_properties(hard.runner_fails_on_a_failing_case PROPERTIES LABELS hard TIMEOUT 300)

# A bad case file is exit 2 with a message naming the file and the key.
add_test(NAME hard.runner_refuses_a_bad_case_file
  COMMAND bash -c "d='${PROJECT_BINARY_DIR}/hard/bad-cases'; rm -rf \"$d\"; mkdir -p \"$d\"; \
printf '{\"cases\": [{\"name\": \"x\", \"what\": \"w\", \"scene\": \"${CMAKE_CURRENT_SOURCE_DIR}/scenes/plate-1vox.json\", \"kind\": \"resting\", \"thresholds\": {\"drift_percent\": 5}}]}' > \"$d/over.json\"; \
printf '{\"cases\": [{\"name\": \"x\", \"what\": \"w\", \"scene\": \"${CMAKE_CURRENT_SOURCE_DIR}/scenes/plate-1vox.json\", \"kind\": \"resting\", \"windws\": {}}]}' > \"$d/typo.json\"; \
for f in over typo; do out=$('$<TARGET_FILE:sdfcloth_cli>' robustness \"$d/$f.json\" -o \"$d/out\" 2>&1); rc=$?; echo \"$f: rc $rc: $out\"; test $rc -eq 2 || exit 1; done; \
'$<TARGET_FILE:sdfcloth_cli>' robustness \"$d/over.json\" -o \"$d/out\" 2>&1 | grep -q 'over.json: cases\\[0\\].thresholds.drift_percent: overrides a default without a reason' && \
'$<TARGET_FILE:sdfcloth_cli>' robustness \"$d/typo.json\" -o \"$d/out\" 2>&1 | grep -q 'typo.json: cases\\[0\\].windws: unknown key'")
set_tests_properties(hard.runner_refuses_a_bad_case_file PROPERTIES LABELS hard TIMEOUT 60)

# --doc is checked before any case runs: a page that cannot take the table (missing, or without
# the markers) is refused at once, with its name, before the report folder is made (it used to fail
# after the whole suite had run, losing the run).
add_test(NAME hard.runner_checks_the_doc_page_first
  COMMAND bash -c "d='${PROJECT_BINARY_DIR}/hard/bad-doc'; rm -rf \"$d\"; mkdir -p \"$d\"; echo 'no markers here' > \"$d/page.md\"; \
out=$('$<TARGET_FILE:sdfcloth_cli>' robustness '${HARD_CASES}' --case single-triangle -o \"$d/out\" --quiet --doc \"$d/missing.md\" 2>&1); rc=$?; \
echo \"missing: rc $rc: $out\"; test $rc -ne 0 && echo \"$out\" | grep -q 'missing.md: --doc: cannot read the page' || exit 1; \
out=$('$<TARGET_FILE:sdfcloth_cli>' robustness '${HARD_CASES}' --case single-triangle -o \"$d/out\" --quiet --doc \"$d/page.md\" 2>&1); rc=$?; \
echo \"no markers: rc $rc: $out\"; test $rc -ne 0 && echo \"$out\" | grep -q 'page.md: --doc: the page has no' || exit 1; \
test ! -e \"$d/out\" || { echo 'a case ran: the report folder exists'; exit 1; }; \
grep -qx 'no markers here' \"$d/page.md\"")
set_tests_properties(hard.runner_checks_the_doc_page_first PROPERTIES LABELS hard TIMEOUT 60)
