# ocp/: the generic optimal-control layer. Knows nothing of humans.
predyn_library(predyn_ocp ALIAS ocp SOURCES
  derivative_checker.cpp bspline.cpp nlp_check.cpp problem.cpp term_check.cpp terms.cpp)
target_link_libraries(predyn_ocp PUBLIC Eigen3::Eigen fmt::fmt)
