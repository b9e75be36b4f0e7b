# problems/hand/: grasp prediction (the `hand_grasp` term) and the hand's task files.
predyn_library(predyn_task_hand ALIAS task_hand SOURCES hand_grasp.cpp)
target_link_libraries(predyn_task_hand PUBLIC predyn_problems predyn_hand)
