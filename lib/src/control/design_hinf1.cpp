// Section VI: adaptive H∞ control I, (80)–(96); f̃, Φ̃1 and d are the disturbances.
#include <cstdio>

#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/control/designs.h"

namespace hinfcon {

namespace {

class Hinf1Design final : public ControllerDesign {
 public:
  Hinf1Design(const Eigen::MatrixXd& K_R, double alpha, const Eigen::Vector3d& gamma)
      : KR_(K_R), alpha_(alpha), g_(gamma) {}
  std::string name() const override { return "hinf1"; }
  bool uses_inverse() const override { return true; }
  bool projects_phi1() const override { return true; }       // (76)
  bool storage_has_phi1() const override { return false; }  // V3 (80)
  void stabilizer(ControllerSignals& s) const override {
    const long n = s.sigma.size();
    const double a1 = 1.0 + alpha_;
    // (89): R⁻¹ = 2(1+α)²/γ1² I + Ω1ᵀΩ1/γ2² + I/γ3² + K_R
    // (lazy products: these matrices are at most 7×7 and this runs at every trial λ of the loop)
    s.Rinv.noalias() = s.Omega1.transpose().lazyProduct(s.Omega1) / (g_[1] * g_[1]);
    s.Rinv.diagonal().array() += 2.0 * a1 * a1 / (g_[0] * g_[0]) + 1.0 / (g_[2] * g_[2]);
    s.Rinv += KR_.topLeftCorner(n, n);
    s.v.noalias() = -0.5 * s.Rinv.lazyProduct(s.sigma);  // (92)
    s.vRv = -0.5 * s.sigma.dot(s.v);                    // ¼σᵀR⁻¹σ
    const Vec KRs = KR_.lazyProduct(s.sigma);
    s.q = 0.25 * s.sigma.dot(KRs) +
          a1 * (1.0 - a1 / (2.0 * g_[0] * g_[0])) * s.mu.squaredNorm();  // (88)
  }
  void stabilizer_derivative(const ControllerSignals& s, const Regressor& dO,
                             Vec& dv) const override {
    // d(92): −½ (dΩ1ᵀΩ1 + Ω1ᵀdΩ1) σ / γ2²
    const ParamVec Os = s.Omega1.lazyProduct(s.sigma), dOs = dO.lazyProduct(s.sigma);
    dv.noalias() = -0.5 / (g_[1] * g_[1]) * (dO.transpose().lazyProduct(Os) +
                                             s.Omega1.transpose().lazyProduct(dOs));
  }
  double supply_deficit(const ControllerSignals& s, double f2, double p2,
                        double d2) const override {
    return s.q + s.vRv - g_[0] * g_[0] * f2 - g_[1] * g_[1] * p2 - g_[2] * g_[2] * d2;  // (96)
  }
  std::string inequality() const override { return "(96)"; }

 private:
  Mat KR_;  // fixed maximum size: no heap temporaries in stabilizer()
  double alpha_;
  Eigen::Vector3d g_;
};

}  // namespace

std::unique_ptr<ControllerDesign> make_hinf1_design(const Eigen::MatrixXd& K_R, double alpha,
                                                    const Eigen::Vector3d& gamma,
                                                    bool allow_violation) {
  if (K_R.rows() > kMaxDof)
    throw ConfigError("controller.K_R: " + std::to_string(K_R.rows()) + "x" +
                      std::to_string(K_R.cols()) + " is larger than the " +
                      std::to_string(kMaxDof) + " joints hinfcon supports");
  check_spd(K_R, K_R.rows(), "controller.K_R");
  if (!(gamma.minCoeff() > 0.0)) throw ConfigError("controller.gamma_hinf1: must be positive");
  if (!(gamma[0] * gamma[0] > (1.0 + alpha) / 2.0) && !allow_violation) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "controller.gamma_hinf1: gamma1^2 = %g must exceed (1 + alpha)/2 = %g for q(x) "
                  "to be positive (91); pass --allow-violation to run anyway",
                  gamma[0] * gamma[0], (1.0 + alpha) / 2.0);
    throw ConfigError(buf);
  }
  return std::make_unique<Hinf1Design>(K_R, alpha, gamma);
}

}  // namespace hinfcon
