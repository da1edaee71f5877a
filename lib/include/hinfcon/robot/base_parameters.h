#pragma once
// Base (identifiable) parameters: the minimal combinations of Φ1 that the torques depend on, so
// adaptive laws can run on a vector without unobservable directions.
//
// Stack the regressors of (8) at N random states (θ, θ̇, a, b) into W (Nn × p), so that the stacked
// torques are W Φ1. A QR factorisation with column pivoting, W Π = Q [R11 R12; 0 R22], gives the
// numerical rank r (the pivots |R_kk| above rank_tolerance · |R_00|), r independent columns W_i
// and the others as W_d = W_i β with β = R11⁻¹ R12. The dependencies are structural (they hold at
// every state), hence
//   Ω1ᵀ Φ1 = Ω_bᵀ Φ_b,   Φ_b = K Φ1,  K = [𝟙 β] Πᵀ (r × p),   Ω_b = rows `independent` of Ω1,
// for every Φ1. E = Π [𝟙; 0] (p × r) maps a base vector back to a full one (dependent entries
// zero), with K E = 𝟙.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/robot/robot_model.h"

namespace hinfcon {

struct BaseParameterOptions {
  int num_states = 32;     // random states stacked; needs num_states · n ≥ p
  std::uint64_t seed = 1;  // of the state generator (θ in [−π, π], θ̇, a, b in [−1, 1])
  double rank_tolerance = 1e-9;  // a pivot |R_kk| ≤ rank_tolerance · |R_00| counts as zero

  // False, with the reason in *why, when the options cannot work for `robot`.
  bool IsValid(const RobotModel& robot, std::string* why) const;
};

struct BaseParameters {
  int rank = 0;                    // r
  std::vector<int> independent;    // indices into Φ1 of the r kept parameters, in pivot order
  std::vector<int> dependent;      // the others
  Eigen::MatrixXd beta;            // r × (p − r)
  Eigen::MatrixXd base_from_full;  // K, r × p
  Eigen::MatrixXd full_from_base;  // E, p × r
  std::vector<std::string> names;  // Φ_b as combinations, e.g. "Izz2 + 0.5*m3"
  // |R_kk| / |R_00| of the last kept and the first dropped pivot: the gap that fixes the rank.
  double smallest_kept_pivot = 0.0;
  double largest_dropped_pivot = 0.0;

  // "r of p parameters are identifiable; pivot gap 3e-02 / 1e-17".
  std::string summary() const;
};

// ConfigError when the options are invalid for the robot.
BaseParameters compute_base_parameters(const RobotModel& robot,
                                       const BaseParameterOptions& options = {});

// A RobotModel whose parameters() are Φ_b = K Φ1 and whose regressor() is Ω_b; M, C, G and the
// kinematics are those of the full model.
class BaseParameterModel final : public RobotModel {
 public:
  explicit BaseParameterModel(std::shared_ptr<const RobotModel> full,
                              const BaseParameterOptions& options = {});

  std::string name() const override { return full_->name() + "-base"; }
  const RobotModel& full() const { return *full_; }
  const BaseParameters& base() const { return base_; }

 protected:
  void DoMassMatrix(const Vec& q, Mat& M) const override;
  void DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const override;
  void DoGravity(const Vec& q, Vec& G) const override;
  void DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                   Regressor& Omega1) const override;
  void DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const override;

 private:
  BaseParameterModel(std::shared_ptr<const RobotModel> full, BaseParameters base);

  std::shared_ptr<const RobotModel> full_;
  BaseParameters base_;
};

}  // namespace hinfcon
