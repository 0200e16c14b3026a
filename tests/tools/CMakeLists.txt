sdfcloth_add_test(test_sdfbake_cli test_sdfbake_cli.cpp)
target_compile_definitions(test_sdfbake_cli PRIVATE SDFBAKE_EXE="$<TARGET_FILE:sdfbake>")
add_dependencies(test_sdfbake_cli sdfbake)
include(${CMAKE_CURRENT_SOURCE_DIR}/sdfcloth_cli.cmake)

# The picture README's quick start draws: a short run, then tools/plot/render_run.py with
# Debian's python3 (matplotlib from python3-matplotlib).
find_program(SDFCLOTH_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SDFCLOTH_DEBIAN_PYTHON)
  add_test(NAME tools.render_run_picture
    COMMAND bash -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/render-run' && \
'$<TARGET_FILE:sdfcloth_cli>' simulate '${PROJECT_SOURCE_DIR}/data/scenes/hang.json' -o '${CMAKE_CURRENT_BINARY_DIR}/render-run' --frames 6 --quiet --overwrite && \
'${SDFCLOTH_DEBIAN_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/plot/render_run.py' '${CMAKE_CURRENT_BINARY_DIR}/render-run' && \
test -s '${CMAKE_CURRENT_BINARY_DIR}/render-run/run.png' && \
! '${SDFCLOTH_DEBIAN_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/plot/render_run.py' '${CMAKE_CURRENT_BINARY_DIR}/no-such-run'")
  set_tests_properties(tools.render_run_picture PROPERTIES LABELS unit TIMEOUT 120)
  # A PLY run: the last frame by number (frame.10000 after frame.5000, not before as text
  # sorts), read from the binary PLY with the run's vertex and triangle counts.
  add_test(NAME tools.render_run_ply
    COMMAND bash -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/render-ply' && \
'$<TARGET_FILE:sdfcloth_cli>' simulate '${PROJECT_SOURCE_DIR}/data/scenes/hang.json' -o '${CMAKE_CURRENT_BINARY_DIR}/render-ply' --frames 4 --format ply --quiet && \
cd '${CMAKE_CURRENT_BINARY_DIR}/render-ply' && cp frame.0004.ply frame.5000.ply && cp frame.0000.ply frame.10000.ply && \
'${SDFCLOTH_DEBIAN_PYTHON}' -c \"import sys; sys.path.insert(0, '${PROJECT_SOURCE_DIR}/tools/plot'); import render_run as r; \
names = sorted(['frame.5000.ply', 'frame.10000.ply', 'frame.0004.obj'], key=r.frame_number); \
assert names == ['frame.0004.obj', 'frame.5000.ply', 'frame.10000.ply'], names; \
x, t = r.read_ply('frame.10000.ply'); assert x.shape == (441, 3) and t.shape == (800, 3) and t.max() == 440, (x.shape, t.shape); \
assert abs(x[:, 1].max() - 2.0) < 1e-6, x[:, 1].max()\" && \
'${SDFCLOTH_DEBIAN_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/plot/render_run.py' . && test -s run.png")
  set_tests_properties(tools.render_run_ply PROPERTIES LABELS unit TIMEOUT 120)
  # --scene draws the colliders: the analytic shapes' surfaces land where they are (a sphere of
  # radius 0.3 at (0, 0.5, 0): every drawn point 0.3 m from its centre, to a lattice cell).
  add_test(NAME tools.render_run_colliders
    COMMAND bash -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/render-col' && '$<TARGET_FILE:sdfcloth_cli>' simulate '${PROJECT_SOURCE_DIR}/data/scenes/drape-sphere.json' -o '${CMAKE_CURRENT_BINARY_DIR}/render-col' --frames 4 --quiet && '${SDFCLOTH_DEBIAN_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/plot/render_run.py' '${CMAKE_CURRENT_BINARY_DIR}/render-col' --scene '${PROJECT_SOURCE_DIR}/data/scenes/drape-sphere.json' && test -s '${CMAKE_CURRENT_BINARY_DIR}/render-col/run.png' && '${SDFCLOTH_DEBIAN_PYTHON}' -c \"import sys, numpy as np; sys.path.insert(0, '${PROJECT_SOURCE_DIR}/tools/plot'); import render_run as r; \
cols = dict(r.collider_points('${PROJECT_SOURCE_DIR}/data/scenes/drape-sphere.json', np.array([-1.0, -0.5, -1.0]), np.array([1.0, 1.5, 1.0]))); \
print(sorted(cols)); s = [p for k, p in cols.items() if k.endswith('sphere')][0]; d = np.linalg.norm(s - [0, 0.5, 0], axis=1); \
assert len(s) > 100 and abs(d - 0.3).max() < 2.0 / 47 * 3 ** 0.5, (len(s), abs(d - 0.3).max())\"")
  set_tests_properties(tools.render_run_colliders PROPERTIES LABELS unit TIMEOUT 120)
endif()
sdfcloth_add_test(test_sdfcloth_compare test_sdfcloth_compare.cpp)
target_compile_definitions(test_sdfcloth_compare PRIVATE SDFCLOTH_EXE="$<TARGET_FILE:sdfcloth_cli>")
add_dependencies(test_sdfcloth_compare sdfcloth_cli)
# SIGKILL mid-write, `simulate --resume` bitwise, refused resumes.
sdfcloth_add_test(test_resume test_resume.cpp)
target_compile_definitions(test_resume PRIVATE SDFCLOTH_EXE="$<TARGET_FILE:sdfcloth_cli>" SDFBAKE_EXE="$<TARGET_FILE:sdfbake>")
add_dependencies(test_resume sdfcloth_cli sdfbake)
sdfcloth_add_test(test_bench_accuracy test_bench_accuracy.cpp COST 150) # the quick sweep: minutes
target_compile_definitions(test_bench_accuracy PRIVATE SDFCLOTH_EXE="$<TARGET_FILE:sdfcloth_cli>")
add_dependencies(test_bench_accuracy sdfcloth_cli)
