#include "hinfcon/constraint/constraint.h"

namespace hinfcon {

Constraint::Constraint(int n, int m) : n_(n), m_(m) {
  if (m < 1 || m >= n)
    throw ConfigError("constraint: need 1 <= m < n constraints, got m = " + std::to_string(m) +
                      " for n = " + std::to_string(n) + " joints");
  if (m > kMaxConstraints)
    throw ConfigError("constraint: at most " + std::to_string(kMaxConstraints) +
                      " constraints, got " + std::to_string(m));
}

void Constraint::evaluate(const Vec& q, const Vec& qd, ConstraintEval& out) const {
  check_size("constraint: joint vector", n_, q.size());
  check_size("constraint: joint velocity", n_, qd.size());
  out.psi.resize(m_);
  out.J.resize(m_, n_);
  out.J_dot.resize(m_, n_);
  DoEvaluate(q, qd, out, true);
}

void Constraint::value_and_jacobian(const Vec& q, VecC& psi, MatCN& J) const {
  check_size("constraint: joint vector", n_, q.size());
  ConstraintEval e;
  e.psi.resize(m_);
  e.J.resize(m_, n_);
  e.J_dot.resize(m_, n_);
  const Vec zero = Vec::Zero(n_);
  DoEvaluate(q, zero, e, false);
  psi = e.psi;
  J = e.J;
}

}  // namespace hinfcon
