#pragma once
/// @file inverse_dynamics_command.hpp
/// `predyn inverse-dynamics --model MODEL --motion MOTION.csv --out TAU.csv`: joint torques, zero-moment
/// point and centre of mass along a prescribed motion.

#include <ostream>
#include <string>

namespace predyn {

/// Runs the inverse-dynamics command.
///
/// Loads the model (dynamics/model_io.hpp) and the motion (problems/motion_csv.hpp; velocities and
/// accelerations absent from the file come from a not-a-knot cubic spline through q(t)), then for
/// every sample computes τ(q, q̇, q̈) by Eq. 1, the ZMP on the ground plane z = 0 and the centre of mass.
/// Writes `out_path` atomically (problems/atomic_file.hpp) as CSV with the columns
///   time, tau_<joint> (every joint, model order; N m or N), zmp_x, zmp_y, com_x, com_y, com_z (m).
/// The τ of unactuated (virtual pelvis) joints is the external wrench the motion needs, i.e. the
/// ground reaction. Where the vertical ground force m (c̈_z − g_z) is ≤ 0 (flight, free fall) the ZMP is
/// undefined: zmp_x and zmp_y are written as `nan` and one warning line counts those samples.
///
/// Those ZMP cells are the only ones allowed to be non-finite: any other non-finite cell (e.g. τ of a
/// motion whose numbers overflow) is a failed check.
///
/// @param err  receives diagnostics: on failure exactly one line `predyn: error: <message>` (the
///             message carries file:line:column for input errors, file:line and column for a
///             non-finite result); at most one `predyn: warning: ...` line before it.
/// @return 0 on success; 1 when a written cell that must be finite is not (the file is written,
///         the message names its line, row and column); 2 on bad input (bad model or motion file,
///         an output that is a folder or whose folder is missing or not writable — checked before
///         any computation — or `out_path` naming an input file), in which case `out_path` is not
///         created, or keeps its previous contents untouched.
int run_inverse_dynamics(const std::string& model_path, const std::string& motion_path, const std::string& out_path,
                         std::ostream& err);

}  // namespace predyn
