#pragma once
/// @file sweep_command.hpp
/// `predyn sweep`: run a sweep file's cases (locally or on Slurm), or report on / collect / run one
/// case of a sweep folder (problems/sweeps/sweep_run.hpp, docs/sweeps.md).

#include <ostream>
#include <string>

#include "problems/sweeps/sweep_run.hpp"

namespace predyn {

struct SweepCommandOptions {
  std::string file;                       ///< the sweep file (run)
  std::string status, collect, run_case;  ///< a sweep folder: --status, --collect, --run-case
  int index = -1;                         ///< --run-case: the array task's index
  int chunk = 0;                          ///< cases per array task (0: 1 for --run-case, automatic for --slurm)
  sweeps::SweepRunOptions run;
  bool no_plots = false;
};

/// Exactly one of: a sweep file (with --out), --status DIR, --collect DIR, --run-case DIR --index I.
int run_sweep_command(SweepCommandOptions options, std::ostream& out, std::ostream& err);

}  // namespace predyn
