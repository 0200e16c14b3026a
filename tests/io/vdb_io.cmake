sdfcloth_add_test(test_vdb_io ${CMAKE_CURRENT_LIST_DIR}/test_vdb_io.cpp)
