# problems/cloth/: garment files (sleeve and pants studies), the pants' body-model wearer and a
# garment run's outputs.
predyn_library(predyn_task_cloth ALIAS task_cloth SOURCES cloth_file.cpp cloth_pants.cpp garment_run.cpp)
# garment_run.cpp switches CHOLMOD's OpenMP threads off for a garment run (libgomp is CHOLMOD's own
# OpenMP runtime; only its API is called, nothing here is compiled with -fopenmp).
target_link_libraries(predyn_task_cloth PUBLIC predyn_problems predyn_cloth PRIVATE nlohmann_json::nlohmann_json gomp)
