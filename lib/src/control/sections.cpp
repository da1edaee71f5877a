// Validation and factories of the four sections' laws (the maths are in the section headers).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/control/section3_adaptive.h"
#include "hinfcon/control/section5_adaptive_inverse.h"
#include "hinfcon/control/section6_hinf1.h"
#include "hinfcon/control/section7_hinf2.h"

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

// K or K_R: symmetric positive definite and no larger than the joints hinfcon supports.
Mat gain_matrix(const Eigen::MatrixXd& K, const char* what) {
  if (K.rows() > kMaxDof)
    throw ConfigError(std::string(what) + ": " + std::to_string(K.rows()) + "x" +
                      std::to_string(K.cols()) + " is larger than the " +
                      std::to_string(kMaxDof) + " joints hinfcon supports");
  check_spd(K, K.rows(), what);
  return K;
}

}  // namespace

std::unique_ptr<Design> make_adaptive_design(const Eigen::MatrixXd& K, double alpha) {
  return std::make_unique<SectionDesign<AdaptiveSection>>(
      AdaptiveSection{gain_matrix(K, "controller.K"), alpha});
}

std::unique_ptr<Design> make_adaptive_inverse_design(const Eigen::MatrixXd& K, double alpha) {
  const Mat k = gain_matrix(K, "controller.K");
  const double k_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues().minCoeff();
  return std::make_unique<SectionDesign<AdaptiveInverseSection>>(
      AdaptiveInverseSection{k, alpha, k_min});
}

Hinf1Section make_hinf1_section(const Eigen::MatrixXd& K_R, double alpha,
                                const Eigen::Vector3d& gamma, bool allow_violation) {
  Hinf1Section s{gain_matrix(K_R, "controller.K_R"), alpha, gamma};
  if (!(gamma.minCoeff() > 0.0)) throw ConfigError("controller.gamma_hinf1: must be positive");
  if (!s.condition91() && !allow_violation) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "controller.gamma_hinf1: gamma1^2 = %g must exceed (1 + alpha)/2 = %g for q(x) "
                  "to be positive (91); pass --allow-violation to run anyway",
                  gamma[0] * gamma[0], (1.0 + alpha) / 2.0);
    throw ConfigError(buf);
  }
  return s;
}

std::unique_ptr<Design> make_hinf1_design(const Eigen::MatrixXd& K_R, double alpha,
                                          const Eigen::Vector3d& gamma, bool allow_violation) {
  return std::make_unique<SectionDesign<Hinf1Section>>(
      make_hinf1_section(K_R, alpha, gamma, allow_violation));
}

Hinf2Section make_hinf2_section(const Eigen::MatrixXd& K_R, double alpha,
                                const Eigen::Vector2d& gamma) {
  Hinf2Section s{gain_matrix(K_R, "controller.K_R"), alpha, gamma};
  if (!(gamma.minCoeff() > 0.0)) throw ConfigError("controller.gamma_hinf2: must be positive");
  return s;
}

std::unique_ptr<Design> make_hinf2_design(const Eigen::MatrixXd& K_R, double alpha,
                                          const Eigen::Vector2d& gamma) {
  return std::make_unique<SectionDesign<Hinf2Section>>(make_hinf2_section(K_R, alpha, gamma));
}

}  // namespace hinfcon
