# problems/cli/: the `predyn` command line. A leaf: the commands are a library only so that tests
# can run them; nothing else links it.
add_library(predyn_cli STATIC
  check_gradients_command.cpp
  cloth_command.cpp
  hand_command.cpp
  inverse_dynamics_command.cpp
  model_info.cpp
  muscles_command.cpp
  solve_command.cpp
  walk_command.cpp
)
add_library(predyn::cli ALIAS predyn_cli)
target_link_libraries(predyn_cli PUBLIC predyn_tasks predyn_task_walking predyn_task_cloth predyn_muscles
                                 PRIVATE nlohmann_json::nlohmann_json)
predyn_use_pch(predyn_cli)

add_executable(predyn main.cpp)
target_link_libraries(predyn PRIVATE predyn_cli CLI11::CLI11)
predyn_use_pch(predyn)
