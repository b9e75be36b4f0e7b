#include "dynamics/passive_torque.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace predyn {

namespace {
/// P(x) and P′(x) by Horner's rule, x = θ − θ₀.
void polynomial(const std::vector<double>& a, double x, double& p, double& dp) {
  p = 0.0;
  dp = 0.0;
  for (size_t i = a.size(); i-- > 0;) {
    dp = dp * x + p;
    p = p * x + a[i];
  }
}
}  // namespace

double PassiveJointTorque::value(double angle, double velocity) const {
  const double inside = std::clamp(angle, angle_min, angle_max);
  double p = 0.0, dp = 0.0;
  polynomial(angle_coefficients, inside - reference_angle, p, dp);
  return p + dp * (angle - inside) + damping * velocity;
}

double PassiveJointTorque::d_angle(double angle) const {
  const double inside = std::clamp(angle, angle_min, angle_max);
  double p = 0.0, dp = 0.0;
  polynomial(angle_coefficients, inside - reference_angle, p, dp);
  return dp;
}

void validate_passive_torques(const Model& model, const std::vector<PassiveJointTorque>& laws) {
  for (size_t i = 0; i < laws.size(); ++i) {
    const PassiveJointTorque& l = laws[i];
    const std::string what = fmt::format("passive torque {} ('{}')", i, l.joint_name);
    if (l.joint < 0 || l.joint >= model.nq)
      throw std::invalid_argument(fmt::format("{}: joint index {} out of range [0, {})", what, l.joint, model.nq));
    if (!model.joints[l.joint].actuated)
      throw std::invalid_argument(
          fmt::format("{}: joint '{}' is not actuated (a passive torque acts on a body joint)", what,
                      model.joints[l.joint].name));
    if (!(l.angle_min < l.angle_max))
      throw std::invalid_argument(fmt::format("{}: empty angle range [{}, {}]", what, l.angle_min, l.angle_max));
    for (size_t k = 0; k < i; ++k)
      if (laws[k].joint == l.joint)
        throw std::invalid_argument(fmt::format("{}: joint '{}' already has a passive torque", what,
                                                model.joints[l.joint].name));
  }
}

void add_passive_torques(const std::vector<PassiveJointTorque>& laws, const VecX& q, const VecX& qd, VecX& tau) {
  for (const PassiveJointTorque& l : laws) tau[l.joint] += l.value(q[l.joint], qd[l.joint]);
}

}  // namespace predyn
