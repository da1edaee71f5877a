#pragma once
// A constraint Ψ(θ) = 0 (3) typed by the user as text, e.g. "x - 1.2" or
// "(x - 0.8)^2 + y^2 - 0.25", parsed and differentiated symbolically with GiNaC, so that
// J = ∂Ψ/∂θ (5) and J̇ = Σ_k (∂J/∂θ_k) θ̇_k (paper/NOTES.md, correction of (33)) are exact.
//
// Symbols: the joint angles q1 … qn (or theta1 … thetan), pi, and the end-effector coordinates,
// substituted symbolically: for a planar chain with link lengths l1 … ln (the planar2 arm)
//   x = Σ_i l_i cos(q1 + … + q_i),   y = Σ_i l_i sin(q1 + … + q_i);
// for a serial chain (built-in, DH table or URDF: serial_chain.h) x, y, z of its tool point p(θ),
// the chain's forward kinematics written out in the joint angles (symbolic_kinematics.h). Functions: sin cos tan asin acos atan atan2 sinh cosh tanh exp log
// sqrt abs pow; operators + − * / ^ and parentheses. Several equations (m > 1) are separated by
// ';'. Ψ and its first and second derivatives are compiled once into a straight-line program
// with shared subexpressions, which is what an evaluation runs.
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/robot/serial_chain.h"

namespace hinfcon::conditions {

class ExpressionConstraint final : public Constraint {
 public:
  // `text`: one or more ';'-separated expressions. `planar_links`: the link lengths that define
  // x and y (empty: x and y are unknown symbols). Throws ConfigError naming the symbol, function
  // or column for an unknown symbol, a syntax error or an unsupported function, and for m ≥ n.
  ExpressionConstraint(const std::string& text, int dof, std::vector<double> planar_links);
  // x, y, z: the tool point of `chain` (n = chain.dof() joints).
  ExpressionConstraint(const std::string& text, const SerialChain& chain);
  // The same from the chain's maths (chain_dynamics.h; `name` for describe()).
  ExpressionConstraint(const std::string& text, const ChainModel<double>& chain,
                       const std::string& name);
  ~ExpressionConstraint() override;

  std::string name() const override { return "expression"; }
  std::string describe() const override;
  // The expressions as typed, one per equation.
  const std::vector<std::string>& expressions() const;
  // Ψ_i and J_ik = ∂Ψ_i/∂θ_k in the joint angles alone, as GiNaC prints them.
  const std::vector<std::string>& psi_text() const;
  const std::vector<std::string>& jacobian_text() const;  // row-major, m×n
  // Number of instructions of the compiled program (Ψ, J and the second derivatives).
  int program_size() const;

 protected:
  void DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out, bool with_dot) const override;

 private:
  ExpressionConstraint(const std::string& text, int dof, std::vector<double> planar_links,
                       const ChainModel<double>* chain, const std::string& chain_name);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The expression constraint of a scenario's robot: x and y from the link lengths of the planar2
// arm, x, y and z from the tool point of a serial chain. Throws ConfigError for another robot.
std::shared_ptr<ExpressionConstraint> make_expression_constraint(const std::string& text,
                                                                 const RobotModel& robot);

// Reads a number written as an expression in pi ("-pi/2", "1.5", "2*pi/3"); `what` names the
// option in the ConfigError.
double parse_angle(const std::string& text, const std::string& what);

}  // namespace hinfcon::conditions
