// Section III: conventional adaptive control under constraint, (35)–(37), (41), (42).
#include "hinfcon/control/designs.h"

namespace hinfcon {

namespace {

class AdaptiveDesign final : public ControllerDesign {
 public:
  AdaptiveDesign(const Eigen::MatrixXd& K, double alpha) : K_(K), alpha_(alpha) {}
  std::string name() const override { return "adaptive"; }
  bool uses_inverse() const override { return false; }
  bool projects_phi1() const override { return false; }  // (37)
  bool storage_has_phi1() const override { return true; }  // V1 (41)
  void stabilizer(ControllerSignals& s) const override {
    const long n = s.sigma.size();
    s.Rinv = K_.topLeftCorner(n, n);
    s.v = -(s.Rinv * s.sigma);  // −Kσ of (35)
    s.q = 0.0;
    s.vRv = 0.0;
  }
  void stabilizer_derivative(const ControllerSignals& s, const Regressor&,
                             Vec& dv) const override {
    dv.setZero(s.sigma.size());  // −Kσ does not depend on Ω1
  }
  double supply_deficit(const ControllerSignals& s, double, double, double) const override {
    return s.sigma.dot(K_ * s.sigma) + (1.0 + alpha_) * s.mu.squaredNorm();  // (42)
  }
  std::string inequality() const override { return "(42)"; }

 private:
  Eigen::MatrixXd K_;
  double alpha_;
};

}  // namespace

std::unique_ptr<ControllerDesign> make_adaptive_design(const Eigen::MatrixXd& K, double alpha) {
  check_spd(K, K.rows(), "controller.K");
  return std::make_unique<AdaptiveDesign>(K, alpha);
}

}  // namespace hinfcon
