#include "hinfcon/analysis/gain/hinf_norm.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfcon/common/error.h"

namespace hinfcon::gain {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();
// An eigenvalue of A with real part ≥ −kHurwitzMargin ‖A‖ counts as on or right of the axis.
constexpr double kHurwitzMargin = 100 * kEps;
// An eigenvalue λ of H(γ) counts as imaginary when |Re λ| ≤ kImaginaryTol · max_i |λ_i|. A
// spurious crossing only costs one more σ evaluation (no midpoint then exceeds γ), and a missed
// one only happens for a near-tangency whose excess over γ is below the tolerance.
constexpr double kImaginaryTol = 1e-8;

std::string complex_text(std::complex<double> z) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "%.6g %c %.6gi", z.real(), z.imag() < 0 ? '-' : '+',
                std::abs(z.imag()));
  return buf;
}

void check_hurwitz(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  const double margin = kHurwitzMargin * A.lpNorm<Eigen::Infinity>();
  for (Eigen::Index i = 0; i < poles.size(); ++i)
    if (poles[i].real() >= -margin)
      throw ConfigError("the H∞ norm is infinite: A has an eigenvalue with real part ≥ 0: λ = " +
                        complex_text(poles[i]));
}

// The frequency of the most lightly damped pole, |λ| maximising |Im λ / Re λ| / |λ|, or the
// smallest |λ| when all poles are real (Bruinsma & Steinbuch's starting frequency).
double resonant_frequency(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  double best = -1.0, omega = kInf;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const std::complex<double> p = poles[i];
    if (p.imag() == 0.0) continue;
    const double score = std::abs(p.imag() / p.real()) / std::abs(p);
    if (score > best) best = score, omega = std::abs(p);
  }
  if (best >= 0.0) return omega;
  for (Eigen::Index i = 0; i < poles.size(); ++i) omega = std::min(omega, std::abs(poles[i]));
  return omega;
}

// The frequencies ω ≥ 0 with jω an eigenvalue of H(γ), ascending.
std::vector<double> crossings(const LinearSystem& s, double gamma) {
  const Eigen::Index n = s.states(), m = s.inputs(), p = s.outputs();
  const Eigen::MatrixXd R = gamma * gamma * Eigen::MatrixXd::Identity(m, m) - s.D.transpose() * s.D;
  const Eigen::LLT<Eigen::MatrixXd> llt(R);
  const Eigen::MatrixXd RiDt = llt.solve(s.D.transpose());  // R⁻¹Dᵀ
  const Eigen::MatrixXd RiBt = llt.solve(s.B.transpose());  // R⁻¹Bᵀ
  const Eigen::MatrixXd Ah = s.A + s.B * RiDt * s.C;
  Eigen::MatrixXd H(2 * n, 2 * n);
  H.topLeftCorner(n, n) = Ah;
  H.topRightCorner(n, n) = s.B * RiBt;
  H.bottomLeftCorner(n, n) =
      -s.C.transpose() * (Eigen::MatrixXd::Identity(p, p) + s.D * RiDt) * s.C;
  H.bottomRightCorner(n, n) = -Ah.transpose();
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(H, false).eigenvalues();
  const double scale = std::max(lambda.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  std::vector<double> omega;
  for (Eigen::Index i = 0; i < lambda.size(); ++i)
    if (std::abs(lambda[i].real()) <= kImaginaryTol * scale)
      omega.push_back(std::abs(lambda[i].imag()));
  std::sort(omega.begin(), omega.end());
  omega.erase(std::unique(omega.begin(), omega.end()), omega.end());
  return omega;
}

}  // namespace

double max_singular_value(const LinearSystem& s, double omega) {
  if (std::isinf(omega)) return Eigen::JacobiSVD<Eigen::MatrixXd>(s.D).singularValues()(0);
  const Eigen::Index n = s.states();
  const Eigen::MatrixXcd M = std::complex<double>(0.0, omega) * Eigen::MatrixXcd::Identity(n, n) -
                             s.A.cast<std::complex<double>>();
  const Eigen::MatrixXcd G =
      s.C.cast<std::complex<double>>() *
          Eigen::PartialPivLU<Eigen::MatrixXcd>(M).solve(s.B.cast<std::complex<double>>()) +
      s.D.cast<std::complex<double>>();
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
}

HinfNorm hinf_norm(const LinearSystem& sys, const HinfNormOptions& options) {
  sys.validate("H-infinity norm");
  if (!(options.rel_tol > 0.0 && options.rel_tol <= 0.1))
    throw ConfigError("H-infinity norm: rel_tol: expected a value in (0, 0.1], got " +
                      std::to_string(options.rel_tol));
  if (options.max_iterations < 1)
    throw ConfigError("H-infinity norm: max_iterations: expected at least 1, got " +
                      std::to_string(options.max_iterations));
  check_hurwitz(sys.A);

  HinfNorm r;
  double lower = max_singular_value(sys, kInf);
  r.peak_frequency = kInf;
  for (const double omega : {0.0, resonant_frequency(sys.A)}) {
    const double sigma = max_singular_value(sys, omega);
    if (sigma > lower) lower = sigma, r.peak_frequency = omega;
  }
  // G vanishes at ω = 0, at ∞ and at the resonant pole: with σ_max(D) = 0 and a zero of G at
  // the pole frequency this is G ≡ 0 in all but contrived cases; H(0) is undefined anyway.
  if (lower == 0.0) return r;

  const double tol = options.rel_tol;
  for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
    const double gamma = (1.0 + 2.0 * tol) * lower;
    const std::vector<double> omega = crossings(sys, gamma);
    double best = 0.0, best_omega = 0.0;
    for (std::size_t i = 0; i + 1 < omega.size(); ++i) {
      const double mid = 0.5 * (omega[i] + omega[i + 1]);
      const double sigma = max_singular_value(sys, mid);
      if (sigma > best) best = sigma, best_omega = mid;
    }
    if (best <= gamma) {  // no interval with σ_max > γ: γ bounds ‖G‖∞ from above
      r.lower = lower;
      r.upper = gamma;
      r.norm = (1.0 + tol) * lower;
      return r;
    }
    lower = best;
    r.peak_frequency = best_omega;
  }
  throw std::runtime_error("H-infinity norm: the bisection did not converge in " +
                           std::to_string(options.max_iterations) + " iterations (lower bound " +
                           std::to_string(lower) + ")");
}

}  // namespace hinfcon::gain
