# dynamics/: the rigid-body core (models, Eq. 1 torques and their derivatives, points, ZMP, centre
# of mass, forward dynamics). Knows nothing of optimization.
predyn_library(predyn_dynamics ALIAS dynamics SOURCES
  model.cpp
  model_reduction.cpp
  model_io.cpp
  model_scaling.cpp
  input_file.cpp
  lagrangian.cpp
  points.cpp
  whole_body.cpp
  forward_dynamics.cpp
  nonnegative_least_squares.cpp
  contact_force_distribution.cpp
  passive_torque.cpp
)
# yaml-cpp is PUBLIC: yaml_reader.hpp, the checked YAML access every file reader shares, exposes YAML::Node.
target_link_libraries(predyn_dynamics PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp)

add_subdirectory(hand)
add_subdirectory(muscles)
add_subdirectory(cloth)
