#include "problems/cli/hand_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "dynamics/hand/hand_io.hpp"
#include "dynamics/input_error.hpp"
#include "dynamics/points.hpp"
#include "problems/cli/solve_command.hpp"
#include "problems/common/atomic_file.hpp"
#include "problems/common/output_checks.hpp"
#include "problems/common/problem_file.hpp"
#include "problems/hand/hand_grasp.hpp"
#include "problems/tasks.hpp"
#include "solvers/solver.hpp"

#include <Eigen/SVD>

namespace predyn {
namespace {

using nlohmann::ordered_json;
using namespace predyn::hand;

std::string one_line(const char* what) {
  std::string s(what);
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

/// The torque limit in the direction of τ (|τ_min| for τ < 0, τ_max otherwise).
double limit_toward(const Joint& j, double tau) { return tau < 0.0 ? -j.tau_min : j.tau_max; }

/// The files a command writes into `dir`, by name.
std::vector<std::string> output_paths(const std::filesystem::path& dir, std::initializer_list<const char*> names) {
  std::vector<std::string> paths;
  for (const char* n : names) paths.push_back((dir / n).string());
  return paths;
}

/// Before any work, creating nothing: `dir` can take the outputs, and none of them replaces an input.
void check_outputs(const std::filesystem::path& dir, const std::vector<std::string>& outputs,
                   const std::vector<InputFile>& inputs) {
  check_output_folder(dir.string());
  check_outputs_are_not_inputs(outputs, inputs);
}

/// The hand description (and the model it names) and the other input files of torques and forces.
std::vector<InputFile> hand_inputs(const HandCommandOptions& o, std::vector<InputFile> others) {
  std::vector<InputFile> inputs =
      yaml_file_and_the_files_it_names(o.hand_file.empty() ? default_hand_file() : o.hand_file, "hand");
  for (InputFile& f : others) inputs.push_back(std::move(f));
  return inputs;
}

/// One output: its path and its text.
struct OutputFile {
  std::string path, text;
};

/// Creates the folder (only once the work is done) and writes the outputs atomically, in order.
void write_outputs(const std::filesystem::path& dir, const std::vector<OutputFile>& files) {
  create_output_folder(dir.string());
  for (const OutputFile& f : files) write_file_atomically(f.path, f.text);
}

/// Prints the non-finite result found (if any) and gives the exit status: 1 then, else `status`.
int finite_or_fail(const std::optional<std::string>& non_finite, int status, std::ostream& err) {
  if (!non_finite) return status;
  err << "predyn: error: " << one_line(non_finite->c_str()) << " (the files are written for inspection)\n";
  return 1;
}

/// posture.csv: every joint frame origin (bones are drawn parent → child), every contact with its
/// outward normal, and the applied loads (arrows) — what scripts/plot_hand.py draws.
std::string posture_csv(const HandStatics& st, const std::vector<Load>& loads) {
  const HandModel& hand = st.hand();
  const Model& model = hand.model();
  std::string s = "kind,name,parent,finger,x,y,z,vx,vy,vz\n";
  auto row = [&](const char* kind, const std::string& name, const std::string& parent, const std::string& finger,
                 const Vec3& p, const Vec3& v) {
    s += fmt::format("{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", kind, name, parent, finger, p.x(), p.y(),
                     p.z(), v.x(), v.y(), v.z());
  };
  for (int j = 0; j < model.nq; ++j) {
    const Mat4& A = st.data().A[j];
    const Mat4& Z = st.data().Z[j];
    // v = the joint's world axis ω_j (bones are drawn from the parent's frame origin to this one)
    row("joint", model.joints[j].name, model.joints[j].parent < 0 ? "world" : model.joints[model.joints[j].parent].name,
        hand.finger_names()[hand.finger_of_joint(j)], A.block<3, 1>(0, 3), Vec3(Z(2, 1), Z(0, 2), Z(1, 0)));
  }
  for (int c = 0; c < hand.num_contacts(); ++c)
    row("contact", hand.contacts()[c].name, model.joints[hand.contacts()[c].joint].name,
        hand.finger_names()[hand.finger_of_contact(c)], st.contact_position(c), st.contact_normal(c));
  for (size_t i = 0; i < loads.size(); ++i)
    row("load", fmt::format("load{}", i), model.joints[loads[i].joint].name,
        hand.finger_names()[hand.finger_of_joint(loads[i].joint)], point_position(st.data(), loads[i].joint, loads[i].local),
        loads[i].force);
  return s;
}

ordered_json posture_json(const HandModel& hand, const VecX& q) {
  ordered_json j = ordered_json::object();
  for (int i = 0; i < hand.nq(); ++i) j[hand.model().joints[i].name] = q[i] * 180.0 / M_PI;
  return j;
}

/// torques.csv text and the per-finger table.
std::string torques_csv(const HandModel& hand, const VecX& tau) {
  std::string s = "joint,finger,torque,limit,ratio\n";
  for (int j = 0; j < hand.nq(); ++j) {
    const Joint& jt = hand.model().joints[j];
    const double lim = limit_toward(jt, tau[j]);
    s += fmt::format("{},{},{:.17g},{:.6g},{:.6g}\n", jt.name, hand.finger_names()[hand.finger_of_joint(j)], tau[j], lim,
                     tau[j] / lim);
  }
  return s;
}

std::string torque_table(const HandModel& hand, const VecX& tau) {
  std::string s = fmt::format("{:<24} {:>12} {:>10} {:>9}\n", "joint", "torque N m", "limit", "tau/lim");
  int last = -1;
  for (int j = 0; j < hand.nq(); ++j) {
    const int f = hand.finger_of_joint(j);
    if (f != last) s += fmt::format("[{}]\n", hand.finger_names()[f]);
    last = f;
    const Joint& jt = hand.model().joints[j];
    const double lim = limit_toward(jt, tau[j]);
    s += fmt::format("  {:<22} {:>12.5f} {:>10.3g} {:>9.3f}\n", jt.name, tau[j], lim, tau[j] / lim);
  }
  return s;
}

/// What a torques → forces method found: forces.csv's text, the loads posture.csv draws, whether the
/// torques are reproduced exactly by unique forces, and the verdict saying so.
struct ForcesOutcome {
  std::string csv;
  std::vector<Load> shown;
  bool ok = false;
  bool undetermined = false;  ///< a singular recursion: forces.csv holds nan for the forces it could not determine
  std::string verdict;
};

/// The recursion's verdict: a singular pivot, torques that normal forces cannot produce, or exact.
std::string recursion_verdict(const RecursionReport& rep, const HandModel& hand, bool negative) {
  if (rep.singular)
    return fmt::format(
        "SINGULAR: contact {} has a lever arm below tolerance about its joint; its force is not "
        "determined (never divided through)",
        hand.contacts()[rep.singular_contact].name);
  if (!rep.reproducible)
    return fmt::format(
        "NOT REPRODUCIBLE by normal contact forces: residual {:.3g} N m, worst at {} "
        "(e.g. an abduction torque that normal forces cannot produce)",
        rep.residual_norm, hand.model().joints[rep.worst_joint].name);
  return fmt::format("torques reproduced exactly (residual {:.2e} N m){}", rep.residual_norm,
                     negative ? "; some normal forces are negative (pulling)" : "");
}

/// The paper's case (Eq. 12–16): one normal force per link, fingertips first; its report into j.
ForcesOutcome recursion_forces(HandStatics& st, const VecX& tau, ordered_json& j) {
  const HandModel& hand = st.hand();
  if (!hand.one_contact_per_link())
    throw std::runtime_error("the hand has two contacts on one link: give --contacts for a least-squares solve");
  VecX f(hand.num_contacts());
  const RecursionReport rep = st.normal_forces_from_torques(tau, f);
  j["method"] = "distal-to-proximal recursion (Eq. 12-16), one normal force per link";
  j["singular"] = rep.singular;
  j["singular_contact"] = rep.singular ? ordered_json(hand.contacts()[rep.singular_contact].name) : ordered_json(nullptr);
  j["smallest_lever_arm_m"] = rep.smallest_pivot;
  j["residual_norm"] = rep.singular ? ordered_json(nullptr) : ordered_json(rep.residual_norm);
  j["worst_joint"] = rep.worst_joint >= 0 ? ordered_json(hand.model().joints[rep.worst_joint].name) : ordered_json(nullptr);
  j["reproducible"] = rep.reproducible;
  ForcesOutcome r;
  bool negative = false;
  r.csv = "contact,finger,link,normal_force,fx,fy,fz\n";
  ordered_json fj = ordered_json::object();
  for (int c = 0; c < hand.num_contacts(); ++c) {
    const Vec3 F = f[c] * st.contact_normal(c);
    negative = negative || f[c] < -1e-9 * std::max(1.0, f.cwiseAbs().maxCoeff());  // beyond round-off
    r.csv += fmt::format("{},{},{},{:.12g},{:.12g},{:.12g},{:.12g}\n", hand.contacts()[c].name,
                         hand.finger_names()[hand.finger_of_contact(c)], hand.model().joints[hand.contacts()[c].joint].name,
                         f[c], F.x(), F.y(), F.z());
    fj[hand.contacts()[c].name] = std::isfinite(f[c]) ? ordered_json(f[c]) : ordered_json(nullptr);
    if (std::isfinite(f[c])) r.shown.push_back({hand.contacts()[c].joint, hand.contacts()[c].local, F, Vec3::Zero()});
  }
  j["normal_forces"] = fj;
  j["pulling_contacts"] = negative;  // a negative normal force would pull on the object
  r.ok = rep.reproducible;
  r.undetermined = rep.singular;
  r.verdict = recursion_verdict(rep, hand, negative);
  return r;
}

/// The contact set of --contacts (every hand contact with a normal force when absent); NNLS when the
/// file or --nonnegative asks, which needs normal contacts only.
ContactSetFile recovery_contact_set(const HandCommandOptions& o, const HandModel& hand) {
  ContactSetFile set;
  if (o.contacts_file.empty()) {
    for (const auto& c : hand.contacts()) set.contacts.push_back({c.joint, c.local, c.normal, ContactModel::Normal, c.name});
  } else {
    set = read_contact_set(o.contacts_file, hand);
  }
  set.nonnegative = set.nonnegative || o.nonnegative;
  if (set.nonnegative)
    for (const auto& c : set.contacts)
      if (c.model != ContactModel::Normal)
        throw std::runtime_error(fmt::format("--nonnegative needs normal contacts only; '{}' is not", c.name));
  return set;
}

/// The least-squares solve's report into j: method, matched joints, rank, singular values, residual.
void least_squares_json(const ContactSetFile& set, const RecoveryReport& rep, const HandModel& hand, ordered_json& j) {
  j["method"] = set.nonnegative ? "non-negative least squares (Lawson-Hanson) on the normal magnitudes"
                                : "minimum-norm least squares by per-finger block elimination (thresholded SVDs)";
  ordered_json rows = ordered_json::array();
  for (int jj : set.joints) rows.push_back(hand.model().joints[jj].name);
  j["matched_joints"] = set.joints.empty() ? ordered_json("all") : rows;
  j["unknowns"] = rep.unknowns;
  j["rank"] = rep.rank;
  j["determined"] = rep.determined;
  j["sigma_max"] = rep.sigma_max;
  j["sigma_min"] = rep.sigma_min;
  j["residual_norm"] = rep.residual_norm;
  j["worst_joint"] = rep.worst_joint >= 0 ? ordered_json(hand.model().joints[rep.worst_joint].name) : ordered_json(nullptr);
  j["reproducible"] = rep.reproducible;
  if (rep.nonnegative) j["nnls"] = {{"iterations", rep.nnls_iterations}, {"converged", rep.nnls_converged}};
}

/// The least-squares verdict: rank deficient, not reproducible (naming the joint), or exact and unique.
std::string least_squares_verdict(const RecoveryReport& rep, const HandModel& hand) {
  std::string verdict;
  if (!rep.determined)
    verdict = fmt::format(
        "RANK DEFICIENT (singular posture or too many unknowns): rank {} of {} unknowns, "
        "sigma_min/sigma_max = {:.2e}; the minimum-norm forces are reported",
        rep.rank,
        rep.unknowns, rep.sigma_max > 0 ? rep.sigma_min / rep.sigma_max : 0.0);
  else if (!rep.reproducible)
    verdict = fmt::format("NOT REPRODUCIBLE exactly: least-squares residual {:.3g} N m, worst at {}", rep.residual_norm,
                          hand.model().joints[rep.worst_joint].name);
  else
    verdict = fmt::format("torques reproduced exactly (residual {:.2e} N m), forces unique", rep.residual_norm);
  if (rep.nonnegative && !rep.nnls_converged) verdict += "; NNLS hit its iteration limit";
  return verdict;
}

/// Any other contact set (--contacts, --nonnegative): minimum-norm least squares or NNLS; the report
/// and each contact's force and moment into j.
ForcesOutcome least_squares_forces(const HandCommandOptions& o, const HandStatics& st, const VecX& tau, ordered_json& j) {
  const HandModel& hand = st.hand();
  const ContactSetFile set = recovery_contact_set(o, hand);
  RecoveryOptions ro;
  ro.nonnegative = set.nonnegative;
  ro.joints = set.joints;
  ro.exact_singular_values = true;  // a report: the exact σ of the whole map
  ForceRecovery rec(hand, set.contacts, ro);
  VecX x(rec.num_unknowns());
  const RecoveryReport rep = rec.solve(st, tau, x);
  least_squares_json(set, rep, hand, j);
  ForcesOutcome r;
  r.csv = "contact,link,model,normal_force,fx,fy,fz,mx,my,mz\n";
  ordered_json cj = ordered_json::array();
  for (size_t i = 0; i < set.contacts.size(); ++i) {
    const auto& c = set.contacts[i];
    const int off = rec.offset(static_cast<int>(i));
    Vec3 F = Vec3::Zero(), M = Vec3::Zero();
    double fn = std::nan("");
    const Vec3 nw = st.data().A[c.joint].topLeftCorner<3, 3>() * c.normal;
    const char* model = "normal";
    if (c.model == ContactModel::Normal) {
      fn = x[off];
      F = fn * nw;
    } else {
      F = x.segment<3>(off);
      fn = F.dot(nw);
      model = "force";
      if (c.model == ContactModel::Wrench) M = x.segment<3>(off + 3), model = "wrench";
    }
    r.csv += fmt::format("{},{},{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}\n", c.name,
                         hand.model().joints[c.joint].name, model, fn, F.x(), F.y(), F.z(), M.x(), M.y(), M.z());
    cj.push_back({{"contact", c.name}, {"model", model}, {"force", {F.x(), F.y(), F.z()}}, {"moment", {M.x(), M.y(), M.z()}}});
    r.shown.push_back({c.joint, c.local, F, M});
  }
  j["contacts"] = cj;
  r.ok = rep.reproducible && rep.determined && (!rep.nonnegative || rep.nnls_converged);
  r.verdict = least_squares_verdict(rep, hand);
  return r;
}

/// The problem file's hand_grasp term's setup: exactly one (the report is of one grasp).
std::shared_ptr<const GraspSetup> single_grasp_setup(const LoadedProblem& lp, const std::string& path) {
  const auto setups = hand::grasp_setups_of(lp);
  if (setups.empty()) throw InputError(path, 0, 0, "the problem has no 'hand_grasp' term (docs/hand.md)");
  if (setups.size() > 1)
    throw InputError(path, 0, 0, fmt::format("the problem has {} 'hand_grasp' terms; the grasp report takes one", setups.size()));
  return setups.front();
}

/// The grasp at the solution, checked independently of the terms that imposed it: per contact its force,
/// distance to the surface and friction use, and the object's net force and moment (equilibrium).
struct GraspCheck {
  std::vector<Load> loads;
  std::vector<Vec3> positions, inward_normals;
  ordered_json contacts = ordered_json::array();
  Vec3 net_force, net_moment;  ///< N, N m: zero in equilibrium
  double worst_distance = 0.0, worst_friction = 0.0, min_normal = std::numeric_limits<double>::infinity();
};

/// The check at the solution x_opt (the statics st at its posture).
GraspCheck check_grasp(const GraspSetup& setup, const HandStatics& st, const ocp::OcpProblem& problem, const VecX& x_opt) {
  const HandModel& hand = *setup.hand;
  const hand::GraspObject& obj = setup.object;
  std::vector<Load> loads;
  std::vector<Vec3> positions, inward_normals;
  ordered_json contacts = ordered_json::array();
  Vec3 net_force = obj.mass * hand.model().gravity.head<3>() + setup.task_wrench.head<3>();
  Vec3 net_moment = setup.task_wrench.tail<3>();
  double worst_distance = 0.0, worst_friction = 0.0, min_normal = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < setup.contacts.size(); ++i) {
    const int c = setup.contacts[i];
    const Vec3 F = x_opt.segment<3>(problem.variable_offset(setup.forces[i]));
    const Vec3 x = st.contact_position(c);
    Vec3 nu;
    const double phi = obj.contact_distance(setup.faces[i], x, nu);
    const double fn = -F.dot(nu);
    const double ft = (F + fn * nu).norm();
    net_force += F;
    net_moment += (x - obj.position).cross(F);
    worst_distance = std::max(worst_distance, std::abs(phi));
    worst_friction = std::max(worst_friction, fn > 0 ? ft / fn : std::numeric_limits<double>::infinity());
    min_normal = std::min(min_normal, fn);
    loads.push_back({hand.contacts()[c].joint, hand.contacts()[c].local, F, Vec3::Zero()});
    positions.push_back(x);
    inward_normals.push_back(-nu);
    contacts.push_back({{"contact", hand.contacts()[c].name},
                        {"face", hand::box_face_name(setup.faces[i])},
                        {"position", {x.x(), x.y(), x.z()}},
                        {"force", {F.x(), F.y(), F.z()}},
                        {"normal_force", fn},
                        {"tangential_force", ft},
                        {"friction_used", fn > 0 ? ft / fn / setup.friction : -1.0},
                        {"distance_to_surface", phi},
                        {"normal_alignment", st.contact_normal(c).dot(nu)}});
  }
  return {std::move(loads),
          std::move(positions),
          std::move(inward_normals),
          std::move(contacts),
          net_force,
          net_moment,
          worst_distance,
          worst_friction,
          min_normal};
}

/// Grasp quality at the solution: the smallest singular value of the grasp matrix and the Ferrari–Canny ε.
struct GraspQuality {
  double sigma_min = 0.0;
  hand::EpsilonReport eps;
};

/// The quality of the checked grasp k, moments divided by the object's torque scale.
GraspQuality grasp_quality(const GraspCheck& k, const GraspSetup& setup) {
  const hand::GraspObject& obj = setup.object;
  GraspQuality g;
  // the grasp matrix's moment rows divided by the torque scale so that both halves are forces
  // (dimensionless ratio of the weakest to the unit wrench)
  auto G = hand::grasp_matrix(k.positions, obj.position);
  G.bottomRows<3>() /= obj.torque_scale();
  const Eigen::JacobiSVD<MatX> svd(G);
  g.sigma_min = svd.singularValues().size() >= 6 ? svd.singularValues()[5] : 0.0;
  // Ferrari–Canny ε (L1): the unit-normal-force friction-pyramid wrenches of all contacts at the solution
  g.eps = hand::ferrari_canny_epsilon(
      hand::friction_cone_wrenches(k.positions, k.inward_normals, obj.position, setup.friction, obj.torque_scale()));
  return g;
}

/// Per joint its angle, torque, limit and τ/limit (the injury indicator), and the largest |τ/limit|.
struct TorqueRatios {
  ordered_json joints = ordered_json::array();
  int worst = 0;
  double worst_ratio = 0.0;
};

/// The ratios of the torques tau that hold the grasp at the posture q.
TorqueRatios torque_ratios(const HandModel& hand, const VecX& q, const VecX& tau) {
  TorqueRatios t;
  for (int j = 0; j < hand.nq(); ++j) {
    const Joint& jt = hand.model().joints[j];
    const double ratio = tau[j] / limit_toward(jt, tau[j]);
    if (std::abs(ratio) > t.worst_ratio) t.worst_ratio = std::abs(ratio), t.worst = j;
    t.joints.push_back({{"joint", jt.name}, {"finger", hand.finger_names()[hand.finger_of_joint(j)]}, {"angle_deg", q[j] * 180 / M_PI}, {"torque", tau[j]}, {"limit", limit_toward(jt, tau[j])}, {"ratio", ratio}});
  }
  return t;
}

/// grasp.json's object: shape, mass, position and the shape's own sizes and axes.
ordered_json object_json(const hand::GraspObject& obj) {
  ordered_json o = {{"shape", obj.shape_name()}, {"mass", obj.mass}, {"position", {obj.position.x(), obj.position.y(), obj.position.z()}}};
  if (obj.shape == hand::GraspObject::Shape::Box) {
    o["size"] = {2 * obj.half_size.x(), 2 * obj.half_size.y(), 2 * obj.half_size.z()};
    o["x_axis"] = {obj.rotation(0, 0), obj.rotation(1, 0), obj.rotation(2, 0)};
    o["y_axis"] = {obj.rotation(0, 1), obj.rotation(1, 1), obj.rotation(2, 1)};
  } else {
    o["radius"] = obj.radius;
    if (obj.shape == hand::GraspObject::Shape::Cylinder) {
      o["length"] = obj.length;
      o["axis"] = {obj.axis().x(), obj.axis().y(), obj.axis().z()};
    }
  }
  return o;
}

/// grasp.json: the solve, the object, the largest torque ratio, the grasp quality, the checks, and per
/// contact and per joint what check_grasp and torque_ratios found.
ordered_json grasp_json(const std::string& path, bool solved, double objective_value, const GraspSetup& setup,
                        const VecX& q, const GraspCheck& k, double force_residual, double moment_residual,
                        const GraspQuality& quality, const TorqueRatios& t) {
  const HandModel& hand = *setup.hand;
  const hand::GraspObject& obj = setup.object;
  const hand::EpsilonReport& eps = quality.eps;
  ordered_json g;
  g["problem_file"] = path;
  g["status"] = solved ? "solved" : "failed";
  g["objective"] = setup.objective == "squares" ? "sum_i (tau_i/tau_max,i)^2" : "max_i |tau_i|/tau_max,i";
  g["objective_value"] = objective_value;
  g["object"] = object_json(obj);
  g["friction"] = setup.friction;
  g["max_torque_ratio"] = {{"joint", hand.model().joints[t.worst].name}, {"ratio", t.worst_ratio}};
  g["grasp_quality"] = {
      {"torque_scale_m", obj.torque_scale()},
      {"sigma_min", quality.sigma_min},
      {"sigma_min_measure", "smallest singular value of the grasp matrix (moment rows / torque scale)"},
      {"ferrari_canny_epsilon", eps.epsilon},
      {"epsilon_measure",
       "L1 Ferrari-Canny: radius of the largest origin-centred ball in the convex hull of the "
       "8-edge friction-pyramid wrenches of unit normal force (moments / torque scale)"},
      {"force_closure", eps.force_closure},
      {"wrench_rank", eps.rank},
      {"weakest_direction", std::vector<double>(eps.direction.data(), eps.direction.data() + eps.direction.size())}};
  g["checks"] = {{"equilibrium_force_residual_N", force_residual},
                 {"equilibrium_moment_residual_Nm", moment_residual},
                 {"max_distance_to_surface_m", k.worst_distance},
                 {"max_tangential_over_normal", k.worst_friction},
                 {"min_normal_force_N", k.min_normal}};
  g["contacts"] = k.contacts;
  g["joints"] = t.joints;
  g["posture_deg"] = posture_json(hand, q);
  return g;
}

}  // namespace

int run_hand_torques(const HandCommandOptions& o, std::ostream& out, std::ostream& err) {
  try {
    const auto hand = load_hand(o.hand_file.empty() ? default_hand_file() : o.hand_file);
    const VecX q = read_posture(o.posture_file, *hand);
    HandStatics st(*hand);
    st.set_posture(q);
    const std::vector<Load> loads = read_loads(o.loads_file, st);
    const std::filesystem::path dir = o.out_dir.empty() ? std::filesystem::path("results/hand") : std::filesystem::path(o.out_dir);
    const std::vector<std::string> paths = output_paths(dir, {"torques.csv", "posture.csv", "summary.json"});
    check_outputs(dir, paths, hand_inputs(o, {{o.posture_file, "posture"}, {o.loads_file, "loads"}}));
    VecX tau(hand->nq());
    st.torques(loads, tau);  // Eq. 11

    ordered_json j;
    j["command"] = "hand torques";
    j["hand_file"] = o.hand_file.empty() ? default_hand_file() : o.hand_file;
    j["posture_file"] = o.posture_file;
    j["loads_file"] = o.loads_file;
    j["convention"] = "loads are the forces the hand applies (world frame); tau = sum_k J_k^T F_k (Eq. 11), +tau = +q";
    j["posture_deg"] = posture_json(*hand, q);
    ordered_json fingers = ordered_json::object();
    int worst = 0;
    double worst_ratio = 0.0;
    for (int f = 0; f < static_cast<int>(hand->finger_names().size()); ++f) {
      ordered_json fj = ordered_json::object();
      for (int k = 0; k < hand->nq(); ++k)
        if (hand->finger_of_joint(k) == f) fj[hand->model().joints[k].name] = tau[k];
      fingers[hand->finger_names()[f]] = fj;
    }
    for (int k = 0; k < hand->nq(); ++k) {
      const double r = std::abs(tau[k] / limit_toward(hand->model().joints[k], tau[k]));
      if (r > worst_ratio) worst_ratio = r, worst = k;
    }
    j["torques"] = fingers;
    j["max_torque_ratio"] = {{"joint", hand->model().joints[worst].name}, {"ratio", worst_ratio}};
    j["loads"] = loads.size();

    const std::string csv = torques_csv(*hand, tau), pcsv = posture_csv(st, loads);
    std::optional<std::string> non_finite = non_finite_in_table(paths[0], csv);
    if (!non_finite) non_finite = non_finite_in_table(paths[1], pcsv);
    if (!non_finite) non_finite = non_finite_in_json(paths[2], j);
    write_outputs(dir, {{paths[0], csv}, {paths[1], pcsv}, {paths[2], j.dump(2) + "\n"}});
    if (!o.quiet) {
      out << torque_table(*hand, tau);
      out << fmt::format("largest tau/limit: {:.3f} at {}; wrote {}/torques.csv, posture.csv, summary.json\n",
                         worst_ratio, hand->model().joints[worst].name, dir.string());
    }
    return finite_or_fail(non_finite, 0, err);
  } catch (const std::exception& e) {
    err << "predyn: error: " << one_line(e.what()) << '\n';
    return 2;
  }
}

int run_hand_forces(const HandCommandOptions& o, std::ostream& out, std::ostream& err) {
  try {
    const auto hand = load_hand(o.hand_file.empty() ? default_hand_file() : o.hand_file);
    const VecX q = read_posture(o.posture_file, *hand);
    const VecX tau = read_torques_csv(o.torques_file, *hand);
    const std::filesystem::path dir = o.out_dir.empty() ? std::filesystem::path("results/hand") : std::filesystem::path(o.out_dir);
    const std::vector<std::string> paths = output_paths(dir, {"forces.csv", "posture.csv", "summary.json"});
    check_outputs(dir, paths,
                  hand_inputs(o, {{o.posture_file, "posture"}, {o.torques_file, "torques"}, {o.contacts_file, "contact set"}}));
    HandStatics st(*hand);
    st.set_posture(q);

    ordered_json j;
    j["command"] = "hand forces";
    j["hand_file"] = o.hand_file.empty() ? default_hand_file() : o.hand_file;
    j["posture_file"] = o.posture_file;
    j["torques_file"] = o.torques_file;
    j["posture_deg"] = posture_json(*hand, q);
    const ForcesOutcome f = o.contacts_file.empty() && !o.nonnegative ? recursion_forces(st, tau, j)
                                                                      : least_squares_forces(o, st, tau, j);
    j["verdict"] = f.verdict;
    j["exact_and_unique"] = f.ok;
    const std::string pcsv = posture_csv(st, f.shown);
    // a singular recursion leaves the forces it could not determine nan, by design (exit 1 already)
    std::optional<std::string> non_finite = f.undetermined ? std::nullopt : non_finite_in_table(paths[0], f.csv);
    if (!non_finite) non_finite = non_finite_in_table(paths[1], pcsv);
    if (!non_finite) non_finite = non_finite_in_json(paths[2], j);
    write_outputs(dir, {{paths[0], f.csv}, {paths[1], pcsv}, {paths[2], j.dump(2) + "\n"}});
    if (!o.quiet) out << f.csv;
    (f.ok ? out : err) << (f.ok ? "" : "predyn: ") << f.verdict << fmt::format("; wrote {}/forces.csv, posture.csv, summary.json\n", dir.string());
    return finite_or_fail(non_finite, f.ok ? 0 : 1, err);
  } catch (const std::exception& e) {
    err << "predyn: error: " << one_line(e.what()) << '\n';
    return 2;
  }
}

int run_hand_grasp(const std::string& path, const std::string& out_dir, bool quiet, std::ostream& out, std::ostream& err) {
  try {
    LoadedProblem lp = load_problem_file(path, task_terms());
    const auto setup = single_grasp_setup(lp, path);
    solvers::SolverOptions o = lp.solver;
    o.quiet = quiet;
    const std::filesystem::path dir = out_dir.empty() ? std::filesystem::path("results") / std::filesystem::path(path).stem()
                                                      : std::filesystem::path(out_dir);
    const std::vector<std::string> paths =
        output_paths(dir, {"solution.csv", "summary.json", "grasp.json", "grasp_torques.csv", "posture.csv"});
    check_outputs(dir, paths, problem_file_inputs(lp));
    solvers::SolveResult r;
    try {
      r = solvers::solve(*lp.problem, o);
    } catch (const std::invalid_argument& e) {  // options the solver rejects: point at the solver section
      throw InputError(lp.path, lp.solver_line, lp.solver_column, fmt::format("solver settings: {}", e.what()));
    }
    const bool solved = solvers::succeeded(r.status);

    // the grasp at the solution: posture, forces, and an independent check of what the terms imposed
    const HandModel& hand = *setup->hand;
    const ocp::PhaseId ph{setup->phase};
    const VecX q = lp.problem->sample(ph, 0, lp.problem->node_tau(ph, setup->node), r.x);
    HandStatics st(hand);
    st.set_posture(q);
    const GraspCheck k = check_grasp(*setup, st, *lp.problem, r.x);
    VecX tau(hand.nq());
    st.torques(k.loads, tau);  // Eq. 11 at the solution
    const GraspQuality quality = grasp_quality(k, *setup);
    const TorqueRatios t = torque_ratios(hand, q, tau);
    const Vec3 net_force = k.net_force, net_moment = k.net_moment;  // the equilibrium residuals reported
    const ordered_json g =
        grasp_json(path, solved, r.objective, *setup, q, k, net_force.norm(), net_moment.norm(), quality, t);

    const std::string csv = solution_csv(lp, r.x), tcsv = torques_csv(hand, tau), pcsv = posture_csv(st, k.loads);
    // friction use is infinite where a contact does not push (min_normal_force_N <= 0 says so)
    std::optional<std::string> non_finite = solution_csv_non_finite(lp, paths[0], csv);
    if (!non_finite) non_finite = non_finite_in_json(paths[2], g, {"/checks/max_tangential_over_normal", "/checks/min_normal_force_N"});
    if (!non_finite) non_finite = non_finite_in_table(paths[3], tcsv);
    if (!non_finite) non_finite = non_finite_in_table(paths[4], pcsv);
    write_outputs(dir, {{paths[0], csv}, {paths[1], summary_json(lp, o, r)}, {paths[2], g.dump(2) + "\n"}, {paths[3], tcsv}, {paths[4], pcsv}});
    if (!quiet) out << torque_table(hand, tau);
    (solved ? out : err) << fmt::format(
        "{}{} {}: {} iterations, {:.3f} s; largest tau/limit {:.3f} at {}; grasp quality sigma_min {:.3g}, epsilon {:.3g}; "
        "equilibrium residual {:.1e} N, {:.1e} N m; friction use <= {:.3f} of mu; wrote {}/grasp.json\n",
        solved ? "" : "predyn: ", solved ? "solved" : "FAILED to solve", path, r.iterations, r.wall_time, t.worst_ratio,
        hand.model().joints[t.worst].name, quality.sigma_min, quality.eps.epsilon, net_force.norm(), net_moment.norm(),
        k.worst_friction / setup->friction, dir.string());
    return finite_or_fail(non_finite, solved ? 0 : 1, err);
  } catch (const std::exception& e) {
    err << "predyn: error: " << one_line(e.what()) << '\n';
    return 2;
  }
}

}  // namespace predyn
