#pragma once
/// @file term_registry.hpp
/// The registries behind problem files (docs/problem-format.md): term types and collocation ODEs.
///
/// A term type is one function `void(const TermContext&)` that reads its `parameters` through the
/// context's checked accessors and adds instances to the OcpProblem through its public API
/// (add_constraint, add_integral_cost, add_minmax_epigraph, …) — the same calls a C++ program makes,
/// so a file and the C++ API build the same NLP. Registering a new term is one line:
///
///     registry.add("my_term", my_term, "one-line description");
///
/// Every error a factory detects is an InputError at the offending node (file, line, column, what
/// was expected); std::invalid_argument thrown by the OcpProblem API is converted by the loader.

#include <any>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dynamics/model.hpp"
#include "dynamics/yaml_reader.hpp"
#include "ocp/problem.hpp"

namespace predyn {

/// The unit of a channel component's numbers, which decides where "X deg" may be written.
enum class ComponentUnit {
  Plain,   ///< not a joint (a `dimension` phase, the brachistochrone's x, y, v): no deg
  Angle,   ///< a revolute joint's value or rate (rad, rad/s, rad/s²), the brachistochrone's θ: deg allowed
  Length,  ///< a prismatic joint's value or rate (m, m/s, m/s²): no deg
};

struct PhaseContact;  // terms/contact_terms.hpp

/// What the loader knows about a phase beyond the OcpProblem.
struct PhaseInfo {
  std::string name;
  ocp::PhaseId id;
  YAML::Node node;  ///< the phase's mapping (error positions)
  bool bspline = true;
  bool from_model = false;            ///< dimension is the model's nq (joint names name the components)
  std::string dynamics;               ///< collocation: the registered ODE name
  std::vector<std::string> channels;  ///< channel names by index (q, qd, qdd or x, u)
  /// Names of the components of every channel (channel index → names; "0", "1", … when nothing better).
  std::vector<std::vector<std::string>> component_names;
  /// The unit of every component of every channel (as component_names; an empty list: all Plain).
  std::vector<std::vector<ComponentUnit>> component_units;
  /// [q; q̇; q̈] of the model can be read at every node: a from_model B-spline phase (q, qd, qdd) or a
  /// from_model double_integrator collocation phase (x = (q, q̇), u = q̈).
  bool body_state = false;
  /// The phase's contact forces and carried loads (`contact:`, `loads:`; terms/contact_terms.hpp),
  /// null when it has neither: every torque term of the phase then uses τ − Σ Jᵀ F (torque_term).
  std::shared_ptr<const PhaseContact> contact;
};

/// Where in a phase a term applies (the term's `where`).
struct Where {
  enum class Kind { Start,
                    End,
                    Tau,
                    All,
                    Window };
  Kind kind = Kind::All;
  double tau = 0.0;               ///< Kind::Tau
  double begin = 0.0, end = 1.0;  ///< Kind::Window
  static Where all() { return {}; }
};

/// One point of a phase: a node, or (B-spline phases only) a normalized time between nodes.
struct PhasePoint {
  int node = -1;
  double tau = -1.0;
};

/// What a term factory hands back to the code that loaded the file, beyond the NLP: e.g. the
/// `hand_grasp` term's object, contacts and force variables for the grasp report. `value` holds a
/// std::shared_ptr<const T> (see TermContext::attach and artifacts_of in problem_file.hpp).
struct TermArtifact {
  std::string term_name, term_type;
  std::any value;
};

/// Everything a term factory sees: its YAML mapping with checked accessors, the problem being
/// built, the phases by name and the body model (if the file names one).
class TermContext {
 public:
  /// `artifacts` (may be null: attach() is then a no-op) collects what factories attach.
  TermContext(const YamlReader& reader, const YAML::Node& term, ocp::OcpProblem& problem,
              const std::vector<PhaseInfo>& phases, const Model* model,
              std::vector<TermArtifact>* artifacts = nullptr);

  /// Leaves a typed handle for the loader's caller (LoadedProblem::artifacts), tagged with this
  /// term's name and type. Setup-time only.
  template <class T>
  void attach(std::shared_ptr<const T> value) const {
    if (artifacts_) artifacts_->push_back({name_, type_, std::any(std::move(value))});
  }

  const YamlReader& reader() const { return reader_; }
  const YAML::Node& node() const { return node_; }
  const std::string& type() const { return type_; }
  /// The term's `name` (default: its type); names its constraint rows and cost in reports.
  const std::string& name() const { return name_; }
  ocp::OcpProblem& problem() const { return problem_; }

  /// The `parameters` mapping after rejecting keys not in `allowed` (an empty mapping when absent).
  YAML::Node parameters(const std::vector<std::string>& allowed) const;
  /// params[key], or an InputError naming the missing parameter.
  YAML::Node require(const YAML::Node& params, const std::string& key) const;

