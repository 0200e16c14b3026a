# run/checkpoint.h: checkpoint files and restoring a simulation from one.
sdfcloth_add_test(test_checkpoint test_checkpoint.cpp)
# run/run.h: one scene stepped frame by frame, as every driver steps it.
sdfcloth_add_test(test_run test_run.cpp)
# run/run_folder.h: a run written into an output folder, stopped and resumed.
sdfcloth_add_test(test_run_folder test_run_folder.cpp)
# run/resume.h: a run folder's resume checked against its start; the overrides a run takes.
sdfcloth_add_test(test_resume_plan test_resume.cpp)
