// predyn — the command line. Exit status: 0 success, 1 a check or solve failed (results kept),
// 2 bad input (nothing written).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <iostream>

#include "dynamics/input_error.hpp"
#include "dynamics/model_io.hpp"
#include "problems/cli/cloth_command.hpp"
#include "problems/cli/hand_command.hpp"
#include "problems/cli/inverse_dynamics_command.hpp"
#include "problems/cli/model_info.hpp"
#include "problems/cli/muscles_command.hpp"
#include "problems/cli/solve_command.hpp"
#include "problems/cli/walk_command.hpp"
#include "problems/common/data_paths.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "problems/common/motion_csv.hpp"

namespace {

int fail(const std::string& message) {
  std::cerr << "predyn: error: " << message << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"predyn — predictive dynamics of digital humans by optimization"};
  app.require_subcommand(1);

  std::string info_model;
  auto* info = app.add_subcommand("info", "Print a body model: joint tree, DOF table with limits, segments, points");
  info->add_option("model", info_model, "model file (YAML)")->required();

  std::string id_model, id_motion, id_out;
  auto* id = app.add_subcommand("inverse-dynamics", "Joint torques, ZMP and centre of mass along a motion");
  id->add_option("--model", id_model, "model file (YAML)")->required();
  id->add_option("--motion", id_motion, "motion CSV: time, one column per joint (q), optional qd_/qdd_ columns")
      ->required();
  id->add_option("--out", id_out, "output CSV: time, tau_<joint>..., zmp_x, zmp_y, com_x, com_y, com_z")->required();

  std::string cg_model;
  int cg_states = 100;
  unsigned cg_seed = 1;
  std::string cg_problem;
  auto* cg = app.add_subcommand("check-gradients",
                                "Compare every analytic derivative of a model, or of a problem file's whole NLP, "
                                "with finite differences");
  auto* cg_model_opt = cg->add_option("--model", cg_model, "model file (YAML)");
  cg->add_option("problem", cg_problem, "problem file (YAML, docs/problem-format.md): check its whole NLP instead")
      ->excludes(cg_model_opt);
  cg->add_option("--states", cg_states,
                 "random states per quantity (problem file: points, the initial guess first; default 5)")
      ->check(CLI::Range(1, 1000000));
  cg->add_option("--seed", cg_seed, "random seed");
  std::string cg_motion;
  cg->add_option("--motion", cg_motion, "check at every sample of this motion CSV instead of at random states");

  std::string solve_file, solve_solver, solve_hessian, solve_out;
  bool solve_quiet = false;
  auto* solve = app.add_subcommand("solve", "Solve a problem file; write DIR/solution.csv and DIR/summary.json");
  solve->add_option("problem", solve_file, "problem file (YAML, docs/problem-format.md)")->required();
  solve->add_option("--solver", solve_solver, "override the file's solver")
      ->check(CLI::IsMember(predyn::solvers::solver_names()));
  solve->add_option("--hessian", solve_hessian, "override the file's Hessian mode (Ipopt)")
      ->check(CLI::IsMember({"exact", "lbfgs"}));
  solve->add_option("--out", solve_out, "output directory (default results/<problem file stem>)");
  solve->add_flag("--quiet", solve_quiet, "no solver progress lines and no result line");

  predyn::WalkCommandOptions walk;
  auto* wk = app.add_subcommand(
      "walk", "Predict walking over a distance: initial stage, repeated normal stride, final stage (Fig. 2)");
  wk->add_option("--distance", walk.distance, "m, from standing to standing")->check(CLI::PositiveNumber);
  wk->add_option("--step-length", walk.step_length, "m (default: the stage files')");
  wk->add_option("--speed", walk.speed, "m/s (default: the stage files')");
  wk->add_option("--garment", walk.garment,
                 "passive joint-torque laws (YAML, e.g. a garment's fitted resistance): the cost sees the muscles' share");
  wk->add_option("--mode", walk.mode, "seed (the paper: no ground forces) or contact (ground reaction forces)")
      ->check(CLI::IsMember({"seed", "contact"}));
  wk->add_option("--stages", walk.stages_dir,
                 "folder with initial.yaml, normal.yaml, final.yaml (default: problems/walking in the data folder)");
  wk->add_option("--out", walk.out_dir, "output directory");
  wk->add_flag("--quiet", walk.quiet, "no solver progress lines");

  // hand biomechanics: forces -> torques (Eq. 9-11) and torques -> forces (Eq. 12-16)
  predyn::HandCommandOptions hand_opts;
  auto* hand_cmd = app.add_subcommand("hand", "Hand statics: contact loads <-> joint torques (docs/hand.md)");
  hand_cmd->require_subcommand(1);
  auto* hand_tq = hand_cmd->add_subcommand("torques", "Joint torques of contact loads: tau = sum J_k^T F_k (Eq. 11)");
  auto* hand_fc = hand_cmd->add_subcommand("forces", "Contact forces from joint torques (Eq. 12-16, or least squares)");
  for (auto* sc : {hand_tq, hand_fc}) {
    sc->add_option("--posture", hand_opts.posture_file, "posture YAML (angles: {joint: value})")->required();
    sc->add_option("--hand", hand_opts.hand_file, "hand description (default: dynamics/models/hand_25dof_contacts.yaml)");
    sc->add_option("--out", hand_opts.out_dir, "output directory (default results/hand)");
    sc->add_flag("--quiet", hand_opts.quiet, "no table on stdout");
  }
  hand_tq->add_option("--loads", hand_opts.loads_file, "loads YAML (forces the hand applies)")->required();
  hand_fc->add_option("--torques", hand_opts.torques_file, "torque CSV with columns joint, torque")->required();
  hand_fc->add_option("--contacts", hand_opts.contacts_file, "contact set YAML (default: one normal force per link)");
  hand_fc->add_flag("--nonnegative", hand_opts.nonnegative, "non-negative least squares on normal forces");
  std::string hand_grasp_file, hand_grasp_out;
  bool hand_grasp_quiet = false;
  auto* hand_gr = hand_cmd->add_subcommand("grasp", "Solve a hand_grasp problem file and report tau/tau_max and grasp quality");
  hand_gr->add_option("problem", hand_grasp_file, "problem file with a hand_grasp term")->required();
  hand_gr->add_option("--out", hand_grasp_out, "output directory (default results/<file stem>)");
  hand_gr->add_flag("--quiet", hand_grasp_quiet, "no solver progress and no table");

