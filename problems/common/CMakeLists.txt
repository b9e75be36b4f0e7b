# problems/common/: what every task shares — problem files and the term registry, body terms,
# motion CSV, model derivative checks, atomic output files and their checks, forked jobs, the data folder.
predyn_library(predyn_problems ALIAS problems SOURCES
  atomic_file.cpp
  body_terms.cpp
  body_verification.cpp
  data_paths.cpp
  dynamics_checks.cpp
  forked_job.cpp
  motion_csv.cpp
  output_checks.cpp
  passive_torque_file.cpp
  plugins.cpp
  problem_file.cpp
  term_registry.cpp
  term_samples.cpp
  terms/contact_terms.cpp
  terms/cost_terms.cpp
  terms/point_terms.cpp
  terms/torque_terms.cpp
  terms/whole_body_terms.cpp
)
# term_registry.hpp exposes yaml-cpp nodes, problem_file.hpp the solver options.
target_link_libraries(predyn_problems PUBLIC predyn_dynamics predyn_ocp predyn_solvers yaml-cpp)
