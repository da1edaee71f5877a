#include "hinfcon/analysis/conditions/sampled_conditions.h"

#include <nlopt.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <type_traits>

#include "detail.h"
#include "report_detail.h"
#include "hinfcon/analysis/campaign/sampling.h"
#include "hinfcon/analysis/conditions/report.h"
#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"

namespace hinfcon::conditions {

namespace {

using detail::g6;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Newton on θ²: converged when the step is at a few ulps of |θ|, with |Ψ| at most this.
constexpr double kNewtonStep = 1e-13;
constexpr double kPsiTol = 1e-9;
// The corrector may move θ² by at most this fraction of the predictor's step (× (1 + ‖X‖)):
// the predictor's error is O(κ h²), a larger move is a jump to another branch.
constexpr double kMaxCorrection = 0.5;
constexpr double kMinStep = 1e-7;  // continuation steps below this end the continuation
// The objective of a minimisation where the continued solve ends: a wall above every margin.
constexpr double kWall = 1e3;
// Two singular points closer than this (rad, ∞-norm) are the same point.
constexpr double kSamePoint = 1e-6;
// Starts of the σ_min minimisations lie at least this far apart in θ¹ (rad, ∞-norm).
constexpr double kStartSpacing = 0.2;

Vec gather(const Vec& q, const std::vector<int>& idx) {
  Vec out(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i) out[i] = q[idx[i]];
  return out;
}

double sigma_min(const MatCN& J, const Partition& P) {
  MatCN J1;
  MatC J2;
  split_jacobian(P, J, J1, J2);
  return Eigen::JacobiSVD<MatC>(J2).singularValues().minCoeff();
}

// Newton on θ² with θ¹ fixed; J at the solution in `J`.
bool newton_dependent(const Constraint& c, const Partition& P, Vec& q, MatCN& J) {
  VecC psi;
  MatCN J1;
  MatC J2;
  for (int it = 0; it < 25; ++it) {
    c.value_and_jacobian(q, psi, J);
    if (!psi.allFinite() || !J.allFinite()) return false;
    split_jacobian(P, J, J1, J2);
    const VecC d = Eigen::PartialPivLU<MatC>(J2).solve(psi);
    if (!d.allFinite()) return false;
    for (std::size_t i = 0; i < P.dependent.size(); ++i) q[P.dependent[i]] -= d[i];
    if (d.lpNorm<Eigen::Infinity>() <= kNewtonStep * (1.0 + q.lpNorm<Eigen::Infinity>())) {
      c.value_and_jacobian(q, psi, J);
      return psi.allFinite() && psi.lpNorm<Eigen::Infinity>() <= kPsiTol;
    }
  }
  return false;
}

// NLopt handles as RAII values; a failed call is a NumericalError.
struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using Opt = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

// min f(θ¹) over the box from x0 by Nelder–Mead; returns the best point's θ¹ and f there.
template <class F>
double nelder_mead(const F& f, const std::vector<JointRange>& box, Vec& x) {
  const int r = static_cast<int>(box.size());
  Opt o(nlopt_create(NLOPT_LN_NELDERMEAD, static_cast<unsigned>(r)));
  if (!o) throw NumericalError("conditions: nlopt_create failed", NAN, "", "NLopt");
  std::vector<double> lo(r), hi(r), step(r), xs(x.data(), x.data() + r);
  for (int j = 0; j < r; ++j) {
    lo[j] = box[j].lower;
    hi[j] = box[j].upper;
    xs[j] = std::clamp(xs[j], lo[j], hi[j]);
    step[j] = 0.05;
  }
  nlopt_set_lower_bounds(o.get(), lo.data());
  nlopt_set_upper_bounds(o.get(), hi.data());
  nlopt_set_initial_step(o.get(), step.data());
  nlopt_set_xtol_abs1(o.get(), 1e-12);
  nlopt_set_ftol_abs(o.get(), 1e-15);
  nlopt_set_maxeval(o.get(), 3000);
  const auto call = [](unsigned n, const double* v, double*, void* data) {
    const F& fn = *static_cast<const F*>(data);
    Vec t(static_cast<Eigen::Index>(n));
    for (unsigned j = 0; j < n; ++j) t[j] = v[j];
    return fn(t);
  };
  nlopt_set_min_objective(o.get(), call, const_cast<F*>(&f));
  double value = kInf;
  nlopt_optimize(o.get(), xs.data(), &value);  // any stop leaves the best point in xs
  for (int j = 0; j < r; ++j) x[j] = xs[j];
  return value;
}

}  // namespace

BoxMinimum condition3_over_box(const RobotModel& robot, const Vec& q, const ParamVec& lower,
                               const ParamVec& upper, double alpha, double kappa,
                               int enumerate_up_to, int starts) {
  check_size("condition 3 over the box: upper end", lower.size(), upper.size());
  check_size("condition 3 over the box: box", robot.num_params(), lower.size());
  const int n = robot.dof(), p = robot.num_params();
  const std::vector<Mat> Mk = mass_parameter_basis(robot, q);
  std::vector<int> free;
  for (int k = 0; k < p; ++k)
    if (lower[k] < upper[k]) free.push_back(k);
  const auto matrix_at = [&](const ParamVec& phi) {
    Mat A = (1.0 + alpha) * Mat::Identity(n, n);
    for (int k = 0; k < p; ++k)
      if (phi[k] != 0.0) A += kappa * phi[k] * Mk[k];
    return A;
  };
  const auto lowest = [](const Mat& A, Vec* v) {
    Eigen::SelfAdjointEigenSolver<Mat> es(A);
    if (v) *v = es.eigenvectors().col(0);
    return es.eigenvalues()(0);
  };
  BoxMinimum best;
  best.value = kInf;
  const auto consider = [&](const std::vector<bool>& up, Vec* v) {
    ParamVec phi = lower;
    for (int k = 0; k < p; ++k)
      if (up[k]) phi[k] = upper[k];
    const double l = lowest(matrix_at(phi), v);
    if (l < best.value) {
      best.value = l;
      best.vertex = {up, phi};
    }
    return l;
  };
  if (static_cast<int>(free.size()) <= enumerate_up_to) {
    for (unsigned long bits = 0; bits < (1ul << free.size()); ++bits) {
      std::vector<bool> up(p, false);
      for (std::size_t i = 0; i < free.size(); ++i) up[free[i]] = (bits >> i) & 1ul;
      consider(up, nullptr);
    }
    best.enumerated = true;
    best.lower_bound = best.value;
    return best;
  }
  // Alternation from `starts` directions: the unit vectors, the lowest eigenvector at the box's
  // centre and Halton directions in [−1, 1]^n.
  std::vector<Vec> v0;
  for (int i = 0; i < n; ++i) v0.push_back(Vec::Unit(n, i));
  {
    Vec v;
    lowest(matrix_at(0.5 * (lower + upper)), &v);
    v0.push_back(v);
  }
  for (const std::vector<double>& h : campaign::halton(std::max(starts - n - 1, 1), n)) {
    Vec v(n);
    for (int i = 0; i < n; ++i) v[i] = 2.0 * h[i] - 1.0;
    if (v.norm() > 1e-6) v0.push_back(v.normalized());
  }
  for (Vec v : v0) {
    std::vector<bool> previous;
    for (int it = 0; it < 100; ++it) {
      std::vector<bool> up(p, false);
      for (int k : free) up[k] = v.dot(Mk[k] * v) < 0.0;  // min(lo w, hi w): hi where w < 0
      if (up == previous) break;
      consider(up, &v);
      previous = up;
    }
  }
  // Weyl: λ_min(A + B) ≥ λ_min(A) + λ_min(B), per parameter at its worse end.
  double bound = 1.0 + alpha;
  for (int k = 0; k < p; ++k) {
    if (lower[k] == 0.0 && upper[k] == 0.0) continue;
    const Eigen::SelfAdjointEigenSolver<Mat> es(Mk[k], Eigen::EigenvaluesOnly);
    const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(n - 1);
    const auto at = [&](double c) { return c >= 0.0 ? c * lmin : c * lmax; };
    bound += kappa * std::min(at(lower[k]), at(upper[k]));
  }
  best.lower_bound = std::min(bound, best.value);
  return best;
}

void SampleOptions::validate(int n, int m) const {
  partition.validate(n, m);
  for (const JointRange& r : box) {
    if (std::find(partition.independent.begin(), partition.independent.end(), r.joint) ==
        partition.independent.end())
      throw ConfigError("conditions: region joint q" + std::to_string(r.joint + 1) +
                        " is not an independent joint (theta1 = " +
                        partition_text(partition) + ")");
    if (!(r.lower < r.upper))
      throw ConfigError("conditions: region of q" + std::to_string(r.joint + 1) +
                        " must have lower < upper");
  }
  if (samples < 1 || samples > 1000000)
    throw ConfigError("conditions: samples must lie in [1, 1e6], got " + std::to_string(samples));
  if (!(max_step > 0.0)) throw ConfigError("conditions: max_step must be positive");
  if (neighbours < 1) throw ConfigError("conditions: neighbours must be at least 1");
  if (minimisations < 0) throw ConfigError("conditions: minimisations must be >= 0");
  if (!(singular_tol >= 0.0)) throw ConfigError("conditions: singular_tol must be >= 0");
}

Vec project_onto(const Constraint& c, const Vec& start) {
  Vec q = start;
  VecC psi;
  MatCN J;
  for (int it = 0; it < 50; ++it) {
    c.value_and_jacobian(q, psi, J);
    if (!psi.allFinite() || !J.allFinite()) break;
    if (psi.lpNorm<Eigen::Infinity>() <= 1e-12) return q;
    const Vec d = J.completeOrthogonalDecomposition().solve(psi);  // J⁺Ψ
    if (!d.allFinite()) break;
    q -= 0.5 < d.lpNorm<Eigen::Infinity>() ? (0.5 / d.lpNorm<Eigen::Infinity>()) * d : d;
  }
  throw ConfigError("constraint " + c.describe() + ": no configuration on Psi = 0 found near (" +
                    format_vector(start) + ") by minimum-norm Newton (|Psi| = " +
                    g6(psi.allFinite() ? psi.lpNorm<Eigen::Infinity>() : NAN) + " after 50 steps)");
}

std::optional<Vec> continue_to(const Constraint& c, const Partition& P, const Vec& from,
                               const Vec& theta1, double max_step, double singular_tol) {
  Vec q = from;
  const Vec delta = theta1 - gather(from, P.independent);
  const double dist = delta.lpNorm<Eigen::Infinity>();
  VecC psi;
  MatCN J, J1;
  MatC J2;
  c.value_and_jacobian(q, psi, J);
  if (dist == 0.0) return q;
  double done = 0.0, h = std::min(max_step, dist);
  while (done < dist) {
    const double step = std::min(h, dist - done);
    split_jacobian(P, J, J1, J2);
    const Vec dt1 = delta * (step / dist);
    const VecC dt2 = -Eigen::PartialPivLU<MatC>(J2).solve(J1 * dt1);  // (13)
    Vec trial = q;
    for (std::size_t j = 0; j < P.independent.size(); ++j) trial[P.independent[j]] += dt1[j];
    for (std::size_t i = 0; i < P.dependent.size(); ++i) trial[P.dependent[i]] += dt2[i];
    const Vec predicted = trial;
    MatCN Jt;
    const bool ok = dt2.allFinite() && newton_dependent(c, P, trial, Jt) &&
                    sigma_min(Jt, P) > singular_tol &&
                    (trial - predicted).lpNorm<Eigen::Infinity>() <=
                        kMaxCorrection * (step + dt2.lpNorm<Eigen::Infinity>());
    if (!ok) {
      h = 0.5 * step;
      if (h < kMinStep) return std::nullopt;
      continue;
    }
    q = trial;
    J = Jt;
    done += step;
    h = std::min(max_step, 1.5 * h);
  }
  for (std::size_t j = 0; j < P.independent.size(); ++j) q[P.independent[j]] = theta1[j];
  return q;
}

SampledManifold sample_manifold(const Constraint& c, const Vec& seed, const SampleOptions& o) {
  const int n = c.dof(), m = c.num_constraints();
  o.validate(n, m);
  check_size("conditions: seed", n, seed.size());
  const Partition& P = o.partition;
  const int r = n - m;
  SampledManifold out;
  out.partition = P;
  out.requested = o.samples;
  out.seed = seed;
  for (int j : P.independent) {
    JointRange range{j, -kPi, kPi};
    for (const JointRange& b : o.box)
      if (b.joint == j) range = b;
    out.box.push_back(range);
  }
  VecC psi;
  MatCN J;
  c.value_and_jacobian(seed, psi, J);
  if (!(psi.lpNorm<Eigen::Infinity>() <= kPsiTol))
    throw ConfigError("conditions: the seed (" + format_vector(seed) + ") is not on Psi = 0 (|Psi| = " +
                      g6(psi.lpNorm<Eigen::Infinity>()) + ")");
  if (!(sigma_min(J, P) > o.singular_tol))
    throw ConfigError("conditions: J2 is singular at the seed (" + format_vector(seed) +
                      ") for " + partition_text(P) + "; choose another theta1 (--theta1)");
  out.samples.push_back({seed, -1});
  std::vector<Vec> targets;
  for (const std::vector<double>& u : campaign::halton(o.samples, r)) {
    Vec t(r);
    for (int j = 0; j < r; ++j) t[j] = out.box[j].lower + u[j] * (out.box[j].upper - out.box[j].lower);
    targets.push_back(t);
  }
  const Vec s1 = gather(seed, P.independent);
  std::vector<std::size_t> order(targets.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return (targets[a] - s1).lpNorm<Eigen::Infinity>() < (targets[b] - s1).lpNorm<Eigen::Infinity>();
  });
  std::vector<Vec> solved_t1{s1};
  const auto attempt = [&](const Vec& t) {
    std::vector<std::pair<double, int>> near;
    for (std::size_t k = 0; k < solved_t1.size(); ++k)
      near.emplace_back((solved_t1[k] - t).lpNorm<Eigen::Infinity>(), static_cast<int>(k));
    const std::size_t tries = std::min<std::size_t>(o.neighbours, near.size());
    std::partial_sort(near.begin(), near.begin() + tries, near.end());
    for (std::size_t k = 0; k < tries; ++k) {
      const int from = near[k].second;
      if (auto q = continue_to(c, P, out.samples[from].q, t, o.max_step, o.singular_tol)) {
        out.samples.push_back({*q, from});
        solved_t1.push_back(t);
        return true;
      }
    }
    return false;
  };
  std::vector<std::size_t> missed;
  for (std::size_t i : order)
    if (!attempt(targets[i])) missed.push_back(i);
  for (std::size_t i : missed)  // once more, now that the rest of the box is solved
    if (!attempt(targets[i])) out.unreached.push_back(targets[i]);
  return out;
}

