// Section VII: adaptive H∞ control II, (97)–(107); Φ̃1 and d are the disturbances (γ1: Φ̃1,
// γ2: d — Section VII renumbers the γ's, NOTES).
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
    s.Rinv = s.Omega1.transpose() * s.Omega1 / (g_[0] * g_[0]);
    s.Rinv.diagonal().array() += 1.0 / (g_[1] * g_[1]);
    s.Rinv += KR_.topLeftCorner(n, n);
    s.v = -0.5 * (s.Rinv * s.sigma);  // (105)
    s.vRv = 0.25 * s.sigma.dot(s.Rinv * s.sigma);
    s.q = 0.25 * s.sigma.dot(KR_ * s.sigma) + (1.0 + alpha_) * s.mu.squaredNorm();  // (102)
  }
  double supply_deficit(const ControllerSignals& s, double, double p2, double d2) const override {
    return s.q + s.vRv - g_[0] * g_[0] * p2 - g_[1] * g_[1] * d2;  // (107)
  }
  std::string inequality() const override { return "(107)"; }

 private:
  Eigen::MatrixXd KR_;
  double alpha_;
  Eigen::Vector2d g_;
};

}  // namespace

std::unique_ptr<ControllerDesign> make_hinf2_design(const Eigen::MatrixXd& K_R, double alpha,
                                                    const Eigen::Vector2d& gamma) {
  check_spd(K_R, K_R.rows(), "controller.K_R");
  if (!(gamma.minCoeff() > 0.0)) throw ConfigError("controller.gamma_hinf2: must be positive");
  return std::make_unique<Hinf2Design>(K_R, alpha, gamma);
}

}  // namespace hinfcon
