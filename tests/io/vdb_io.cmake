sdfcloth_add_test(test_vdb_io ${CMAKE_CURRENT_LIST_DIR}/test_vdb_io.cpp)
# It writes every kind of grid OpenVDB registers (float, double, int32/64, Vec3s/d/i, bool,
# mask...), which instantiates each grid type's whole tree in this one file: ~15,000 OpenVDB
# functions, 2 min of -O3 (3.5 min of ASan -O1) on the CI's cores, the longest compile of the
# build. Unoptimised it compiles in a third of that and its tests still run in seconds (the
# reads they check run in libopenvdb and libsdfcloth, built optimised).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/test_vdb_io.cpp PROPERTIES COMPILE_OPTIONS -O0)