  /// The phase named by the term's `phase` (required).
  const PhaseInfo& phase() const;
  /// The phase named by `n` (e.g. continuity's `to`); InputError listing the phases when unknown.
  const PhaseInfo& phase_named(const YAML::Node& n) const;
  /// The term's `weight` (default 1). Calling it marks the term as a cost: constraint factories do
  /// not call it, and the loader then rejects a `weight` key.
  double weight() const;
  /// The term's `where`, or `fallback` when absent (std::nullopt: `where` is required).
  Where where(std::optional<Where> fallback = std::nullopt) const;
  /// The single point of `w` (start, end, {tau: x}); collocation phases need τ on a node.
  PhasePoint point(const PhaseInfo& phase, const Where& w) const;
  /// The nodes of `w`: start, end, a τ that is a node, all, or those with τ in the window.
  std::vector<int> nodes(const PhaseInfo& phase, const Where& w) const;

  /// Channel index of the name in `n` (InputError listing the phase's channels).
  int channel(const PhaseInfo& phase, const YAML::Node& n) const;
  /// Components listed in `n` (indices or component names, e.g. joint names); all when absent.
  std::vector<int> components(const PhaseInfo& phase, int channel, const YAML::Node& n) const;
  std::vector<std::string> component_names(const PhaseInfo& phase, int channel, const std::vector<int>& components) const;
  /// Inputs selecting `components` (in that order) of `channel` at `point`.
  std::vector<ocp::Input> channel_inputs(const PhaseInfo& phase, int channel, const std::vector<int>& components,
                                         const PhasePoint& point) const;
  /// [q; q̇; q̈] inputs at `node` (PhaseInfo::body_state phases; InputError otherwise).
  std::vector<ocp::Input> body_inputs(const PhaseInfo& phase, int node) const;
  /// [q; q̇; q̈] inputs at a node or, on B-spline phases, at a τ between nodes.
  std::vector<ocp::Input> body_inputs(const PhaseInfo& phase, const PhasePoint& point) const;
  /// The generalized force the actuators supply at `joints` on `phase`: τ(q, q̇, q̈) of Eq. 1
  /// (JointTorqueTerm) or, where the phase has contact forces or loads (PhaseInfo::contact), the net
  /// τ − Σ_c J_cᵀ F_c − Σ_l J_lᵀ F_l (ContactTorqueTerm, with the phase's passive torques). Every torque term
  /// builds its rows on this, with torque_inputs().
  std::shared_ptr<ocp::Term> torque_term(const PhaseInfo& phase, const std::vector<int>& joints) const;
  /// The inputs of torque_term() at a point: [q; q̇; q̈] and, with contact forces, the node's forces.
  /// With contact forces only nodes (they are node variables): InputError at `at` between nodes.
  std::vector<ocp::Input> torque_inputs(const PhaseInfo& phase, const PhasePoint& point,
                                        const YAML::Node& at = YAML::Node()) const;
  /// The inputs of torque_term() at force sample `b` inside node interval `k` of a phase with
  /// contact force samples (`samples_between_nodes`): [q; q̇; q̈] at the sample's τ and its forces.
  std::vector<ocp::Input> sample_torque_inputs(const PhaseInfo& phase, int k, int b) const;
  /// The node intervals [k, k + 1] of `nodes` (sorted) whose force samples a torque term holds on
  /// too: both ends in the set, on a phase with contact force samples and no loads (else none).
  std::vector<int> sampled_intervals(const PhaseInfo& phase, const std::vector<int>& nodes) const;
  /// The points of `w` for a node-set term: its nodes (as nodes()) and, when `between` > 0, that many
  /// evenly spaced τ inside each interval between consecutive nodes of the set (B-spline phases only:
  /// a constraint there holds between the nodes too; InputError at `between_node` on collocation).
  std::vector<PhasePoint> points(const PhaseInfo& phase, const Where& w, int between,
                                 const YAML::Node& between_node = YAML::Node()) const;
  /// The `between_nodes` parameter of a node-set constraint: an integer in [0, 100], 0 when absent.
  int between_nodes(const YAML::Node& params) const;

  /// `size` numbers: a list, or one number for all.
  Eigen::VectorXd values(const YAML::Node& n, const std::string& what, int size, bool allow_infinite = false) const;
  /// Bounds from params: `value` (equality) or `lower` and/or `upper` (±.inf allowed, absent = unbounded).
  std::pair<Eigen::VectorXd, Eigen::VectorXd> bounds(const YAML::Node& params, int size) const;
  /// values() of the `components` of `channel` (one number per component, or one for all): where a
  /// component is an angle (ComponentUnit::Angle) a number may be "X deg", read as X·π/180 in the
  /// channel's unit (rad, rad/s, rad/s²); "X deg" on any other component is an InputError saying why.
  Eigen::VectorXd channel_values(const PhaseInfo& phase, int channel, const std::vector<int>& components,
                                 const YAML::Node& n, const std::string& what, bool allow_infinite = false) const;
  /// bounds() of the `components` of `channel`, angle-aware as channel_values().
  std::pair<Eigen::VectorXd, Eigen::VectorXd> channel_bounds(const YAML::Node& params, const PhaseInfo& phase,
                                                             int channel, const std::vector<int>& components) const;

