// Every Term type listed in problems/tasks.hpp (generic, body and task terms): analytic Jacobian against finite
// differences and its declared pattern (allocation-free evaluation of the same list is checked in
// test_no_allocation.cpp, which owns the malloc interposer).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "problems/tasks.hpp"
#include "support/shipped_models.hpp"

using namespace predyn;

namespace {
class EveryTerm : public ::testing::TestWithParam<std::string> {};
}  // namespace

TEST_P(EveryTerm, JacobianMatchesFiniteDifferencesAndPattern) {
  const Model model = load_shipped_or_random(GetParam());
  std::mt19937 rng(77);
  for (auto& sample : task_term_samples(model)) {
    const auto f = ocp::as_function(sample.term, sample.name);
    for (int s = 0; s < 20; ++s) {
      const VecX x = sample.random_input(rng);
      ASSERT_EQ(x.size(), f.nx) << sample.name;
      const auto reports = check_derivatives(f, x);
      for (const auto& r : reports) ASSERT_TRUE(r.passed()) << format_reports(reports);
    }
  }
}

// A term's linear_inputs() claim (affine in them with no products among them, which lets the
// Hessian skip their sweeps) means its Jacobian columns for those inputs do not change when only
// those inputs change: checked with a large random step along them.
TEST_P(EveryTerm, DeclaredLinearInputsLeaveTheirJacobianColumnsUnchanged) {
  const Model model = load_shipped_or_random(GetParam());
  std::mt19937 rng(78);
  std::normal_distribution<double> normal(0.0, 0.5);
  for (auto& sample : task_term_samples(model)) {
    const std::vector<bool> lin = sample.term->linear_inputs();
    if (std::find(lin.begin(), lin.end(), true) == lin.end()) continue;
    const int ni = sample.term->num_inputs(), no = sample.term->num_outputs();
    ASSERT_EQ(static_cast<int>(lin.size()), ni) << sample.name;
    const VecX x = sample.random_input(rng);
    VecX y = x;
    for (int i = 0; i < ni; ++i)
      if (lin[i]) y[i] += normal(rng);
    MatX Jx = MatX::Zero(no, ni), Jy = MatX::Zero(no, ni);
    VecX out(no);
    sample.term->jacobian(x, out, Jx);
    sample.term->jacobian(y, out, Jy);
    const ocp::Pattern pattern = sample.term->pattern();
    for (int i = 0; i < ni; ++i) {
      if (!lin[i]) continue;
      for (int r = 0; r < no; ++r) {
        if (!pattern(r, i)) continue;
        EXPECT_NEAR(Jx(r, i), Jy(r, i), 1e-9 * (1.0 + std::abs(Jx(r, i)))) << sample.name << " row " << r
                                                                           << " input " << i;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryTerm,
                         ::testing::Values("lower_body_18dof.yaml", "whole_body_55dof.yaml", "random_tree_7"),
                         [](const auto& info) { return sanitize_test_name(info.param); });
