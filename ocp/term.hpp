#pragma once
/// @file term.hpp
/// A node-local term (TOWR-style): a function out = f(in) of a few inputs gathered from one or a
/// few time nodes, with its dense local Jacobian ∂out/∂in. The layer (ocp/problem.hpp) gathers the
/// inputs from the decision variables, composes the Jacobian with the (banded) input maps and writes
/// it into the NLP's fixed sparse slots. A term may own a mutable workspace (e.g. a dynamics Data);
/// it never owns a model.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace predyn::ocp {

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Pattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;
using ConstVec = Eigen::Ref<const VecX>;
using OutVec = Eigen::Ref<VecX>;
using OutMat = Eigen::Ref<MatX>;

class Term {
 public:
  virtual ~Term() = default;
  /// The registered type name (e.g. "quadratic", "joint_torque").
  virtual std::string type() const = 0;
  virtual int num_inputs() const = 0;
  virtual int num_outputs() const = 0;
  /// out = f(in). Must not allocate.
  virtual void evaluate(ConstVec in, OutVec out) = 0;
  /// out = f(in) and J = ∂f/∂in (num_outputs × num_inputs; entries outside pattern() are ignored).
  virtual void jacobian(ConstVec in, OutVec out, OutMat J) = 0;
  /// Structural non-zeros of J (default dense).
  virtual Pattern pattern() const { return Pattern::Constant(num_outputs(), num_inputs(), true); }
  /// True when f is affine in its inputs (the layer then computes its Jacobian once).
  virtual bool is_affine() const { return false; }
  /// Inputs in which f is affine with no products among them (∂²f/∂u_i∂u_j = 0 for two such
  /// inputs, e.g. contact forces in τ − Jᵀ F): the Hessian needs no finite-difference sweep over
  /// them. Empty = none.
  virtual std::vector<bool> linear_inputs() const { return {}; }
  /// A copy with its own workspace, for a second thread (the layer's Hessian sweeps run on two), or
  /// null when the term cannot be copied: its instances then stay on the calling thread.
  virtual std::shared_ptr<Term> clone() const { return nullptr; }
  /// Name of output row r for reports (default "r").
  virtual std::string output_name(int r) const { return std::to_string(r); }
};

}  // namespace predyn::ocp
