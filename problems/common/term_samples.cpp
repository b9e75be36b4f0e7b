#include "problems/common/term_samples.hpp"

#include "ocp/terms.hpp"
#include "problems/common/body_terms.hpp"
#include "problems/common/dynamics_checks.hpp"
#include "problems/common/terms/contact_terms.hpp"
#include "problems/common/terms/cost_terms.hpp"
#include "problems/common/terms/point_terms.hpp"
#include "problems/common/terms/torque_terms.hpp"
#include "problems/common/terms/whole_body_terms.hpp"

namespace predyn {

std::vector<ocp::TermSample> term_samples(const Model& model) {
  using namespace ocp;
  std::vector<TermSample> s;
  auto uniform = [](int n, double scale) {
    return [n, scale](std::mt19937& rng) {
      std::uniform_real_distribution<double> u(-scale, scale);
      return VecX(VecX::NullaryExpr(n, [&] { return u(rng); }));
    };
  };
  const int n = model.nq;
  auto body_state = [&model](std::mt19937& rng) { return random_state(model, "q,qd,qdd", rng); };

  MatX A(2, 3);
  A << 1, 0, -2, 0.5, 3, 0;
  s.push_back({"linear", std::make_shared<LinearTerm>(A, (VecX(2) << 0.1, -0.2).finished()), uniform(3, 2.0)});
  s.push_back({"difference", LinearTerm::difference(3, {0, 2}, (VecX(2) << 1.0, 0.0).finished()), uniform(6, 2.0)});
  s.push_back({"weighted_squares", std::make_shared<WeightedSquaresTerm>((VecX(3) << 1, 2, 0.5).finished()), uniform(3, 2.0)});
  s.push_back({"double_integrator", std::make_shared<DoubleIntegratorOde>(2), uniform(6, 2.0)});
  s.push_back({"brachistochrone", std::make_shared<BrachistochroneOde>(9.81), uniform(4, 2.0)});
  auto ode = std::make_shared<DoubleIntegratorOde>(1);
  s.push_back({"trapezoidal_defect", std::make_shared<CollocationDefect>(ode, 2, 1, 10, false, -1.0), uniform(7, 2.0)});
  s.push_back({"hermite_simpson_defect", std::make_shared<CollocationDefect>(ode, 2, 1, 10, true, 2.0), uniform(9, 2.0)});

  auto torque = std::make_shared<JointTorqueTerm>(model);
  s.push_back({"joint_torque", torque, body_state});
  s.push_back({"sum_of_squares(joint_torque)",
               std::make_shared<SumOfSquaresTerm>(std::make_shared<JointTorqueTerm>(model), VecX::Constant(1, 1e-3)),
               body_state});
  const int nt = torque->num_outputs();
  s.push_back({"epigraph(joint_torque)",
               std::make_shared<EpigraphTerm>(std::make_shared<JointTorqueTerm>(model), VecX::Constant(nt, 0.01)),
               [body_state](std::mt19937& rng) {
                 VecX x = body_state(rng);
                 x.conservativeResize(x.size() + 1);
                 x[x.size() - 1] = 1.0;
                 return x;
               }});
  const std::vector<PassiveJointTorque> passive = sample_passive_law(model);
  if (!passive.empty())
    s.push_back({"joint_torque(passive)", std::make_shared<JointTorqueTerm>(model, std::vector<int>{}, passive),
                 body_state});
  if (!model.points.empty()) {
    const NamedPoint& p = model.points.front();
    s.push_back({"point_position", std::make_shared<PointPositionTerm>(model, p.joint, p.position, p.name),
                 [&model](std::mt19937& rng) { return random_state(model, "q", rng); }});
    std::vector<ContactTorqueTerm::Contact> contacts;
    for (const NamedPoint& q : model.points) contacts.push_back({q.joint, q.position});
    std::vector<int> rows(n);
    for (int j = 0; j < n; ++j) rows[j] = j;
    const int nc = static_cast<int>(contacts.size());
    auto with_forces = [body_state, nc](std::mt19937& rng) {
      std::uniform_real_distribution<double> u(-100, 100);
      VecX x = body_state(rng);
      const auto m = x.size();
      x.conservativeResize(m + 3 * nc);
      for (int i = 0; i < 3 * nc; ++i) x[m + i] = u(rng);
      return x;
    };
    s.push_back({"contact_torque", std::make_shared<ContactTorqueTerm>(model, contacts, rows), with_forces});
    if (!passive.empty())
      s.push_back({"contact_torque(passive)", std::make_shared<ContactTorqueTerm>(model, contacts, rows, 1.0, passive),
                   with_forces});
    // the walking's sample: the first rows a constraint, the others in the epigraph (bound z last)
    if (n > 2)
      s.push_back({"epigraph(contact_torque) with constraint rows",
                   std::make_shared<EpigraphTerm>(std::make_shared<ContactTorqueTerm>(model, contacts, rows),
                                                  VecX::Constant(n - 2, 0.01), VecX::Constant(n - 2, 0.02), 2),
                   [with_forces](std::mt19937& rng) {
                     VecX x = with_forces(rng);
                     x.conservativeResize(x.size() + 1);
                     x[x.size() - 1] = 1.0;
                     return x;
                   }});
  }
  {  // a point of the ZMP's support polygon check: A zmp − c ≤ 0
    MatX H;
    VecX c;
    convex_hull_halfplanes({{-0.1, -0.1}, {0.2, -0.1}, {0.2, 0.1}, {-0.1, 0.1}, {0.0, 0.0}}, H, c);
    s.push_back({"affine(zmp)", std::make_shared<AffineOfTerm>(std::make_shared<ZmpTerm>(model), H, -c),
                 [&model](std::mt19937& rng) {
                   VecX x = random_state(model, "q,qd,qdd", rng);
                   x.tail(model.nq) *= 0.1;
                   x.segment(model.nq, model.nq) *= 0.3;
                   return x;
                 }});
  }
  s.push_back({"zmp_moments", std::make_shared<ZmpMomentsTerm>(model, 700.0), [&model](std::mt19937& rng) {
                 return random_state(model, "q,qd,qdd", rng);
               }});
  // ZMP: near standing (small accelerations) so that the vertical ground force stays positive.
  s.push_back({"zmp", std::make_shared<ZmpTerm>(model), [&model](std::mt19937& rng) {
                 VecX x = random_state(model, "q,qd,qdd", rng);
                 x.tail(model.nq) *= 0.1;
                 x.segment(model.nq, model.nq) *= 0.3;
                 return x;
               }});
  // the body-term vocabulary's own Term classes
  add_torque_term_samples(model, s);
  add_point_term_samples(model, s);
  add_whole_body_term_samples(model, s);
  add_contact_term_samples(model, s);
  add_cost_term_samples(model, s);
  return s;
}

std::vector<PassiveJointTorque> sample_passive_law(const Model& model) {
  for (int j = 0; j < model.nq; ++j)
    if (model.joints[j].actuated) return {{j, model.joints[j].name, 0.2, {0.5, -3.0, 1.5, 4.0}, 0.7, -0.4, 0.6}};
  return {};
}

}  // namespace predyn
