// Section V: adaptive control with the adaptive inverse of the input nonlinearity,
// (72), (73), (76)–(79).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "hinfcon/common/error.h"
#include "hinfcon/control/designs.h"

namespace hinfcon {

void check_spd(const Eigen::MatrixXd& M, long n, const char* what) {
  check_size(what, n, M.rows());
  check_size(what, n, M.cols());
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + M.cwiseAbs().maxCoeff()))
    throw ConfigError(std::string(what) + ": must be symmetric");
  if (Eigen::LLT<Eigen::MatrixXd>(M).info() != Eigen::Success)
    throw ConfigError(std::string(what) + ": must be positive definite");
}

namespace {

class AdaptiveInverseDesign final : public ControllerDesign {
 public:
  AdaptiveInverseDesign(const Eigen::MatrixXd& K, double alpha)
      : K_(K), alpha_(alpha),
        kmin_(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues().minCoeff()) {}
  std::string name() const override { return "adaptive-inverse"; }
  bool uses_inverse() const override { return true; }
  bool projects_phi1() const override { return true; }     // (76)
  bool storage_has_phi1() const override { return true; }  // V2 (73)
  void stabilizer(ControllerSignals& s) const override {
    const long n = s.sigma.size();
    s.Rinv = K_.topLeftCorner(n, n);
    s.v = -(s.Rinv * s.sigma);  // (78)
    s.q = 0.0;
    s.vRv = 0.0;
  }
  void stabilizer_derivative(const ControllerSignals& s, const Regressor&,
                             Vec& dv) const override {
    dv.setZero(s.sigma.size());  // (78) −Kσ does not depend on Ω1
  }
  double supply_deficit(const ControllerSignals& s, double, double, double d2) const override {
    // (79), second line
    return (1.0 + alpha_) * s.mu.squaredNorm() + 0.5 * kmin_ * s.sigma.squaredNorm() -
           d2 / (2.0 * kmin_);
  }
  std::string inequality() const override { return "(79)"; }

 private:
  Eigen::MatrixXd K_;
  double alpha_, kmin_;
};

}  // namespace

std::unique_ptr<ControllerDesign> make_adaptive_inverse_design(const Eigen::MatrixXd& K,
                                                               double alpha) {
  check_spd(K, K.rows(), "controller.K");
  return std::make_unique<AdaptiveInverseDesign>(K, alpha);
}

}  // namespace hinfcon
