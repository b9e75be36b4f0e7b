// Ipopt adapter: an Ipopt::TNLP over ocp::Nlp. Ipopt's own output is off (print_level 0, no banner,
// no ipopt.opt file); progress is our own one line per iteration on stderr.
#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "solvers/adapters.hpp"

namespace predyn::solvers::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;
using CMap = Eigen::Map<const ocp::VecX>;
using Map = Eigen::Map<ocp::VecX>;

const char* status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Ipopt_Status";
}

SolveStatus map_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return SolveStatus::Success;
    case Ipopt::Solved_To_Acceptable_Level: return SolveStatus::AcceptableLevel;
    case Ipopt::Infeasible_Problem_Detected: return SolveStatus::LocalInfeasibility;
    case Ipopt::Maximum_Iterations_Exceeded: return SolveStatus::MaxIterations;
    case Ipopt::Maximum_CpuTime_Exceeded: return SolveStatus::MaxTime;
    // Tiny steps usually mean "as converged as the scaling allows", but not to the tolerance asked.
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::Restoration_Failed:
    case Ipopt::Error_In_Step_Computation:
    case Ipopt::Invalid_Number_Detected: return SolveStatus::NumericalError;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition: return SolveStatus::InvalidProblem;
    default: return SolveStatus::Failed;  // diverging, feasible point of a square problem, exceptions …
  }
}

/// Names of registered options close to `name` (shared prefix or substring), for the error message:
/// Ipopt has ~300 options, listing all of them would bury the answer.
std::string similar_options(Ipopt::IpoptApplication& app, const std::string& name) {
  std::vector<std::string> hits;
  const std::string stem = name.substr(0, std::min<size_t>(name.size(), 4));
  for (const auto& [option, _] : app.RegOptions()->RegisteredOptionsList()) {
    const bool related = (!stem.empty() && option.starts_with(stem)) ||
                         (name.size() >= 3 && option.find(name) != std::string::npos) ||
                         (option.size() >= 3 && name.find(option) != std::string::npos);
    if (related) hits.push_back(option);
  }
  if (hits.empty()) return "";
  if (hits.size() > 12) hits.resize(12);
  std::string out = "; similar Ipopt options: ";
  for (size_t k = 0; k < hits.size(); ++k) out += (k ? ", " : "") + hits[k];
  return out;
}

std::string valid_range(const Ipopt::RegisteredOption& o) {
  const auto bound = [&](bool has, bool strict, double v, bool lower) {
    if (!has) return std::string(lower ? "(-inf" : "+inf)");
    return lower ? fmt::format("{}{}", strict ? "(" : "[", v) : fmt::format("{}{}", v, strict ? ")" : "]");
  };
  if (o.Type() == Ipopt::OT_Integer)
    return bound(o.HasLower(), false, o.HasLower() ? o.LowerInteger() : 0, true) + ", " +
           bound(o.HasUpper(), false, o.HasUpper() ? o.UpperInteger() : 0, false);
  if (o.Type() == Ipopt::OT_Number)
    // Ipopt leaves the strictness flag of an absent bound uninitialized: read it only when present.
    return bound(o.HasLower(), o.HasLower() && o.LowerStrict(), o.HasLower() ? o.LowerNumber() : 0, true) + ", " +
           bound(o.HasUpper(), o.HasUpper() && o.UpperStrict(), o.HasUpper() ? o.UpperNumber() : 0, false);
  std::string out = "one of ";
  const auto strings = o.GetValidStrings();
  for (size_t k = 0; k < strings.size(); ++k) out += (k ? ", " : "") + strings[k].value_;
  return out;
}

