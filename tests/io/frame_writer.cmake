sdfcloth_add_test(test_frame_writer ${CMAKE_CURRENT_LIST_DIR}/test_frame_writer.cpp)
