#pragma once
/// @file check_gradients_command.hpp
/// `predyn check-gradients --model MODEL [--motion MOTION.csv]`: every differentiable quantity of a
/// body model (problems/common/dynamics_checks.hpp) against finite differences and its declared
/// sparsity.

#include <ostream>
#include <string>

namespace predyn {

/// Runs the model check: at `states` random states per quantity (random seed `seed`), or, when
/// `motion_path` is not empty, at every sample [q; q̇; q̈] of that motion CSV. Prints a header line,
/// the worst report per (quantity, block) (format_reports) and a verdict line to `out`.
/// @return 0 when every derivative matches its finite differences and sparsity, 1 otherwise; bad
///         input (model or motion file) throws InputError.
int run_check_model_gradients(const std::string& model_path, const std::string& motion_path, int states, unsigned seed,
                              std::ostream& out);

}  // namespace predyn
