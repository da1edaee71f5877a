#include "hinfcon/analysis/conditions/consistent_condition3.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hinfcon/actuator/projection.h"
#include "hinfcon/analysis/campaign/sampling.h"
#include "hinfcon/common/error.h"
#include "hinfcon/robot/chain_dynamics.h"
#include "hinfcon/robot/maths_visitor.h"

namespace hinfcon::conditions {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Alternation steps per start; each never increases the value, and it settles in a few.
constexpr int kAlternations = 50;

// max |entry| of a basis.
double scale_of(const std::vector<Mat>& basis, int first, int count) {
  double s = 0.0;
  for (int k = first; k < first + count; ++k) s = std::max(s, basis[k].cwiseAbs().maxCoeff());
  return s;
}

// M^(i)(Φ_i) = Σ_k Φ_ik M_{10i+k}: link i's part of M for its ten parameters.
Mat link_matrix(const std::vector<Mat>& basis, int link, const Eigen::Matrix<double, 10, 1>& phi) {
  Mat M = Mat::Zero(basis[0].rows(), basis[0].cols());
  for (int k = 0; k < 10; ++k) M += phi[k] * basis[10 * link + k];
  return M;
}

// P_i(v) with ⟨P_i(v), J⟩ = vᵀM^(i)(Φ(J))v, from w_k = vᵀM_{10i+k}v and the map J ↦ Φ(J) of
// parameters_of_pseudo_inertia (Ixx = Σ₂₂ + Σ₃₃, Ixy = −Σ₁₂, ...).
Eigen::Matrix4d rank_one_form(const std::vector<Mat>& basis, int link, const Vec& v) {
  double w[10];
  for (int k = 0; k < 10; ++k) w[k] = v.dot(basis[10 * link + k] * v);
  Eigen::Matrix4d P;
  P << w[7] + w[9], -0.5 * w[5], -0.5 * w[6], 0.5 * w[1],  //
      -0.5 * w[5], w[4] + w[9], -0.5 * w[8], 0.5 * w[2],   //
      -0.5 * w[6], -0.5 * w[8], w[4] + w[7], 0.5 * w[3],   //
      0.5 * w[1], 0.5 * w[2], 0.5 * w[3], w[0];
  return P;
}

// min over unit u, v of vᵀM^(i)(Φ(uuᵀ))v for one link, by alternation from `starts` directions of
// u (the unit vectors and Halton directions); the minimiser in u_out.
double rank_one_minimum(const std::vector<Mat>& basis, int link, int starts,
                        Eigen::Vector4d& u_out) {
  std::vector<Eigen::Vector4d> u0;
  for (int a = 0; a < 4; ++a) u0.push_back(Eigen::Vector4d::Unit(a));
  for (const std::vector<double>& h : campaign::halton(std::max(starts - 4, 1), 4)) {
    Eigen::Vector4d u(2.0 * h[0] - 1.0, 2.0 * h[1] - 1.0, 2.0 * h[2] - 1.0, 2.0 * h[3] - 1.0);
    if (u.norm() > 1e-6) u0.push_back(u.normalized());
  }
  double best = kInf;
  for (Eigen::Vector4d u : u0) {
    double value = kInf;
    for (int it = 0; it < kAlternations; ++it) {
      const Mat Mr = link_matrix(basis, link, parameters_of_pseudo_inertia(u * u.transpose()));
      const Eigen::SelfAdjointEigenSolver<Mat> ev(Mr);
      const Vec v = ev.eigenvectors().col(0);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eu(rank_one_form(basis, link, v));
      u = eu.eigenvectors().col(0);
      const double next = eu.eigenvalues()[0];
      const bool lower = it == 0 || next < value - 1e-15 * std::abs(value);
      value = std::min(value, next);
      if (!lower) break;
    }
    if (value < best) {
      best = value;
      u_out = u;
    }
  }
  return best;
}

// The robot's chain maths when it is a serial chain (maths_visitor.h), else nullptr.
const ChainModel<double>* chain_maths(const RobotModel& robot) {
  struct Find final : RobotMathsVisitor {
    const ChainModel<double>* chain = nullptr;
    void visit(const Planar2Maths&, const ParamVec&) override {}
    void visit(const ChainModel<double>& c, const ParamVec&) override { chain = &c; }
    void unsupported(const RobotModel&) override {}
  } find;
  robot.accept(find);
  return find.chain;
}

}  // namespace

