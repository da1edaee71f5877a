#pragma once
// `hinfcon inspect` (issue 20): what a robot model (and a constraint on it) computes at one state,
// with the identities that check it:
//   the robot's warnings (RobotModel::warnings: massless or physically inconsistent links);
//   M(θ), its eigenvalues (Property 1: positive definite; a robot whose M(θ) is not is refused at
//     that θ, check_mass_matrix), C(θ, θ̇), G(θ);
//   the regressor Ω1(θ, θ̇, a, b) of (8) at random a, b and the residual
//     ‖Ω1ᵀΦ1 − (M a + C b + G)‖ relative to ‖M a‖ + ‖C b‖ + ‖G‖ (an identity: rounding level);
//   Ṁ − 2C skew-symmetric (Property 2): Ṁ by central differences along θ̇, the residual
//     ‖N + Nᵀ‖ / (‖Ṁ‖ + 2‖C‖), N = Ṁ − 2C (the difference step's truncation error, ~h²);
//   the base parameters (robot/base_parameters.h): rank, names;
//   with a constraint: Ψ(θ), J(θ), the best partition, J2's singular values, L of (15) and
//     ‖J L‖ (an identity: JL = 0).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/robot/base_parameters.h"
#include "hinfcon/robot/robot_model.h"

namespace hinfcon::inspect {

struct InspectOptions {
  std::uint64_t seed = 1;      // of the random a, b of the regressor check
  double fd_step = 1e-5;       // of Ṁ along θ̇, relative to max(1, ‖θ̇‖)
};

struct ConstraintView {
  std::string description;
  Eigen::VectorXd psi;
  Eigen::MatrixXd J;
  Partition partition;
  Eigen::VectorXd J2_singular_values;
  Eigen::MatrixXd L;
  double JL_norm = 0.0;
};

struct InspectReport {
  std::string robot;
  std::vector<std::string> warnings;  // the robot's, one line each
  int dof = 0, num_params = 0;
  Eigen::VectorXd q, qd, a, b;
  Eigen::MatrixXd M, C;
  Eigen::VectorXd G, M_eigenvalues;
  Eigen::MatrixXd Omega1;         // p × n
  Eigen::VectorXd phi1;
  std::vector<std::string> parameter_names;
  double regressor_residual = 0.0;  // relative
  double skew_residual = 0.0;       // relative
  BaseParameters base;
  std::optional<ConstraintView> constraint;
};

// Throws ConfigError when q, qd have the wrong size or are not finite, and when M(q) is not positive
// definite (naming q and the smallest eigenvalue).
InspectReport inspect(const RobotModel& robot, const Constraint* constraint, const Vec& q,
                      const Vec& qd, const InspectOptions& options = {});

// Text (aligned matrices, one section per item) and JSON of a report.
std::string inspect_text(const InspectReport& r);
std::string inspect_json(const InspectReport& r);

}  // namespace hinfcon::inspect
