# dynamics/hand/: the 25-DOF hand's statics (forces <-> torques, Eq. 9-16) and its files.
predyn_library(predyn_hand ALIAS hand SOURCES hand.cpp hand_io.cpp)
target_link_libraries(predyn_hand PUBLIC predyn_dynamics)
