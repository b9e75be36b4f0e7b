# solvers/: one solve() over every NLP solver (Ipopt, NLopt) and the CVODES replay. Knows nothing of
# humans or dynamics.
predyn_library(predyn_solvers ALIAS solvers SOURCES solve.cpp ipopt_solver.cpp nlopt_solver.cpp forward_simulation.cpp)
# solver.hpp exposes Eigen and ocp/nlp.hpp only; Ipopt, NLopt and CVODES stay private to the adapters.
# Imported targets' include directories are SYSTEM, so their headers do not break the warning-clean build.
target_link_libraries(predyn_solvers PUBLIC Eigen3::Eigen predyn_ocp
                                     PRIVATE fmt::fmt PkgConfig::IPOPT NLopt::nlopt SUNDIALS::cvodes SUNDIALS::nvecserial)