/// Checks name, type and value against Ipopt's registry before setting, so that a bad option gets
/// a precise message (and Ipopt prints nothing); throws std::invalid_argument.
void set_passthrough(Ipopt::IpoptApplication& app, const std::string& name, const OptionValue& value) {
  const Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = app.RegOptions()->GetOption(name);
  if (!Ipopt::IsValid(option))
    throw std::invalid_argument(fmt::format("unknown Ipopt option '{}'{}", name, similar_options(app, name)));
  const auto type = option->Type();
  const auto reject = [&](const std::string& given) {
    return std::invalid_argument(
        fmt::format("Ipopt option '{}' = {} is invalid; valid: {}", name, given, valid_range(*option)));
  };
  Ipopt::OptionsList& list = *app.Options();
  bool ok = false;
  if (const int* i = std::get_if<int>(&value)) {
    if (type == Ipopt::OT_Integer) {
      if (!option->IsValidIntegerSetting(*i)) throw reject(std::to_string(*i));
      ok = list.SetIntegerValue(name, *i);
    } else if (type == Ipopt::OT_Number) {  // {"tol", 1} means 1.0
      if (!option->IsValidNumberSetting(*i)) throw reject(std::to_string(*i));
      ok = list.SetNumericValue(name, *i);
    } else {
      throw reject(fmt::format("{} (an int)", *i));
    }
  } else if (const double* d = std::get_if<double>(&value)) {
    if (type != Ipopt::OT_Number) throw reject(fmt::format("{} (a double)", *d));
    if (!option->IsValidNumberSetting(*d)) throw reject(fmt::format("{}", *d));
    ok = list.SetNumericValue(name, *d);
  } else {
    const std::string& s = std::get<std::string>(value);
    if (type != Ipopt::OT_String) throw reject(fmt::format("\"{}\" (a string)", s));
    if (!option->IsValidStringSetting(s)) throw reject(fmt::format("\"{}\"", s));
    ok = list.SetStringValue(name, s);
  }
  if (!ok) throw std::invalid_argument(fmt::format("Ipopt rejected option '{}'", name));
}

