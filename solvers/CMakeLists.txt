# solvers/: one solve() over every NLP solver (Ipopt, NLopt). Knows nothing of humans or dynamics.
add_library(predyn_solvers
  solve.cpp
  ipopt_solver.cpp
  nlopt_solver.cpp
  forward_simulation.cpp
)
target_include_directories(predyn_solvers PUBLIC ${PROJECT_SOURCE_DIR})
# solver.hpp exposes Eigen only; Ipopt and NLopt stay private to the adapters. Imported targets'
# include directories are SYSTEM, so Ipopt's headers do not break our warning-clean build.
target_link_libraries(predyn_solvers PUBLIC Eigen3::Eigen PRIVATE fmt::fmt PkgConfig::IPOPT NLopt::nlopt)
# forward_simulation.hpp exposes Eigen only; CVODES (which bundles its dense matrix, dense linear
# solver and nonlinear solvers) stays private.
target_link_libraries(predyn_solvers PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial)
predyn_use_pch(predyn_solvers)