std::vector<Mat> mass_parameter_basis(const RobotModel& robot, const Vec& q) {
  const int n = robot.dof(), p = robot.num_params();
  const Vec zero = Vec::Zero(n);
  Regressor R0, Rj;
  robot.regressor(q, zero, zero, zero, R0);
  std::vector<Mat> Mk(p, Mat::Zero(n, n));
  for (int j = 0; j < n; ++j) {
    Vec a = zero;
    a[j] = 1.0;
    robot.regressor(q, zero, a, zero, Rj);
    for (int k = 0; k < p; ++k)
      for (int i = 0; i < n; ++i) Mk[k](i, j) = Rj(k, i) - R0(k, i);
  }
  for (Mat& M : Mk) M = 0.5 * (M + M.transpose()).eval();
  return Mk;
}

std::vector<Mat> kinetic_mass_basis(const RobotModel& robot, const Vec& q) {
  const ChainModel<double>* chain = chain_maths(robot);
  if (!chain)
    throw ConfigError("condition 3 over the consistent set: the kinetic-energy form needs a "
                      "serial chain, " + robot.name() + " is not one");
  const ChainModel<double>& model = *chain;
  const int n = robot.dof();
  check_size("kinetic_mass_basis: joint vector", n, q.size());
  PoseArray<double> X;
  chain_joint_poses(model, q.data(), X);
  // E[i][j]: link i's velocity field for θ̇ = e_j, in link i's coordinates.
  std::vector<std::vector<Eigen::Matrix<double, 3, 4>>> E(n, std::vector<Eigen::Matrix<double, 3, 4>>(n));
  for (int j = 0; j < n; ++j) {
    Vec qd = Vec::Zero(n);
    qd[j] = 1.0;
    MotionArray<double> V;
    chain_velocities(model, X, qd.data(), V);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d w = V[i].head<3>();
      Eigen::Matrix<double, 3, 4> e;
      e << 0.0, -w[2], w[1], V[i][3],  //
          w[2], 0.0, -w[0], V[i][4],   //
          -w[1], w[0], 0.0, V[i][5];
      E[i][j] = e;
    }
  }
  std::vector<Mat> Mk(10 * n, Mat::Zero(n, n));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 10; ++k) {
      const Eigen::Matrix4d J = pseudo_inertia(Eigen::Matrix<double, 10, 1>::Unit(k));
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) Mk[10 * i + k](a, b) = (E[i][a] * J * E[i][b].transpose()).trace();
    }
  return Mk;
}

Eigen::Matrix<double, 10, 1> parameters_of_pseudo_inertia(const Eigen::Matrix4d& J) {
  const Eigen::Matrix3d S = 0.5 * (J.topLeftCorner<3, 3>() + J.topLeftCorner<3, 3>().transpose());
  const Eigen::Matrix3d I = S.trace() * Eigen::Matrix3d::Identity() - S;  // Ī = tr(Σ)𝟙 − Σ
  Eigen::Matrix<double, 10, 1> phi;
  phi << J(3, 3), 0.5 * (J(0, 3) + J(3, 0)), 0.5 * (J(1, 3) + J(3, 1)), 0.5 * (J(2, 3) + J(3, 2)),
      I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return phi;
}

