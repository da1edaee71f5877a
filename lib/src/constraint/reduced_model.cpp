#include "hinfcon/constraint/reduced_model.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "sized_basis.h"

namespace hinfcon {

void Partition::validate(int n, int m) const {
  check_size("partition: number of dependent joints (theta2)", m, dependent.size());
  check_size("partition: number of independent joints (theta1)", n - m, independent.size());
  std::vector<int> all(independent);
  all.insert(all.end(), dependent.begin(), dependent.end());
  std::sort(all.begin(), all.end());
  for (int i = 0; i < n; ++i)
    if (all[i] != i)
      throw ConfigError("partition: theta1 and theta2 must together list every joint 1.." +
                        std::to_string(n) + " exactly once");
}

Partition best_partition(const MatCN& J) {
  const int m = static_cast<int>(J.rows()), n = static_cast<int>(J.cols());
  std::vector<bool> pick(n, false);
  std::fill(pick.end() - m, pick.end(), true);
  Partition best;
  double best_sigma = -1.0;
  do {
    MatC J2(m, m);
    std::vector<int> dep, ind;
    for (int k = 0; k < n; ++k) (pick[k] ? dep : ind).push_back(k);
    for (int j = 0; j < m; ++j) J2.col(j) = J.col(dep[j]);
    Eigen::JacobiSVD<MatC> svd(J2);
    const double s = svd.singularValues()(m - 1);
    if (s > best_sigma) {
      best_sigma = s;
      best.independent = ind;
      best.dependent = dep;
    }
  } while (std::next_permutation(pick.begin(), pick.end()));
  return best;
}

void split_jacobian(const Partition& P, const MatCN& J, MatCN& J1, MatC& J2) {
  const int m = static_cast<int>(J.rows());
  J1.resize(m, static_cast<int>(P.independent.size()));
  J2.resize(m, m);
  for (size_t j = 0; j < P.independent.size(); ++j) J1.col(j) = J.col(P.independent[j]);
  for (size_t j = 0; j < P.dependent.size(); ++j) J2.col(j) = J.col(P.dependent[j]);
}

SmallSolver::SmallSolver(const MatC& A) : n_(A.rows()) {
  if (n_ == 1)
    a_ = A(0, 0);
  else
    lu_.compute(A);
}

VecC SmallSolver::solve(const VecC& b) const {
  if (n_ == 1) return b / a_;
  return lu_.solve(b);
}

MatCN SmallSolver::solve(const MatCN& b) const {
  if (n_ == 1) return b / a_;
  return lu_.solve(b);
}

double SmallSolver::determinant() const { return n_ == 1 ? a_ : lu_.determinant(); }

void lagrangian_basis(const Partition& P, const ConstraintEval& c, Mat& L, Mat& L_dot) {
  sized::dispatch_sizes(static_cast<int>(c.J.cols()), static_cast<int>(c.J.rows()),
                        [&](auto N, auto M) {
                          using S = sized::InstantSizes<decltype(N)::value, decltype(M)::value>;
                          sized::lagrangian_basis<S>(P, c, L, L_dot);  // (15)
                        });
}

void reduced_model(const Mat& L, const Mat& L_dot, const Mat& M, const Mat& C, const Vec& G,
                   ReducedModel& out) {
  out.M1 = L.transpose() * M * L;                  // (20)
  out.C1 = L.transpose() * (M * L_dot + C * L);    // (21)
  out.G1 = L.transpose() * G;                      // (22)
}

int solve_dependent(const Constraint& c, const Partition& P, Vec& q, double tol, int max_iter) {
  MatCN J;
  return solve_dependent(c, P, q, J, tol, max_iter);
}

int solve_dependent(const Constraint& c, const Partition& P, Vec& q, MatCN& J, double tol,
                    int max_iter) {
  const int m = c.num_constraints();
  VecC psi;
  MatCN J1;
  MatC J2;
  for (int it = 0; it <= max_iter; ++it) {
    c.value_and_jacobian(q, psi, J);
    if (psi.lpNorm<Eigen::Infinity>() <= tol) return it;
    split_jacobian(P, J, J1, J2);
    auto singular = [&]() {
      return ConfigError("constraint: J2 is singular at theta = " + format_vector(q) +
                         " (choose another partition theta1/theta2)");
    };
    VecC dx;
    if (m == 1) {  // one constraint: a division (the simulator calls this at every evaluation)
      if (!(J2(0, 0) != 0.0 && std::isfinite(J2(0, 0)))) throw singular();
      dx = psi / J2(0, 0);
    } else {
      const Eigen::FullPivLU<MatC> lu(J2);
      if (lu.rank() < m) throw singular();
      dx = lu.solve(psi);
    }
    for (int i = 0; i < m; ++i) q[P.dependent[i]] -= dx[i];
    if (!q.allFinite()) break;
  }
  throw ConfigError("constraint: cannot put theta2 on the constraint for theta1 fixed (Newton did "
                    "not converge from theta = " + format_vector(q) + ", |psi| = " +
                    std::to_string(psi.lpNorm<Eigen::Infinity>()) + ")");
}

void dependent_velocity(const Partition& P, const MatCN& J, Vec& qd) {
  sized::dispatch_sizes(static_cast<int>(J.cols()), static_cast<int>(J.rows()),
                        [&](auto N, auto M) {
                          using S = sized::InstantSizes<decltype(N)::value, decltype(M)::value>;
                          sized::dependent_velocity<S>(P, J, qd);  // (13)
                        });
}

}  // namespace hinfcon
