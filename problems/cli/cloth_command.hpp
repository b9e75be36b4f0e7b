#pragma once
/// @file cloth_command.hpp
/// `predyn cloth FILE --out DIR`: simulate a garment file (problems/cloth/*.yaml) and write
/// DIR/steps.csv (one row per step: angle, resisting torque, forces, energies, penetration, Newton
/// iterations, timings), DIR/summary.json, and ParaView frames DIR/frames/garment_NNNN.vtu (contact
/// force and traction per node, strain and stress per triangle) and bodies_NNNN.vtu with
/// DIR/garment.pvd and DIR/bodies.pvd.

#include <ostream>
#include <string>

#include "problems/cloth/garment_run.hpp"

namespace predyn {

struct ClothCommandOptions {
  std::string file, out_dir;
  bool quiet = false;
  int frames_every = 0;  ///< 0: the file's output.frames_every
  int threads = 0;       ///< 1 or 2 threads per evaluation; 0: the scenario's (2 on a machine with ≥ 2 cores)
};

/// Before the run, creating nothing, the output folder is checked and that no output replaces the
/// garment file or a file it names (InputError "--out: ..."). A result that is not finite (a row of
/// steps.csv, a frame, a summary number) ends the run like a failed step.
/// Exit status: 0 done; 1 a step failed to converge (message names time, residual and worst node)
/// or a result is not finite (message names the file, line and column, or the frame's array and
/// node); the steps and frames computed so far are written; bad input throws InputError (→ 2,
/// nothing written).
int run_cloth(const ClothCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace predyn