ConsistentMinimum condition3_over_consistent(const RobotModel& robot, const Vec& q, double alpha,
                                             double kappa, int starts) {
  const int n = robot.dof();
  if (robot.num_params() != 10 * n)
    throw ConfigError("condition 3 over the consistent set: needs ten parameters per link (" +
                      std::to_string(10 * n) + "), " + robot.name() + " has " +
                      std::to_string(robot.num_params()));
  const std::vector<Mat> basis = mass_parameter_basis(robot, q);
  ConsistentMinimum out;
  out.value = 1.0 + alpha;  // at Φ̂ = 0 ∈ C
  out.lower_bound = -kInf;
  out.certificate_residual = std::numeric_limits<double>::quiet_NaN();
  if (chain_maths(robot)) {
    const std::vector<Mat> kinetic = kinetic_mass_basis(robot, q);
    double diff = 0.0;
    for (std::size_t k = 0; k < basis.size(); ++k)
      diff = std::max(diff, (basis[k] - kinetic[k]).cwiseAbs().maxCoeff());
    const double scale = scale_of(basis, 0, static_cast<int>(basis.size()));
    out.certificate_residual = scale > 0.0 ? diff / scale : diff;
    out.certified = out.certificate_residual <= kCertificateTol;
    if (out.certified) out.lower_bound = 1.0 + alpha;
  }
  out.rank_one_min = kInf;
  Eigen::Vector4d u_worst = Eigen::Vector4d::Unit(3);
  for (int i = 0; i < n; ++i) {
    const double scale = scale_of(basis, 10 * i, 10);
    if (!(scale > 0.0)) continue;  // a link that does not move: M does not see its parameters
    Eigen::Vector4d u = Eigen::Vector4d::Unit(3);
    const double d = rank_one_minimum(basis, i, starts, u) / scale;
    if (d < out.rank_one_min) {
      out.rank_one_min = d;
      out.link = i;
      u_worst = u;
    }
  }
  if (out.link >= 0 && out.rank_one_min < -kRankOneFloor) {
    ParamVec w = ParamVec::Zero(robot.num_params());
    w.segment<10>(10 * out.link) = parameters_of_pseudo_inertia(u_worst * u_worst.transpose());
    Mat M;
    robot.mass_matrix_for(w, q, M);
    const double d = Eigen::SelfAdjointEigenSolver<Mat>(M, Eigen::EigenvaluesOnly).eigenvalues()[0];
    if (d < 0.0) {
      w *= 2.0 * (1.0 + alpha) / (kappa * -d);  // λ_min((1+α)I + κ s M_r) = (1+α) + κ s d
      out.witness = w;
      out.value = -(1.0 + alpha);
    }
  }
  return out;
}

ConsistentCondition3::ConsistentCondition3() : min_value(kInf), min_lower_bound(kInf), min_rank_one(kInf) {}

void ConsistentCondition3::add(const Vec& q, const ConsistentMinimum& c) {
  ++points;
  failing += c.witness.has_value();
  certified += c.certified;
  if (std::isnan(c.certificate_residual))
    max_certificate_residual = c.certificate_residual;
  else if (!std::isnan(max_certificate_residual))
    max_certificate_residual = std::max(max_certificate_residual, c.certificate_residual);
  min_lower_bound = std::min(min_lower_bound, c.lower_bound);
  if (c.value < min_value || (c.value == min_value && c.rank_one_min < min_rank_one)) {
    min_value = c.value;
    at = q;
    witness = c.witness;
  }
  min_rank_one = std::min(min_rank_one, c.rank_one_min);
  holds = failing == 0;
  proven = certified == points;
}

ConsistentCondition3 consistent_condition3_over(const RobotModel& robot, const std::vector<Vec>& qs,
                                                double alpha, double kappa) {
  ConsistentCondition3 r;
  for (const Vec& q : qs) r.add(q, condition3_over_consistent(robot, q, alpha, kappa));
  return r;
}

std::string consistent_set_text() {
  return "the physically consistent set {Phi1^ : J_i(Phi1^) >= 0 for every link} that "
         "controller.phi1_projection = \"consistent\" keeps Phi1^ in (no other bound)";
}

std::string consistent_check_text(const ConsistentCondition3& r) {
  return r.proven ? "certified (M^ is the links' kinetic energy, >= 0 on the set) and sampled "
                    "(rank-one pseudo-inertias, point masses)"
                  : "sampled only (rank-one pseudo-inertias, point masses; no certificate: " +
                        std::string(std::isnan(r.max_certificate_residual)
                                        ? "not a serial chain"
                                        : "the kinetic-energy form does not reproduce M") +
                        ")";
}

}  // namespace hinfcon::conditions
