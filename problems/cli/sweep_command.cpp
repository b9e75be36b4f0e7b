#include "problems/cli/sweep_command.hpp"

namespace predyn {

int run_sweep_command(SweepCommandOptions o, std::ostream& out, std::ostream& err) {
  const int modes = !o.file.empty() + !o.status.empty() + !o.collect.empty() + !o.run_case.empty();
  if (modes != 1) {
    err << "predyn: error: sweep: give one of a sweep FILE (with --out), --status DIR, --collect DIR, --run-case DIR\n";
    return 2;
  }
  o.run.plots = !o.no_plots;
  o.run.chunk = o.chunk;
  if (!o.status.empty()) return sweeps::sweep_status(o.status, out, err);
  if (!o.collect.empty()) return sweeps::collect_sweep(o.collect, o.run.plots, out, err);
  if (!o.run_case.empty()) {
    if (o.index < 0) {
      err << "predyn: error: sweep --run-case: give --index I (the case's index, e.g. $SLURM_ARRAY_TASK_ID)\n";
      return 2;
    }
    return sweeps::run_sweep_case(o.run_case, o.index, o.chunk > 0 ? o.chunk : 1, err);
  }
  if ((!o.run.partition.empty() || !o.run.time_limit.empty()) && !o.run.slurm) {
    err << "predyn: error: sweep: --partition and --time go with --slurm\n";
    return 2;
  }
  return sweeps::run_sweep(o.file, o.run, out, err);
}

}  // namespace predyn
