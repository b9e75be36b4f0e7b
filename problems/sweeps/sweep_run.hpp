#pragma once
/// @file sweep_run.hpp
/// Running a sweep's cases (docs/sweeps.md): each as its own `predyn` process in DIR/cases/<id>/,
/// locally N at a time or as a Slurm job array, and collecting their summaries into DIR/cases.csv.
///
/// DIR holds sweep.json (the manifest: the cases, their parameters, command lines and input
/// hashes), cases/<id>/ (the expanded inputs, out/ with the task's results, log.txt, done.json once
/// the process has ended) and cases.csv. A case whose done.json carries its current input hash is
/// finished and not run again; one killed before it ended has no done.json and runs again.

#include <ostream>
#include <string>

#include "problems/sweeps/sweep_file.hpp"

namespace predyn::sweeps {

struct SweepRunOptions {
  std::string out_dir;
  int jobs = 1;
  bool quiet = false;
  bool plots = true;
  // Slurm
  bool slurm = false;
  std::string partition, time_limit;
  int chunk = 0;                  ///< cases per array task; 0: 1, or more so that the array stays within 1000 tasks
  std::string sbatch = "sbatch";  ///< the program that submits (tests may point elsewhere)
  std::string executable;         ///< what each case runs; empty: this executable (/proc/self/exe)
};

/// Expands the sweep, writes the manifest and each pending case's inputs. Locally: runs the
/// pending cases `jobs` at a time, then collects; with `slurm`: writes DIR/slurm/cases.sbatch (a
/// job array of the pending cases) and collect.sbatch (run after it), submits both with sbatch and
/// returns. Exit status: 0 every case solved (or submitted), 1 some case failed, 2 bad input.
int run_sweep(const std::string& sweep_file, const SweepRunOptions& options, std::ostream& out, std::ostream& err);

/// Runs cases [index chunk, (index + 1) chunk) of the sweep in DIR one after the other (a Slurm
/// array task), skipping those finished already. Exit status: 0 when each ended 0, else 1 (2: bad
/// input).
int run_sweep_case(const std::string& dir, int index, int chunk, std::ostream& err);

/// Writes DIR/cases.csv from the cases' results (and the plots, when `plots`); prints the tally.
/// Exit status: 0 every case solved, 1 some case failed or has not run.
int collect_sweep(const std::string& dir, bool plots, std::ostream& out, std::ostream& err);

/// Prints how many cases are finished, failed, running or waiting (and the Slurm jobs' state
/// when squeue answers). Exit status 0.
int sweep_status(const std::string& dir, std::ostream& out, std::ostream& err);

/// The path of the running executable (/proc/self/exe): what every case runs.
std::string predyn_executable();

}  // namespace predyn::sweeps
