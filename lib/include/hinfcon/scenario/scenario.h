#pragma once
// A scenario: robot, constraint, task, start, actuators, controller settings and numerics, as read
// from a human-written TOML file (scenario_file.h) or a built-in one. SI units, angles in rad.
// Every field is validated when the file is read; the structs below hold checked values only.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hinfcon/common/kinds.h"
#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/control/exogenous.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/robot/serial_chain.h"

namespace hinfcon {

// The robot of a scenario:
//   planar2  the analytic two-link arm (planar2.h), parameters in `planar2`;
//   builtin  a built-in serial chain (builtin_robots.h) named `name`;
//   dh       a Denavit–Hartenberg table with link inertias, in `dh`;
//   urdf     a URDF file (urdf_chain.h) at `urdf_path` (resolved against the scenario's folder).
// For builtin, dh and urdf, `chain` is the checked chain description the robot is built from,
// with its end-effector point set by constraint.tool when the file gives one.
struct RobotSpec {
  std::string type = "planar2";
  Planar2Params planar2;
  std::string name;       // builtin
  DhTable dh;             // dh, and builtin (its table)
  std::string urdf_path;  // urdf, as resolved
  SerialChainDescription chain;

  bool is_chain() const { return type != "planar2"; }
};

// Task-space surfaces, each one scalar constraint (m = 1) on the end-effector point: line and
// circle in the plane of a planar robot (2-D fields), plane and sphere for spatial robots (3-D
// fields).
struct ConstraintSpec {
  std::string type;  // "line" | "circle" | "plane" | "sphere"
  Eigen::Vector2d point = Eigen::Vector2d::Zero();   // line: a point on it
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX(); // line: normal (normalised when built)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // circle
  double radius = 0.0;                               // circle, sphere
  Eigen::Vector3d point3 = Eigen::Vector3d::Zero();  // plane: a point on it
  Eigen::Vector3d normal3 = Eigen::Vector3d::UnitZ();  // plane: normal (normalised when built)
  Eigen::Vector3d centre3 = Eigen::Vector3d::Zero();   // sphere
  std::optional<Vec3> tool;  // chains: end-effector point in the last link frame, m
  std::optional<Partition> partition;                // none: best-conditioned J2 at the start

