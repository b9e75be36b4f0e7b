# problems/: binds dynamics, ocp and solvers into tasks; holds the task files and the `predyn` CLI.
add_library(predyn_problems
  dynamics_checks.cpp
  model_info.cpp
  atomic_file.cpp
  motion_csv.cpp
  inverse_dynamics_command.cpp
  body_terms.cpp
  term_samples.cpp
  walking.cpp
  walking_report.cpp
  walk.cpp
  forked_job.cpp
  walking_file.cpp
  passive_torque_file.cpp
  walk_command.cpp
  term_registry.cpp
  problem_file.cpp
  solve_command.cpp
  hand_io.cpp
  hand_command.cpp
  hand_grasp.cpp
)
target_include_directories(predyn_problems PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(predyn_problems PUBLIC predyn_dynamics predyn_ocp)
# Problem files: term_registry.hpp exposes yaml-cpp nodes and problem_file.hpp the solver options.
target_link_libraries(predyn_problems PUBLIC predyn_solvers yaml-cpp PRIVATE nlohmann_json::nlohmann_json)
# walking_report.hpp returns nlohmann::ordered_json.
target_link_libraries(predyn_problems PUBLIC nlohmann_json::nlohmann_json)
predyn_use_pch(predyn_problems)

add_executable(predyn main.cpp)
target_link_libraries(predyn PRIVATE predyn_problems CLI11::CLI11)
predyn_use_pch(predyn)
target_compile_definitions(predyn PRIVATE PREDYN_WALKING_DIR="${PROJECT_SOURCE_DIR}/problems/walking")
# Hand biomechanics (issue 5): the shipped hand description for `predyn hand`.
set_source_files_properties(hand_io.cpp PROPERTIES COMPILE_DEFINITIONS
  PREDYN_HAND_FILE="${PROJECT_SOURCE_DIR}/dynamics/models/hand_25dof_contacts.yaml")

# Garments on ellipsoid bodies (issue 7): `predyn cloth FILE --out DIR`.
target_sources(predyn_problems PRIVATE cloth_file.cpp cloth_command.cpp)
# cloth_command.cpp switches CHOLMOD's OpenMP threads off for a garment run (libgomp is CHOLMOD's
# own OpenMP runtime; only its API is called, nothing here is compiled with -fopenmp).
target_link_libraries(predyn_problems PRIVATE gomp)
# Pants on walking legs (issue 7): a body-model wearer and the pants mesh (problems/cloth_pants.hpp).
target_sources(predyn_problems PRIVATE cloth_pants.cpp)
target_link_libraries(predyn_problems PUBLIC predyn_cloth)

# Muscle action lines (issue 6): `predyn muscles --model M --muscles F --motion CSV --out DIR`.
target_sources(predyn_problems PRIVATE muscles_command.cpp)
