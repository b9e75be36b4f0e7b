# ocp/: the generic optimal-control layer. Knows nothing of humans.
add_library(predyn_ocp derivative_checker.cpp bspline.cpp nlp_check.cpp problem.cpp term_check.cpp terms.cpp)
target_include_directories(predyn_ocp PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(predyn_ocp PUBLIC Eigen3::Eigen fmt::fmt)
predyn_use_pch(predyn_ocp)