  // garments on ellipsoid bodies: docs/cloth.md
  predyn::ClothCommandOptions cloth_opts;
  auto* cloth_cmd = app.add_subcommand("cloth", "Simulate a garment on moving ellipsoid bodies; resisting torque (docs/cloth.md)");
  cloth_cmd->add_option("file", cloth_opts.file, "garment file (YAML, problems/cloth/*.yaml)")->required();
  cloth_cmd->add_option("--out", cloth_opts.out_dir, "output directory (default results/cloth/<name>)");
  cloth_cmd->add_option("--frames-every", cloth_opts.frames_every, "write a VTK frame every N steps")->check(CLI::PositiveNumber);
  cloth_cmd->add_flag("--quiet", cloth_opts.quiet, "no progress line per step");
  cloth_cmd->add_option("--threads", cloth_opts.threads, "threads per evaluation, 1 or 2 (default 2 on a machine with >= 2 cores; same results)")
      ->check(CLI::Range(1, 2));

  // muscle action lines wrapped over obstacles: docs/muscles.md
  predyn::MusclesCommandOptions muscles_opts;
  auto* muscles_cmd = app.add_subcommand("muscles", "Muscle action lines along a motion: lengths, moment arms, paths (docs/muscles.md)");
  muscles_cmd->add_option("--model", muscles_opts.model, "model file (YAML)")->required();
  muscles_cmd->add_option("--muscles", muscles_opts.muscles, "action lines and obstacles (YAML, e.g. dynamics/models/muscles_134.yaml)")->required();
  muscles_cmd->add_option("--motion", muscles_opts.motion, "motion CSV: time, one column per joint (q)")->required();
  muscles_cmd->add_option("--out", muscles_opts.out_dir, "output directory: lengths.csv, moment_arms.csv, pull.csv, paths.csv, skeleton.csv, status.csv")->required();
  muscles_cmd->add_option("--via-points", muscles_opts.via_points_per_arc, "floating via points written per wrapped arc (default 8)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*info) {
      std::cout << predyn::describe_model(predyn::load_model(info_model));
      return 0;
    }
    if (*hand_tq) return predyn::run_hand_torques(hand_opts, std::cout, std::cerr);
    if (*hand_fc) return predyn::run_hand_forces(hand_opts, std::cout, std::cerr);
    if (*hand_gr) return predyn::run_hand_grasp(hand_grasp_file, hand_grasp_out, hand_grasp_quiet, std::cout, std::cerr);
    if (*cloth_cmd) return predyn::run_cloth(cloth_opts, std::cout, std::cerr);
    if (*muscles_cmd) return predyn::run_muscles(muscles_opts, std::cout, std::cerr);
    if (*id) return predyn::run_inverse_dynamics(id_model, id_motion, id_out, std::cerr);
    if (*wk) {
      if (walk.stages_dir.empty()) walk.stages_dir = predyn::data_file("problems/walking");
      return predyn::run_walk(walk, std::cout, std::cerr);
    }
    if (*solve) return predyn::run_solve(solve_file, solve_solver, solve_hessian, solve_out, solve_quiet, std::cerr);
    if (*cg && !cg_problem.empty() && !cg_motion.empty())
      return fail("check-gradients: --motion applies to --model, not to a problem file");
    if (*cg && !cg_problem.empty())
      return predyn::run_check_problem_gradients(cg_problem, cg->count("--states") ? cg_states : 5, cg_seed,
                                                 std::cout);
    if (*cg && cg_model.empty()) return fail("check-gradients: give --model MODEL or a problem FILE");
    if (*cg) {
      const predyn::Model model = predyn::load_model(cg_model);
      std::vector<predyn::VecX> at;
      if (!cg_motion.empty()) {
        const predyn::Motion motion = predyn::read_motion_csv(cg_motion, model);
        for (Eigen::Index r = 0; r < motion.q.rows(); ++r) {
          predyn::VecX s(3 * model.nq);
          s << motion.q.row(r).transpose(), motion.qd.row(r).transpose(), motion.qdd.row(r).transpose();
          at.push_back(s);
        }
      }
      const auto summary = at.empty() ? predyn::check_model_gradients(model, cg_states, cg_seed)
                                      : predyn::check_model_gradients_at(model, at, cg_seed);
      std::cout << fmt::format(
          "model {}: {} DOF, worst over {} {}states per quantity (worst = error / tolerance, "
          "passes at <= 1)\n",
          model.name, model.nq, summary.states, at.empty() ? "random " : "motion ");
      std::cout << predyn::format_reports(summary.worst);
      const bool ok = summary.passed();
      std::cout << (ok ? "all derivatives match finite differences and their declared sparsity\n"
                       : "MISMATCH: some derivatives disagree with finite differences or their sparsity\n");
      return ok ? 0 : 1;
    }
  } catch (const predyn::InputError& e) {
    return fail(e.what());
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return 2;
}
