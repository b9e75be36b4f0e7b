# dynamics/muscles/: muscle action lines wrapped over spheres and cylinders, and their file.
predyn_library(predyn_muscles ALIAS muscles SOURCES wrapping.cpp action_lines.cpp muscle_io.cpp)
target_link_libraries(predyn_muscles PUBLIC predyn_dynamics)
