# problems/sweeps/: sweeps over a task's fields (docs/sweeps.md): sweep files, their cases as
# processes of their own, locally or as a Slurm job array, and the collected table.
predyn_library(predyn_sweeps ALIAS sweeps SOURCES sweep_file.cpp sweep_run.cpp)
target_link_libraries(predyn_sweeps PUBLIC predyn_problems PRIVATE nlohmann_json::nlohmann_json)
