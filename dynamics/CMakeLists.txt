# dynamics/: body models, kinematics and dynamics. Knows nothing of optimization.
add_library(predyn_dynamics
  model.cpp
  model_reduction.cpp
  model_io.cpp
  lagrangian.cpp
  points.cpp
  whole_body.cpp
  forward_dynamics.cpp
  hand.cpp
  nonnegative_least_squares.cpp
  contact_force_distribution.cpp
  passive_torque.cpp
  muscles/wrapping.cpp
  muscles/action_lines.cpp
  muscles/muscle_io.cpp
)
target_include_directories(predyn_dynamics PUBLIC ${PROJECT_SOURCE_DIR})
# yaml-cpp is PUBLIC: yaml_reader.hpp, the checked YAML access shared with problems/, exposes YAML::Node.
target_link_libraries(predyn_dynamics PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp)
predyn_use_pch(predyn_dynamics)

# Garments on ellipsoid bodies (issue 7): library predyn_cloth.
add_subdirectory(cloth)