  int num_constraints() const { return 1; }
};

// Desired path along the constraint curve: path parameter s(t) = offset + amplitude sin(ω t + phase)
// (a distance along the line from `point`, in m, or an angle on the circle, in rad), turned into
// θ_d(t) by inverse kinematics on the elbow branch sign(θ2) = elbow.
struct PathSpec {
  double offset = 0.0, amplitude = 0.0, omega = 0.0, phase = 0.0;
  int elbow = 1;
};

// λ_d(t) is piecewise constant: value[k] from time[k] until time[k+1]; time[0] = 0.
struct LambdaSchedule {
  std::vector<double> time;
  std::vector<VecC> value;
};

// Desired motion in joint space, for any robot: each independent coordinate θ¹_d,j(t) =
// offset_j + amplitude_j sin(ω_j t + phase_j) (j over the partition's θ¹, r = n − m entries), and
// θ²_d(t) solved from Ψ(θ¹_d, θ²_d) = 0 by Newton, continued in t from θ²_d(0), which starts from
// `guess` (n joint angles; its θ² entries are used) or else from start.theta.
struct JointMotionSpec {
  Eigen::VectorXd offset, amplitude, omega, phase;  // r each, rad and rad/s
  std::optional<Vec> guess;
};

// Either `path` (planar2 only) or `joint` (any robot) describes θ_d(t).
struct TaskSpec {
  PathSpec path;
  std::optional<JointMotionSpec> joint;
  LambdaSchedule lambda_d;
};

struct StartSpec {
  std::optional<double> path_parameter;  // start on the constraint at this s (m or rad)
  std::optional<Vec> theta;              // or at these joint angles
  bool desired = false;                  // or at θ_d(0) (task.joint)
  Vec theta_dot;                         // θ̇(0) before it is made consistent with Jθ̇ = 0
  bool project = false;  // put an off-manifold θ(0) onto Ψ = 0 instead of refusing it
};

struct DeadzoneSpec {  // (47), per joint
  std::vector<double> m_r, b_r, m_l, b_l;
};
struct BacklashSpec {  // (51), per joint
  std::vector<double> m, b_r, b_l;
};
struct ActuatorSpec {
  std::optional<DeadzoneSpec> deadzone;
  std::optional<BacklashSpec> backlash;
};

// A lower/upper box given as multiples of a reference vector or as absolute numbers.
struct BoxSpec {
  Eigen::VectorXd lower, upper;
};

// The coordinates of the law's Φ̂1 and regressor Ω1 (control/factory.h): the robot's own
// parameter vector, or its base parameters Φ_b = KΦ1 (robot/base_parameters.h). Auto: full for
// planar2 (its closed-form five-parameter regressor is already minimal), base for serial chains.
enum class Phi1Coordinates { kAuto, kFull, kBase };
// The set Φ̂1 is projected onto: the paper's box (76), or the physically consistent set of a
// serial chain's full parameters (actuator/projection.h), then in all four laws.
enum class Phi1Projection { kBox, kConsistent };

struct ControllerSpec {
  double Lambda = 5.0, kappa = 20.0, alpha = 1.0;
  Eigen::MatrixXd K, K_R;           // n×n, symmetric positive definite
  Eigen::VectorXd gamma_hinf1;      // Section VI: γ1 (f̃), γ2 (Φ̃1), γ3 (d)
  Eigen::VectorXd gamma_hinf2;      // Section VII: γ1 (Φ̃1), γ2 (d)
  Eigen::MatrixXd Gamma1, Gamma2;   // adaptation gains, p×p and (4n or 3n) square
  double e0 = 0.2;                  // tanh width of the smooth inverses (54)
  Eigen::VectorXd phi1_hat0;        // Φ̂1(0), absolute
  BoxSpec phi1_box;                 // Φ1 projection box, absolute
  // The box's relative form when the file gives one (phi1_box_scale, default [0.25, 4], and the
  // margin): the base coordinates form their box from it (control/factory.cpp).
  bool phi1_box_relative = true;
  Eigen::Vector2d phi1_box_scale{0.25, 4.0};
  double phi1_box_margin = 0.0;
  Phi1Coordinates parameters = Phi1Coordinates::kAuto;
  Phi1Projection phi1_projection = Phi1Projection::kBox;
  double consistency_layer = 0.5;   // δ_i = consistency_layer · λ_min(J_i(Φ̂1(0)))
  // Γ1 scaled per parameter: Γ1,jj ← Γ1,jj · max(|Φ̂1,j(0)| / ‖Φ̂1(0)‖∞, Gamma1_floor)²
  bool Gamma1_nominal_scaling = false;
  double Gamma1_floor = 1e-3;
  double slope_hat0 = 1.0;          // m̂(0) for every slope
  double mb_hat0 = 0.0;             // (m b)^(0) for every breakpoint product
  Eigen::VectorXd phi2_hat0;        // Φ̂2(0) given absolutely (4n or 3n); empty: from the above
  Eigen::Vector2d slope_box{0.5, 2.0};
  Eigen::Vector2d mb_r_box{0.0, 5.0}, mb_l_box{-5.0, 0.0};
  // computed-torque baseline: θ̈¹ = θ̈¹_d − kd ė − kp e, τ ∋ −f_d + kf f̃
  double ct_kp = 100.0, ct_kd = 20.0, ct_kf = 0.5;
};

struct NumericsSpec {
  double T = 20.0;            // horizon, s
  double rtol = 1e-8, atol = 1e-10;
  double output_rate = 100.0; // samples per second
  // Time mode of the controller (modes/): continuous | sampled | sensor.
  TimeModeKind mode = TimeModeKind::kContinuous;
  double Ts = 1e-3;                                      // s, sampled-data period
  SampleForce sample_force = SampleForce::kSolved;       // sampled: the force a sample sees
  double sensor_bandwidth = 2.0 * 3.14159265358979323846 * 100.0;  // rad/s, force sensor ω_s
  // The integrator (adams | bdf | dopri5 | verner6); empty: the mode's default
  // (default_integrator in sim/integrator.h).
  std::optional<IntegratorMethod> method;
};

struct Scenario {
  std::string name;    // built-in name or file stem
  std::string source;  // file path, or "builtin:<name>"
  std::string text;    // the exact TOML text (hashed into every output)
  RobotSpec robot;
  ConstraintSpec constraint;
  TaskSpec task;
  StartSpec start;
  ActuatorSpec actuator;
  ControllerSpec controller;
  NumericsSpec numerics;
  DisturbanceSpec disturbance;  // [disturbance]: exogenous channels (exogenous.h); empty: none

  // FNV-1a 64-bit hash of `text`, as 16 hex digits.
  std::string hash() const;
};

}  // namespace hinfcon