namespace {

// The singular set next to q: minimum-norm Newton on F(θ, w) = [Ψ; J2 w; (wᵀw − 1)/2] = 0.
bool polish_singular(const Constraint& c, const Partition& P, Vec& q) {
  const int n = c.dof(), m = c.num_constraints();
  ConstraintEval e;
  c.evaluate(q, Vec::Zero(n), e);
  MatCN J1;
  MatC J2;
  split_jacobian(P, e.J, J1, J2);
  Eigen::JacobiSVD<MatC> svd(J2, Eigen::ComputeFullV);
  Eigen::VectorXd w = svd.matrixV().col(m - 1);
  Eigen::VectorXd z(n + m);
  z << Eigen::VectorXd(q), w;
  for (int it = 0; it < 40; ++it) {
    const Vec qz = z.head(n);
    w = z.tail(m);
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(2 * m + 1, n + m);
    Eigen::VectorXd F(2 * m + 1);
    c.evaluate(qz, Vec::Zero(n), e);
    split_jacobian(P, e.J, J1, J2);
    F.head(m) = Eigen::VectorXd(e.psi);
    F.segment(m, m) = Eigen::MatrixXd(J2) * w;
    F[2 * m] = 0.5 * (w.squaredNorm() - 1.0);
    D.topLeftCorner(m, n) = Eigen::MatrixXd(e.J);
    for (int k = 0; k < n; ++k) {
      ConstraintEval ek;
      c.evaluate(qz, Vec::Unit(n, k), ek);  // J̇ with θ̇ = e_k: ∂J/∂θ_k
      for (int i = 0; i < m; ++i) {
        double s = 0.0;
        for (int j = 0; j < m; ++j) s += ek.J_dot(i, P.dependent[j]) * w[j];
        D(m + i, k) = s;
      }
    }
    D.block(m, n, m, m) = Eigen::MatrixXd(J2);
    D.block(2 * m, n, 1, m) = w.transpose();
    if (!F.allFinite() || !D.allFinite()) return false;
    if (F.lpNorm<Eigen::Infinity>() <= 1e-14) {
      q = qz;
      return true;
    }
    const Eigen::VectorXd d = D.completeOrthogonalDecomposition().solve(F);
    if (!d.allFinite()) return false;
    z -= d;
    if (d.lpNorm<Eigen::Infinity>() <= 1e-15 * (1.0 + z.lpNorm<Eigen::Infinity>())) {
      q = z.head(n);
      c.evaluate(q, Vec::Zero(n), e);
      return e.psi.lpNorm<Eigen::Infinity>() <= kPsiTol;
    }
  }
  return false;
}

bool in_box(const std::vector<JointRange>& box, const Vec& t1) {
  for (std::size_t j = 0; j < box.size(); ++j)
    if (t1[j] < box[j].lower - 1e-9 || t1[j] > box[j].upper + 1e-9) return false;
  return true;
}

// The minimum of f over the manifold near sample `start`, θ² continued from the last point
// reached (so the minimiser stays on the sample's branch).
template <class F>
double minimise_on_manifold(const Constraint& c, const SampledManifold& man, const Vec& start,
                            double singular_tol, const F& f, Vec& at) {
  const Partition& P = man.partition;
  Vec anchor = start;
  double best = f(start);
  Vec best_q = start;
  const auto objective = [&](const Vec& t1) {
    auto q = continue_to(c, P, anchor, t1, 0.05, singular_tol);
    if (!q) return kWall;
    anchor = *q;
    const double v = f(*q);
    if (v < best) {
      best = v;
      best_q = *q;
    }
    return v;
  };
  Vec x = gather(start, P.independent);
  nelder_mead(objective, man.box, x);
  at = best_q;
  return best;
}

}  // namespace

