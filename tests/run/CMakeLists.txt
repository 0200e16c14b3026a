# run/checkpoint.h: checkpoint files and restoring a simulation from one.
sdfcloth_add_test(test_checkpoint test_checkpoint.cpp)