  const Model* model() const { return model_; }
  /// The model, or an InputError at `type`: this term needs a top-level `model:`.
  const Model& require_model() const;
  /// Joint indices named in `n` (a list of joint names); the actuated joints when absent.
  std::vector<int> joints(const YAML::Node& n) const;
  /// The model's named point named by `n` (InputError listing the model's points when unknown).
  const NamedPoint& model_point(const YAML::Node& n) const;

  /// InputError at `n`, prefixed with "term '<name>' (<type>): ".
  [[noreturn]] void fail(const YAML::Node& n, const std::string& message) const;

  /// For the loader, after the factory ran: rejects `phase`, `where` or `weight` keys it did not use.
  void check_unused() const;

 private:
  const YamlReader& reader_;
  YAML::Node node_;
  ocp::OcpProblem& problem_;
  const std::vector<PhaseInfo>& phases_;
  const Model* model_;
  std::vector<TermArtifact>* artifacts_ = nullptr;
  std::string type_, name_;
  mutable bool used_phase_ = false, used_where_ = false, used_weight_ = false;
};

using TermFactory = std::function<void(const TermContext&)>;

/// Term type name → factory.
class TermRegistry {
 public:
  /// The generic and body terms: boundary, path_bounds, integral_squares, minmax, minimum_time,
  /// continuity, periodicity, joint_torque_squares, joint_torque_minmax (docs/problem-format.md).
  /// Tasks add their own terms to a copy (problems/tasks.hpp: every shipped task's).
  static const TermRegistry& builtin();

  /// Registers `type`; throws std::invalid_argument if it exists already.
  void add(const std::string& type, TermFactory factory, std::string summary = {});
  /// nullptr when unknown.
  const TermFactory* find(const std::string& type) const;
  std::vector<std::string> names() const;  ///< sorted
  const std::string& summary(const std::string& type) const;

 private:
  std::map<std::string, std::pair<TermFactory, std::string>> entries_;
};

/// What a collocation phase's `dynamics` entry sees.
struct OdeContext {
  const YamlReader& reader;
  YAML::Node node;            ///< the `dynamics` value: a name, or a mapping with `type` and parameters
  int dimension = -1;         ///< the phase's `dimension` (or the model's nq with from_model); −1 when absent
  YAML::Node dimension_node;  ///< for error positions (may be undefined)
  const Model* model = nullptr;
  bool from_model = false;
  /// The parameters mapping (node minus `type`), after rejecting keys not in `allowed`.
  YAML::Node parameters(const std::vector<std::string>& allowed) const;
};

/// A registered ODE ẋ = f(x, u): a Term with inputs [x (nx), u (nu)] and outputs ẋ (nx).
struct OdeModel {
  std::shared_ptr<ocp::Term> ode;
  int nx = 0, nu = 0;
  std::vector<std::string> x_names, u_names;    ///< component names (empty: indices)
  std::vector<ComponentUnit> x_units, u_units;  ///< component units (empty: all Plain)
  bool body_state = false;                      ///< x = (q, q̇), u = q̈ of the model (see PhaseInfo)
};

using OdeFactory = std::function<OdeModel(const OdeContext&)>;

/// ODE name → factory.
class OdeRegistry {
 public:
  /// double_integrator (needs a dimension n: x = (q, v) ∈ R²ⁿ, u = a ∈ Rⁿ) and brachistochrone
  /// (x = (x, y, v), u = θ; parameter gravity, default 9.81).
  static const OdeRegistry& builtin();
  void add(const std::string& name, OdeFactory factory);
  const OdeFactory* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, OdeFactory> entries_;
};

/// "a, b, c".
std::string join_names(const std::vector<std::string>& names);

/// A cost's per-component `weights` (`size` numbers, or one for all), each >= 0: a negative one would
/// maximize its part (InputError at the offending number).
Eigen::VectorXd cost_weights(const TermContext& c, const YAML::Node& n, int size);

/// The components of a channel, `size` numbers in `n` (a list, or one for all; ±.inf when
/// `allow_infinite`): "X deg" is X·π/180 where `units` says Angle (an empty `units`: none is), and an
/// InputError naming the component and its unit elsewhere. `names` name the components in messages.
Eigen::VectorXd component_values(const YamlReader& reader, const YAML::Node& n, const std::string& what,
                                 const std::vector<ComponentUnit>& units, const std::vector<std::string>& names,
                                 bool allow_infinite);
/// Throws InputError at `n` when it is written "X deg": `what` is not an angle (a duration, a weight,
/// a torque); does nothing otherwise (the caller then reads the number as usual).
void reject_degrees(const YamlReader& reader, const YAML::Node& n, const std::string& what);

}  // namespace predyn
