// Section VII: adaptive H∞ control II, (97)–(107); Φ̃1 and d are the disturbances (γ1: Φ̃1,
// γ2: d — Section VII renumbers the γ's, NOTES).
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/control/designs.h"

namespace hinfcon {

namespace {

class Hinf2Design final : public ControllerDesign {
 public:
  Hinf2Design(const Eigen::MatrixXd& K_R, double alpha, const Eigen::Vector2d& gamma)
      : KR_(K_R), alpha_(alpha), g_(gamma) {}
  std::string name() const override { return "hinf2"; }
  bool uses_inverse() const override { return true; }
  bool projects_phi1() const override { return true; }       // (76)
  bool storage_has_phi1() const override { return false; }  // V3 (80)
  void stabilizer(ControllerSignals& s) const override {
    const long n = s.sigma.size();
    // (103): R⁻¹ = Ω1ᵀΩ1/γ1² + I/γ2² + K_R
    // (lazy products: these matrices are at most 7×7 and this runs at every trial λ of the loop)
    s.Rinv.noalias() = s.Omega1.transpose().lazyProduct(s.Omega1) / (g_[0] * g_[0]);
    s.Rinv.diagonal().array() += 1.0 / (g_[1] * g_[1]);
    s.Rinv += KR_.topLeftCorner(n, n);
    s.v.noalias() = -0.5 * s.Rinv.lazyProduct(s.sigma);  // (105)
    s.vRv = -0.5 * s.sigma.dot(s.v);                    // ¼σᵀR⁻¹σ
    const Vec KRs = KR_.lazyProduct(s.sigma);
    s.q = 0.25 * s.sigma.dot(KRs) + (1.0 + alpha_) * s.mu.squaredNorm();  // (102)
  }
  void stabilizer_derivative(const ControllerSignals& s, const Regressor& dO,
                             Vec& dv) const override {
    // d(105): −½ (dΩ1ᵀΩ1 + Ω1ᵀdΩ1) σ / γ1²
    const ParamVec Os = s.Omega1.lazyProduct(s.sigma), dOs = dO.lazyProduct(s.sigma);
    dv.noalias() = -0.5 / (g_[0] * g_[0]) * (dO.transpose().lazyProduct(Os) +
                                             s.Omega1.transpose().lazyProduct(dOs));
  }
  double supply_deficit(const ControllerSignals& s, double, double p2, double d2) const override {
    return s.q + s.vRv - g_[0] * g_[0] * p2 - g_[1] * g_[1] * d2;  // (107)
  }
  std::string inequality() const override { return "(107)"; }

 private:
  Mat KR_;  // fixed maximum size: no heap temporaries in stabilizer()
  double alpha_;
  Eigen::Vector2d g_;
};

}  // namespace

std::unique_ptr<ControllerDesign> make_hinf2_design(const Eigen::MatrixXd& K_R, double alpha,
                                                    const Eigen::Vector2d& gamma) {
  if (K_R.rows() > kMaxDof)
    throw ConfigError("controller.K_R: " + std::to_string(K_R.rows()) + "x" +
                      std::to_string(K_R.cols()) + " is larger than the " +
                      std::to_string(kMaxDof) + " joints hinfcon supports");
  check_spd(K_R, K_R.rows(), "controller.K_R");
  if (!(gamma.minCoeff() > 0.0)) throw ConfigError("controller.gamma_hinf2: must be positive");
  return std::make_unique<Hinf2Design>(K_R, alpha, gamma);
}

}  // namespace hinfcon