/// The TNLP: forwards every callback to the Nlp and records progress and the final point.
class IpoptProblem final : public Ipopt::TNLP {
 public:
  IpoptProblem(ocp::Nlp& problem, const ProblemData& data, bool exact_hessian, const SolverOptions& options,
               double lower_inf, double upper_inf)
      : problem_(problem), data_(data), exact_hessian_(exact_hessian), options_(options), lower_inf_(lower_inf), upper_inf_(upper_inf) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = data_.n;
    m = data_.m;
    nnz_jac_g = problem_.jacobian_structure().size();
    nnz_h_lag = exact_hessian_ ? problem_.hessian_structure().size() : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    const auto lower = [&](double b) { return finite_bound(b) ? b : lower_inf_; };
    const auto upper = [&](double b) { return finite_bound(b) ? b : upper_inf_; };
    for (Index j = 0; j < n; ++j) x_l[j] = lower(data_.x_lower[j]), x_u[j] = upper(data_.x_upper[j]);
    for (Index i = 0; i < m; ++i) g_l[i] = lower(data_.g_lower[i]), g_u[i] = upper(data_.g_upper[i]);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) Map(x, n) = data_.x0;
    // Only asked for with warm_start_init_point=yes: no multipliers are known, start from zero.
    if (init_z) Map(z_L, n).setZero(), Map(z_U, n).setZero();
    if (init_lambda) Map(lambda, m).setZero();
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    return guarded([&] { f = problem_.objective(CMap(x, n)); });
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    return guarded([&] {
      Map out(grad, n);
      problem_.objective_gradient(CMap(x, n), out);
    });
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return guarded([&] {
      Map out(g, m);
      problem_.constraints(CMap(x, n), out);
    });
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) return copy_structure(problem_.jacobian_structure(), rows, cols);
    return guarded([&] {
      Map out(values, nele);
      problem_.jacobian_values(CMap(x, n), out);
    });
  }
  bool eval_h(Index n, const Number* x, bool, Number sigma, Index m, const Number* lambda, bool, Index nele,
              Index* rows, Index* cols, Number* values) override {
    if (!exact_hessian_) return false;
    if (!values) return copy_structure(problem_.hessian_structure(), rows, cols);
    return guarded([&] {
      Map out(values, nele);
      problem_.hessian_values(CMap(x, n), sigma, CMap(lambda, m), out);
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number objective, Number inf_pr,
                             Number inf_du, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* cq) override {
    iterations_ = iter;
    const double elapsed = seconds_since(data_.start);
    if (!options_.quiet) {
      if (!header_printed_) {
        fmt::print(stderr, "{:>5}  {:>15}  {:>9}  {:>9}  {:>9}\n", "iter", "objective", "inf_pr", "inf_du",
                   "elapsed");
        header_printed_ = true;
      }
      // The callback's inf_pr is the scaled residual of Ipopt's slack reformulation (c(x) − s); the
      // unscaled violation of g_L ≤ g ≤ g_U is what Ipopt's own log shows and what users expect.
      // (In the restoration phase cq is the restoration problem's: keep the callback's value.)
      if (mode == Ipopt::RegularMode && cq) inf_pr = cq->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX);
      // "r": restoration phase, as in Ipopt's own log.
      fmt::print(stderr, "{:>4}{}  {:>15.8e}  {:>9.2e}  {:>9.2e}  {:>8.2f}s\n", iter,
                 mode == Ipopt::RestorationPhaseMode ? 'r' : ' ', objective, inf_pr, inf_du, elapsed);
    }
    if (!evaluation_error_.empty()) return false;  // an evaluation threw: stop rather than limp on
    // max_cpu_time is CPU time; this enforces the wall-clock limit we promise.
    if (elapsed > options_.max_wall_time) {
      wall_time_exceeded_ = true;
      return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U,
                         Index m, const Number*, const Number* lambda, Number objective, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    finalized_ = true;
    x_ = CMap(x, n);
    bound_multipliers_ = CMap(z_U, n) - CMap(z_L, n);
    multipliers_ = CMap(lambda, m);
    objective_ = objective;
  }

  ocp::VecX x_, multipliers_, bound_multipliers_;
  double objective_ = NAN;
  bool finalized_ = false;
  int iterations_ = 0;
  bool wall_time_exceeded_ = false;
  std::string evaluation_error_;  ///< first exception thrown by an evaluation

 private:
  /// Exceptions must not cross Ipopt: a throwing evaluation becomes an evaluation error (false).
  template <class F>
  bool guarded(F&& evaluate) {
    try {
      evaluate();
      return true;
    } catch (const std::exception& e) {
      if (evaluation_error_.empty()) evaluation_error_ = e.what();
    } catch (...) {
      if (evaluation_error_.empty()) evaluation_error_ = "unknown exception";
    }
    return false;
  }
  static bool copy_structure(const ocp::Triplets& t, Index* rows, Index* cols) {
    std::copy(t.rows.begin(), t.rows.end(), rows);
    std::copy(t.cols.begin(), t.cols.end(), cols);
    return true;
  }

  ocp::Nlp& problem_;
  const ProblemData& data_;
  const bool exact_hessian_;
  const SolverOptions& options_;
  const double lower_inf_, upper_inf_;
  bool header_printed_ = false;
};

class IpoptAdapter final : public Adapter {
 public:
  explicit IpoptAdapter(const SolverOptions& options) : options_(options), app_(new Ipopt::IpoptApplication()) {
    Ipopt::OptionsList& list = *app_->Options();
    // Before Initialize: silence the console journal and the banner, and read no ipopt.opt file
    // from the working directory (results must not depend on where the program runs).
    list.SetIntegerValue("print_level", 0);
    list.SetStringValue("sb", "yes");
    list.SetStringValue("option_file_name", "");
    if (const auto it = options.passthrough.find("print_level"); it != options.passthrough.end())
      set_passthrough(*app_, it->first, it->second);  // the journal's level is fixed by Initialize
    if (app_->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialize");

    // The caller's options first, ours only where the caller set nothing.
    for (const auto& [name, value] : options.passthrough) set_passthrough(*app_, name, value);
    list.SetNumericValueIfUnset("tol", options.tolerance);
    list.SetNumericValueIfUnset("constr_viol_tol", options.tolerance);
    list.SetIntegerValueIfUnset("max_iter", options.max_iterations);
    // Ipopt 3.11 has no wall-clock limit; CPU time ≈ wall time with Debian's sequential MUMPS and
    // reference BLAS. intermediate_callback enforces the wall-clock limit as well.
    list.SetNumericValueIfUnset("max_cpu_time", options.max_wall_time);
    // Debian builds Ipopt with MUMPS only; say so rather than rely on the compiled-in default.
    list.SetStringValueIfUnset("linear_solver", "mumps");
    // MUMPS' own choice (mumps_pivot_order 7, "automatic") picks SCOTCH for the walking stages'
    // KKT systems (B-spline control points shared by neighbouring nodes: banded with dense
    // node-local blocks). Approximate minimum degree needs 3× fewer flops there: on the normal
    // stride's 10,534-row system 6.1e7 against 1.7e8, 28 ms against 39 ms per factorization.
    list.SetIntegerValueIfUnset("mumps_pivot_order", 0);
    // Ipopt asks MUMPS for 11x its workspace estimate (mumps_mem_percent 1000). That block is
    // larger than glibc's mmap threshold, so every factorization maps fresh pages and the kernel
    // zeroes them: 2.2 s of system time in the normal stride's 8.1 s. Twice the estimate is
    // enough for the delayed pivots seen here (same iterates), and if MUMPS ever runs short
    // (INFO(1) = -8/-9) Ipopt doubles the percentage and refactorizes.
    list.SetIntegerValueIfUnset("mumps_mem_percent", 100);
    // Ipopt relaxes every bound by bound_relax_factor (1e-8 relative, at least 1e-8) while it
    // iterates, and by default projects its final point back onto the original bounds. That
    // projection moves variables the convergence test never saw: a ground force in body weights
    // at its lower bound moves by up to 1e-8 BW, and the balance rows it enters, in newtons, move by
    // ~7e-6 (measured on the running initial stage: 8.1e-6 N after Solve_Succeeded, 8.2e-7 without
    // the projection). The point Ipopt tested is the one returned; its bounds hold to the same 1e-8
    // that every iterate's did.
    list.SetStringValueIfUnset("honor_original_bounds", "no");
  }

  void run(ocp::Nlp& problem, const ProblemData& data, SolveResult& result) override {
    Ipopt::OptionsList& list = *app_->Options();
    std::string approximation;
    const bool exact_requested = options_.hessian == HessianMode::Exact && problem.has_hessian();
    list.SetStringValueIfUnset("hessian_approximation", exact_requested ? "exact" : "limited-memory");
    list.GetStringValue("hessian_approximation", approximation, "");
    const bool exact = approximation == "exact";
    if (exact && !problem.has_hessian()) {
      result.status = SolveStatus::InvalidProblem;
      result.solver_status = "hessian_approximation=exact, but the problem has no Hessian";
      return;
    }
    double lower_inf = -kInfiniteBound, upper_inf = kInfiniteBound;
    list.GetNumericValue("nlp_lower_bound_inf", lower_inf, "");
    list.GetNumericValue("nlp_upper_bound_inf", upper_inf, "");

    Ipopt::SmartPtr<IpoptProblem> tnlp = new IpoptProblem(problem, data, exact, options_, lower_inf, upper_inf);
    const Ipopt::ApplicationReturnStatus status = app_->OptimizeTNLP(GetRawPtr(tnlp));

    result.solver_status = status_text(status);
    result.status = map_status(status);
    if (status == Ipopt::Invalid_Option) {  // a value Ipopt only checks at solve time: a caller error
      std::string given;
      for (const auto& [name, value] : options_.passthrough)
        given += (given.empty() ? "" : ", ") + name + "=" +
                 std::visit([](const auto& v) { return fmt::format("{}", v); }, value);
      throw std::invalid_argument(fmt::format(
          "Ipopt rejected the options at solve time (Invalid_Option), e.g. a linear_solver this build lacks "
          "(Debian's Ipopt has mumps only); passthrough: {}",
          given.empty() ? "none" : given));
    }
    if (!tnlp->evaluation_error_.empty()) {
      result.status = SolveStatus::NumericalError;
      result.solver_status += "; an evaluation threw: " + tnlp->evaluation_error_;
    } else if (status == Ipopt::User_Requested_Stop && tnlp->wall_time_exceeded_) {
      result.status = SolveStatus::MaxTime;
      result.solver_status += fmt::format("; wall time {:.3g} s exceeded", options_.max_wall_time);
    }
    if (tnlp->finalized_) {
      result.x = tnlp->x_;
      result.constraint_multipliers = tnlp->multipliers_;
      result.bound_multipliers = tnlp->bound_multipliers_;
      result.objective = tnlp->objective_;
    } else {
      result.objective = NAN;  // Ipopt stopped before it had an iterate (result.x stays x0)
    }
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app_->Statistics();
    result.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : tnlp->iterations_;
  }

 private:
  const SolverOptions options_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

}  // namespace

std::unique_ptr<Adapter> make_ipopt_adapter(const SolverOptions& options) {
  return std::make_unique<IpoptAdapter>(options);
}

}  // namespace predyn::solvers::detail