namespace {

// Conditions 1-3 at every sample (r.points), and their extremes over the samples.
void evaluate_samples(const RobotModel& robot, const Constraint& c, const ConditionsOptions& o,
                      SampledConditionsReport& r) {
  const SampledManifold& man = r.manifold;
  const std::vector<Partition> partitions = all_partitions(c.dof(), c.num_constraints());
  r.min_margin = r.min_lambda = r.min_lower_bound = r.min_best_margin = kInf;
  std::vector<std::vector<bool>> vertices;
  VecC psi;
  MatCN J;
  for (const ManifoldSample& s : man.samples) {
    c.value_and_jacobian(s.q, psi, J);
    SampledPointConditions pc;
    pc.c2 = condition2_at(J, man.partition, o.singular_tol);
    pc.c1 = condition1_at(J, man.partition, o.singular_tol);
    pc.best_margin = 0.0;
    for (const Partition& Q : partitions)
      pc.best_margin = std::max(pc.best_margin, condition2_at(J, Q, 0.0).margin);
    if (r.consistent) {
      const ConsistentMinimum cm = condition3_over_consistent(robot, s.q, o.alpha, o.kappa);
      r.consistent->add(s.q, cm);
      pc.c3.value = cm.value;
      pc.c3.lower_bound = cm.lower_bound;
    } else {
      pc.c3 = condition3_over_box(robot, s.q, o.box_lower, o.box_upper, o.alpha, o.kappa);
    }
    if (std::isfinite(pc.c1)) {
      r.c1_max = std::max(r.c1_max, pc.c1);
      ++r.c1_evaluated;
    }
    if (pc.c2.margin < r.min_margin) {
      r.min_margin = pc.c2.margin;
      r.at_min_margin = s.q;
    }
    r.max_norm_X = std::max(r.max_norm_X, pc.c2.norm_X);
    r.min_best_margin = std::min(r.min_best_margin, pc.best_margin);
    if (pc.c3.value < r.min_lambda) {
      r.min_lambda = pc.c3.value;
      r.at_min_lambda = s.q;
      r.worst_vertex = pc.c3.vertex;
    }
    r.min_lower_bound = std::min(r.min_lower_bound, pc.c3.lower_bound);
    r.failing_samples += pc.c3.value <= 0.0;
    if (!r.consistent &&
        std::find(vertices.begin(), vertices.end(), pc.c3.vertex.upper) == vertices.end())
      vertices.push_back(pc.c3.vertex.upper);
    r.points.push_back(pc);
  }
  r.distinct_vertices = static_cast<int>(vertices.size());
}

// The samples with the smallest key, at least kStartSpacing apart in θ¹, at most `count`.
template <class Key>
std::vector<std::size_t> minimisation_starts(const SampledManifold& man, int count, const Key& key) {
  const Partition& P = man.partition;
  std::vector<std::size_t> idx(man.samples.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<std::size_t> out;
  for (std::size_t i : idx) {
    if (static_cast<int>(out.size()) >= count) break;
    const Vec t = gather(man.samples[i].q, P.independent);
    bool far = true;
    for (std::size_t k : out)
      far = far && (gather(man.samples[k].q, P.independent) - t).lpNorm<Eigen::Infinity>() >
                       kStartSpacing;
    if (far) out.push_back(i);
  }
  return out;
}

// Condition 2's singular set: σ_min(J2) minimised over the manifold from the samples with the
// smallest margin, each minimum polished onto rank J2 < m.
void locate_singular_set(const Constraint& c, const ConditionsOptions& o, int minimisations,
                         SampledConditionsReport& r) {
  const SampledManifold& man = r.manifold;
  const Partition& P = man.partition;
  VecC psi;
  MatCN J;
  const auto margin_at = [&](const Vec& q) {
    c.value_and_jacobian(q, psi, J);
    return sigma_min(J, P);
  };
  for (std::size_t i : minimisation_starts(man, minimisations,
                                           [&](std::size_t k) { return r.points[k].c2.margin; })) {
    SingularPoint sp;
    sp.start = static_cast<int>(i);
    sp.margin = minimise_on_manifold(c, man, man.samples[i].q, o.singular_tol, margin_at, sp.q);
    Vec polished = sp.q;
    if (polish_singular(c, P, polished) &&
        (polished - sp.q).lpNorm<Eigen::Infinity>() <= 0.1 &&
        in_box(man.box, gather(polished, P.independent))) {
      const double m = margin_at(polished);
      if (m <= sp.margin) {
        sp.q = polished;
        sp.margin = m;
        sp.polished = true;
      }
    }
    r.minima.push_back(sp);
    if (sp.margin < r.min_margin) {
      r.min_margin = sp.margin;
      r.at_min_margin = sp.q;
    }
    if (sp.margin > o.singular_tol) continue;
    bool known = false;
    for (const SingularPoint& k : r.singular)
      known = known || (k.q - sp.q).lpNorm<Eigen::Infinity>() < kSamePoint;
    if (!known) r.singular.push_back(sp);
  }
}

// Condition 3 refined over the manifold at the worst vertex of each start, then over the box
// there (the box set; over the consistent set the minimum is 1+α or unbounded below at every
// point, nothing to refine); and the minima at the true Φ1 and at Φ̂1(0).
void refine_condition3(const RobotModel& robot, const Constraint& c, const ConditionsOptions& o,
                       int minimisations, SampledConditionsReport& r) {
  const SampledManifold& man = r.manifold;
  for (std::size_t i : minimisation_starts(man, r.consistent ? 0 : minimisations,
                                           [&](std::size_t k) { return r.points[k].c3.value; })) {
    const BoxVertex v = r.points[i].c3.vertex;
    const auto lambda = [&](const Vec& q) {
      return condition3_at(robot, q, v.phi, o.alpha, o.kappa);
    };
    Vec at;
    minimise_on_manifold(c, man, man.samples[i].q, o.singular_tol, lambda, at);
    const BoxMinimum b = condition3_over_box(robot, at, o.box_lower, o.box_upper, o.alpha, o.kappa);
    if (b.value < r.min_lambda) {
      r.min_lambda = b.value;
      r.at_min_lambda = at;
      r.worst_vertex = b.vertex;
    }
    r.min_lower_bound = std::min(r.min_lower_bound, b.lower_bound);
  }
  std::vector<Vec> qs;
  for (const ManifoldSample& s : man.samples) qs.push_back(s.q);
  detail::set_reference_values(robot, qs, o, r);
}

}  // namespace

SampledConditionsReport check_sampled_conditions(const RobotModel& robot, const Constraint& c,
                                                 SampledManifold manifold,
                                                 const ConditionsOptions& o, int minimisations) {
  o.validate(robot, c);
  if (manifold.samples.empty()) throw ConfigError("conditions: the manifold has no samples");
  SampledConditionsReport r;
  r.manifold = std::move(manifold);
  r.options = o;
  if (o.set == Condition3Set::kConsistent) r.consistent.emplace();
  evaluate_samples(robot, c, o, r);
  locate_singular_set(c, o, minimisations, r);
  refine_condition3(robot, c, o, minimisations, r);
  r.c1_holds = r.c1_max <= 1.0 + 1e-12;
  r.c2_holds = r.min_margin > o.singular_tol;
  r.c3_holds = r.min_lambda > 0.0;
  r.c3_proven = r.min_lower_bound > 0.0;
  return r;
}

SampledPath check_sampled_path(const RobotModel& robot, const Constraint& c,
                               const DesiredTrajectory& desired, double T,
                               const ConditionsOptions& o) {
  o.validate(robot, c);
  if (!(T > 0.0)) throw ConfigError("desired path: horizon T must be positive");
  SampledPath r;
  r.T = T;
  r.samples = detail::path_samples(T);
  if (o.set == Condition3Set::kConsistent) r.consistent.emplace();
  const auto theta = [&](double t) { return detail::desired_theta(desired, t); };
  VecC psi;
  MatCN J;
  const auto margin = [&](double t) {
    c.value_and_jacobian(theta(t), psi, J);
    return condition2_at(J, o.partition, o.singular_tol).margin;
  };
  r.min_lambda = r.min_lower_bound = kInf;
  int i_lambda = 0;
  detail::PathSampling ps = detail::sample_path(c, desired, T, o, [&](int i, const Vec& q) {
    BoxMinimum b;
    if (r.consistent) {
      const ConsistentMinimum cm = condition3_over_consistent(robot, q, o.alpha, o.kappa);
      r.consistent->add(q, cm);
      b.value = cm.value;
      b.lower_bound = cm.lower_bound;
    } else {
      b = condition3_over_box(robot, q, o.box_lower, o.box_upper, o.alpha, o.kappa);
    }
    r.min_lower_bound = std::min(r.min_lower_bound, b.lower_bound);
    if (b.value < r.min_lambda) {
      r.min_lambda = b.value;
      r.vertex = b.vertex;
      i_lambda = i;
    }
  });
  const double dt = ps.dt;
  const int i_margin = ps.i_margin;
  r.theta = std::move(ps.theta);
  r.max_abs_psi = ps.max_abs_psi;
  r.min_margin = ps.min_margin;
  r.max_norm_X = ps.max_norm_X;
  r.on_constraint = r.max_abs_psi <= 1e-8;
  detail::refine_on_grid(margin, i_margin, dt, T, r.min_margin, r.t_min_margin);
  if (r.consistent) {
    r.t_min_lambda = i_lambda * dt;  // 1+α or unbounded below at each t: nothing to refine
  } else {
    const ParamVec worst = r.vertex.phi;
    const auto lambda = [&](double t) {
      return condition3_at(robot, theta(t), worst, o.alpha, o.kappa);
    };
    detail::refine_on_grid(lambda, i_lambda, dt, T, r.min_lambda, r.t_min_lambda);
  }
  r.good = r.on_constraint && r.min_margin > o.singular_tol && r.min_lambda > 0.0;
  return r;
}

namespace {

using detail::number;
using detail::q_text;
using detail::vec_json;
using nlohmann::json;

json corner_json(const BoxVertex& v) {
  json corner = json::array();
  for (bool u : v.upper) corner.push_back(u ? "upper" : "lower");
  return corner;
}
std::string box_text(const SampledManifold& m) {
  std::string s;
  for (const JointRange& b : m.box)
    s += (s.empty() ? "q" : ", q") + std::to_string(b.joint + 1) + " in [" + g6(b.lower) + ", " +
         g6(b.upper) + "]";
  return s;
}

}  // namespace

namespace {

// The manifold's box, seed and samples, every sample with its conditions as one row.
json manifold_json(const SampledConditionsReport& r) {
  const SampledManifold& man = r.manifold;
  json box = json::array();
  for (const JointRange& b : man.box)
    box.push_back({{"joint", b.joint + 1}, {"lower", b.lower}, {"upper", b.upper}});
  json rows = json::array();
  for (std::size_t i = 0; i < man.samples.size(); ++i) {
    const SampledPointConditions& p = r.points[i];
    json row = vec_json(man.samples[i].q);
    row.push_back(p.c2.det_J2);
    row.push_back(p.c2.margin);
    row.push_back(number(p.c2.norm_X));
    row.push_back(number(p.c1));
    row.push_back(p.best_margin);
    row.push_back(p.c3.value);
    row.push_back(number(p.c3.lower_bound));
    row.push_back(man.samples[i].parent);
    rows.push_back(row);
  }
  json columns = json::array();
  for (int k = 0; k < man.seed.size(); ++k) columns.push_back("q" + std::to_string(k + 1));
  const bool over_box = !r.consistent;
  for (const char* c : {"det_J2", "margin", "norm_J2inv_J1", "norm_pinv_L", "best_margin",
                        over_box ? "lambda_min_box" : "lambda_min_consistent",
                        over_box ? "lambda_min_lower_bound" : "lambda_min_certified_bound",
                        "parent"})
    columns.push_back(c);
  json unreached = json::array();
  for (const Vec& t : man.unreached) unreached.push_back(vec_json(t));
  return {{"method", "Halton samples of theta1, theta2 by continued Newton"},
          {"dimension", man.box.size()},
          {"box", box},
          {"seed", vec_json(man.seed)},
          {"requested", man.requested},
          {"reached", static_cast<int>(man.samples.size()) - 1},
          {"unreached", unreached},
          {"columns", columns},
          {"samples", rows}};
}

json singular_json(const std::vector<SingularPoint>& v) {
  json a = json::array();
  for (const SingularPoint& s : v)
    a.push_back({{"q", vec_json(s.q)},
                 {"margin", s.margin},
                 {"polished", s.polished},
                 {"start_sample", s.start}});
  return a;
}

json path_json(const std::optional<SampledPath>& path) {
  if (!path) return nullptr;
  return {{"T", path->T},
          {"samples", path->samples},
          {"on_constraint", path->on_constraint},
          {"max_abs_psi", path->max_abs_psi},
          {"condition2_min_margin", path->min_margin},
          {"condition2_t", path->t_min_margin},
          {"max_norm_J2inv_J1", number(path->max_norm_X)},
          {"condition3_min_lambda", path->min_lambda},
          {"condition3_t", path->t_min_lambda},
          {"condition3_lower_bound", number(path->min_lower_bound)},
          {"condition3_vertex", corner_json(path->vertex)},
          {"condition3_consistent",
           path->consistent ? detail::consistent_json(*path->consistent) : json(nullptr)},
          {"good", path->good}};
}

json condition3_json(const SampledConditionsReport& r) {
  if (r.consistent)
    return {{"set", name_of(Condition3Set::kConsistent)},
            {"consistent", detail::consistent_json(*r.consistent)},
            {"holds", r.c3_holds},
            {"proven_by_lower_bound", r.c3_proven},
            {"min_lambda", r.min_lambda},
            {"min_lambda_q", vec_json(r.at_min_lambda)},
            {"min_lower_bound", number(r.min_lower_bound)},
            {"failing_samples", r.failing_samples},
            {"at_true_phi1", r.at_true ? json(*r.at_true) : json(nullptr)},
            {"at_phi1_hat0", r.at_hat0 ? json(*r.at_hat0) : json(nullptr)}};
  return {{"set", name_of(Condition3Set::kBox)},
          {"check", "sampled: vertex search (enumerated up to 2^8 vertices, else alternation); "
                    "certified: Weyl lower bound"},
          {"holds", r.c3_holds},
          {"proven_by_lower_bound", r.c3_proven},
          {"min_lambda", r.min_lambda},
          {"min_lambda_q", vec_json(r.at_min_lambda)},
          {"vertex", corner_json(r.worst_vertex)},
          {"vertex_phi1", vec_json(r.worst_vertex.phi)},
          {"min_lower_bound", r.min_lower_bound},
          {"failing_samples", r.failing_samples},
          {"distinct_vertices", r.distinct_vertices},
          {"at_true_phi1", r.at_true ? json(*r.at_true) : json(nullptr)},
          {"at_phi1_hat0", r.at_hat0 ? json(*r.at_hat0) : json(nullptr)},
          {"box_holds_true_phi1", r.box_holds_true ? json(*r.box_holds_true) : json(nullptr)}};
}

}  // namespace

std::string sampled_conditions_json(const SampledConditionsReport& r,
                                    const std::optional<SampledPath>& path,
                                    const ConditionsProvenance& from) {
  json j = detail::report_head(from, r.options);
  j["manifold"] = manifold_json(r);
  j["condition1"] = {{"holds", r.c1_holds},
                     {"max_norm_pinv_L", r.c1_max},
                     {"points_evaluated", r.c1_evaluated}};
  j["condition2"] = {{"holds", r.c2_holds},
                     {"margin", "sigma_min(J2)"},
                     {"min_margin", r.min_margin},
                     {"min_margin_q", vec_json(r.at_min_margin)},
                     {"max_norm_J2inv_J1_samples", number(r.max_norm_X)},
                     {"min_best_margin_samples", r.min_best_margin},
                     {"singular_points", singular_json(r.singular)},
                     {"minimisations", singular_json(r.minima)}};
  j["condition3"] = condition3_json(r);
  j["desired_path"] = path_json(path);
  return j.dump(2) + "\n";
}

std::string sampled_conditions_summary(const SampledConditionsReport& r,
                                       const std::optional<SampledPath>& path,
                                       const ConditionsProvenance& from) {
  const std::string indent = "\n             ";
  const SampledManifold& man = r.manifold;
  const ConditionsOptions& o = r.options;
  std::ostringstream s;
  const int n = static_cast<int>(man.seed.size()), dim = static_cast<int>(man.box.size());
  s << "hinfcon check conditions: Theorem 1 on " << from.scenario << " (" << from.scenario_hash
    << ")\n"
    << "constraint   " << from.constraint << " [" << from.constraint_source << "]\n"
    << "partition    " << partition_text(o.partition) << "; alpha = " << g6(o.alpha)
    << ", kappa = " << g6(o.kappa) << "\n"
    << "manifold     dimension r = " << dim << " (n = " << n << ", m = " << n - dim
    << "), sampled: " << man.samples.size() - 1 << " of " << man.requested
    << " Halton points of theta1 in " << box_text(man) << " reached by continuation from the seed "
    << q_text(man.seed) << "; " << man.unreached.size() << " unreached (no solution on the branch"
    << indent << "there: outside the surface's reach or behind the singular set)\n\n";
  s << "condition 1  " << (r.c1_holds ? "holds" : "FAILS")
    << ": L^T L = I + X^T X >= I for L = [I; X] (15), so ||(L^T L)^-1 L^T|| <= 1;" << indent
    << "max over the samples " << g6(r.c1_max) << " (" << r.c1_evaluated << " points)\n";
  s << "condition 2  " << (r.c2_holds ? "holds" : "FAILS")
    << " on the sampled manifold: min sigma_min(J2) = " << g6(r.min_margin) << " at q = "
    << q_text(r.at_min_margin) << indent << "(" << r.minima.size()
    << " local minimisations from the samples with the smallest margin); "
    << r.singular.size() << " singular point(s) J2 rank-deficient";
  std::size_t shown = 0;
  for (const SingularPoint& p : r.singular)
    if (shown++ < 3) s << indent << "  q = " << q_text(p.q) << ", sigma_min = " << g6(p.margin);
  if (r.singular.size() > 3) s << indent << "  ...";
  s << indent << "max ||J2^-1 J1|| over the samples " << g6(r.max_norm_X)
    << "; min margin of the best partition " << g6(r.min_best_margin) << "\n";
  if (r.consistent)
    s << detail::consistent_summary(*r.consistent, o, "samples", indent);
  else
    s << "condition 3  " << (r.c3_holds ? "holds" : "FAILS")
      << ": min over the Phi1 box of lambda_min((1+alpha)I + kappa M^) = " << g6(r.min_lambda)
      << " at q = " << q_text(r.at_min_lambda) << indent << "(attained at a box vertex; "
      << r.failing_samples << " of " << man.samples.size() << " samples fail; Weyl lower bound "
      << g6(r.min_lower_bound) << (r.c3_proven ? ": proven" : "") << ")";
  if (r.at_true || r.at_hat0) {
    s << indent << "min over the samples";
    if (r.at_true) s << " at the true Phi1 " << g6(*r.at_true);
    if (r.at_true && r.at_hat0) s << ",";
    if (r.at_hat0) s << " at Phi1_hat(0) " << g6(*r.at_hat0);
  }
  if (r.box_holds_true && !*r.box_holds_true) s << indent << "note: the box does not hold the true Phi1";
  s << "\n";
  if (path) {
    s << "desired path theta_d(t), t in [0, " << g6(path->T) << "] s: ";
    if (!path->on_constraint) {
      s << "NOT on this constraint (max |Psi(theta_d)| = " << g6(path->max_abs_psi) << ")\n";
    } else {
      s << (path->good ? "stays in the good region" : "LEAVES the good region") << indent
        << "condition-2 margin min " << g6(path->min_margin) << " at t = " << g6(path->t_min_margin)
        << " s, max ||J2^-1 J1|| " << g6(path->max_norm_X) << indent
        << "condition-3 margin min " << g6(path->min_lambda) << " at t = " << g6(path->t_min_lambda)
        << " s ("
        << (path->consistent ? "over the consistent set, " + consistent_check_text(*path->consistent)
                             : "box minimum")
        << "; " << (path->consistent ? "certified" : "Weyl") << " lower bound "
        << g6(path->min_lower_bound) << ")\n";
    }
  }
  s << "\nverdict      condition 1 " << (r.c1_holds ? "holds" : "fails") << indent
    << "condition 2 " << (r.c2_holds ? "holds on the sampled manifold" : "fails on the sampled manifold");
  if (path && path->on_constraint)
    s << (path->min_margin > o.singular_tol ? ", holds along the desired path"
                                            : ", fails along the desired path");
  s << indent << "condition 3 " << (r.c3_holds ? "holds" : "fails")
    << (r.consistent ? std::string(" over the consistent set (") +
                           (r.c3_proven ? "certified" : "sampled") + ") on the samples"
                     : std::string(" over the Phi1 box on the samples"));
  if (path && path->on_constraint)
    s << (path->min_lambda > 0.0 ? ", holds along the desired path" : ", fails along the desired path");
  s << "\n";
  return s.str();
}

std::string sampled_conditions_figure_script(const SampledConditionsReport& r,
                                             const std::optional<SampledPath>& path,
                                             const ConditionsProvenance& from) {
  using figure::quoted;
  const SampledManifold& man = r.manifold;
  const Partition& P = man.partition;
  const bool plane = man.box.size() >= 2;
  const int a = P.independent[0], b = plane ? P.independent[1] : -1;
  double top = 0.0;
  for (const SampledPointConditions& p : r.points) top = std::max(top, p.c2.margin);
  std::ostringstream s;
  s << "set title " << quoted("Theorem 1, condition 2 on " + from.scenario) << ".\"\\n\"."
    << quoted(from.constraint) << " noenhanced font ',10'\n"
    << "set xlabel 'q" << a + 1 << " (rad)'\n"
    << (plane ? "set ylabel 'q" + std::to_string(b + 1) + " (rad)'\n"
              : std::string("set ylabel 'margin {/Symbol s}_{min}(J_2)'\n"))
    << "set cblabel 'condition-2 margin {/Symbol s}_{min}(J_2)'\n"
    << "set cbrange [0:" << format_number(top > 0.0 ? top : 1.0) << "]\n"
    << "set palette defined (0 '#b2182b', 0.25 '#ef8a62', 0.5 '#fddbc7', 0.75 '#67a9cf', "
       "1 '#2166ac')\n"
    << "set grid\nset key outside bottom center horizontal\n";
  std::vector<std::string> plots{"'-' using 1:2:3 with points pt 7 ps 0.5 lc palette title "
                                 "'samples of {/Symbol Y} = 0'"};
  if (!r.singular.empty())
    plots.push_back("'-' with points pt 7 ps 1.6 lc rgb 'black' title 'singular: J_2 rank-deficient'");
  const bool show_path = path && path->on_constraint && plane;
  if (show_path)
    plots.push_back("'-' with lines lw 4 lc rgb '#1a1a1a' title 'desired path {/Symbol q}_d(t)'");
  s << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) s << (k ? ", \\\n     " : "") << plots[k];
  s << "\n";
  for (std::size_t i = 0; i < man.samples.size(); ++i) {
    const Vec& q = man.samples[i].q;
    const double m = r.points[i].c2.margin;
    s << format_number(q[a]) << " " << format_number(plane ? q[b] : m) << " " << format_number(m)
      << "\n";
  }
  s << "e\n";
  if (!r.singular.empty()) {
    for (const SingularPoint& p : r.singular)
      s << format_number(p.q[a]) << " " << format_number(plane ? p.q[b] : p.margin) << "\n";
    s << "e\n";
  }
  if (show_path) {
    for (const Vec& q : path->theta) s << format_number(q[a]) << " " << format_number(q[b]) << "\n";
    s << "e\n";
  }
  return s.str();
}

}  // namespace hinfcon::conditions
