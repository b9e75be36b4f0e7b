# problems/walking/: predictive walking (the paper's three stages, Fig. 2), its stage files and report.
predyn_library(predyn_task_walking ALIAS task_walking SOURCES
  walking_stage.cpp walk.cpp walking_file.cpp walking_report.cpp)
# walking_report.hpp returns nlohmann::ordered_json.
target_link_libraries(predyn_task_walking PUBLIC predyn_problems nlohmann_json::nlohmann_json)
