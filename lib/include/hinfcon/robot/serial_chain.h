#pragma once
// A serial chain of revolute joints as a RobotModel: any arm described by a Denavit–Hartenberg
// table (standard or modified), by a URDF file (urdf_chain.h) or by general joint placements.
//
// Parameters Φ1 (p = 10n), link by link, in link i's own frame (the DH frame i, or the URDF child
// link frame) and about its origin:
//   Φ1_i = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz],
//   I = I_c + m (cᵀc 𝟙 − c cᵀ)  (parallel-axis theorem; I_xy is the tensor entry, −∫xy dm),
// with c the centre of mass and I_c the inertia tensor about it. M, C, G and the regressor Ω1 of
// (8) come from the templated recursions of chain_dynamics.h; no evaluation allocates.
#include <ceres/jet.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/robot/chain_dynamics.h"
#include "hinfcon/robot/robot_model.h"

namespace hinfcon {

// Mass, centre of mass and inertia tensor about the centre of mass, in the link frame.
struct LinkInertia {
  double mass = 0.0;                                  // kg
  Vec3 com = Vec3::Zero();                            // m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m², axes of the link frame
};

// The ten parameters [m, m c, I about the frame origin] of the file comment.
Eigen::Matrix<double, 10, 1> inertial_parameters(const LinkInertia& link);
// The inverse of inertial_parameters. A mass of 0 gives a massless body (centre of mass 0) when
// the first moment m c is 0 too; a negative mass, or m = 0 with m c != 0, is a ConfigError.
LinkInertia link_inertia_from_parameters(const Eigen::Matrix<double, 10, 1>& phi);
// The same body described in frame a instead of its own frame b, a_T_b being the pose of b in a.
LinkInertia transform_inertia(const LinkInertia& link, const Eigen::Isometry3d& a_T_b);

// Checks one body. Throws ConfigError naming `where` for what no table can mean: a value that is
// not finite, a negative mass, a mass beyond limits::kLinkMass, an inertia tensor that is not
// symmetric. Returns one warning per physical inconsistency, each "<where>: <what is violated>":
//   - a massless link (m = 0);
//   - a massless link with a non-zero inertia, or with a centre of mass (it has no effect: m c = 0);
//   - an inertia about the centre of mass that is not positive definite (a principal moment <= 0);
//   - principal moments that break the triangle inequality λ_a + λ_b ≥ λ_c.
// Published tables hold such bodies and the robotics toolboxes load them as printed (the PUMA 560
// of Corke & Armstrong-Hélouvry, lib/robots/puma560.toml: link 1 is massless with I_yy = 0.35 kg m²,
// link 3's moments break the triangle inequality, 0.0125 + 0.066 < 0.086 kg m²): what must hold is
// that M(θ) is positive definite where it is used (check_mass_matrix, robot_model.h).
std::vector<std::string> check_link_inertia(const LinkInertia& link, const std::string& where);

// Revolute joint i and the link it turns: link frame i sits at before · Rot(axis, θ_i) · after in
// frame i−1 (the base frame for i = 0).
struct RevoluteJoint {
  std::string name;
  std::string link_name;  // for messages (a URDF link's name); empty: the link is named by index
  Eigen::Isometry3d before = Eigen::Isometry3d::Identity();
  Vec3 axis = Vec3::UnitZ();  // direction in the joint frame, any non-zero length
  Eigen::Isometry3d after = Eigen::Isometry3d::Identity();
  LinkInertia link;
};

struct SerialChainDescription {
  std::string name;
  std::vector<RevoluteJoint> joints;
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  // gravitational acceleration in the base frame, m/s²
  Vec3 tool = Vec3::Zero();              // end-effector point in the last link frame, m
  // Warnings of the reader about bodies the chain no longer sees one by one (a URDF link merged
  // into the moving link before it); SerialChain::warnings() lists them first.
  std::vector<std::string> warnings;
};

// Standard DH (Denavit & Hartenberg 1955, as in Spong–Hutchinson–Vidyasagar and Corke's
// SerialLink): frame i is at the far end of link i and
//   ⁱ⁻¹T_i = Rot_z(θ_i + θ0_i) Trans_z(d_i) Trans_x(a_i) Rot_x(α_i).
// Modified DH (Craig 1986): frame i sits on joint axis i and the row of joint i holds a_{i−1},
// α_{i−1}:
//   ⁱ⁻¹T_i = Rot_x(α_{i−1}) Trans_x(a_{i−1}) Rot_z(θ_i + θ0_i) Trans_z(d_i).
enum class DhConvention { kStandard, kModified };

struct DhRow {
  double a = 0.0;             // m (a_{i−1} for the modified convention)
  double alpha = 0.0;         // rad (α_{i−1} for the modified convention)
  double d = 0.0;             // m
  double theta_offset = 0.0;  // rad: the joint angle θ_i is q_i + theta_offset
  LinkInertia link;           // in DH frame i
};

// A plain DH table, the form a scenario file holds.
struct DhTable {
  std::string name;
  DhConvention convention = DhConvention::kStandard;
  std::vector<DhRow> rows;
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
  Vec3 tool = Vec3::Zero();
};

SerialChainDescription describe_dh(const DhTable& table);

class SerialChain final : public RobotModel {
 public:
  // Checks every joint and link (ConfigError naming the joint); 2 to kMaxDof joints. A physically
  // inconsistent or massless link is accepted with a warning (check_link_inertia; warnings()). The
  // task space is planar (task_dim 2, p = [x, y, 0]) when every joint axis is parallel to the base
  // z axis.
  explicit SerialChain(SerialChainDescription description);

  std::string name() const override { return description_.name; }
  const SerialChainDescription& description() const { return description_; }
  const ChainModel<double>& model() const { return model_; }

  // τ = M(θ) a + C(θ, θ̇) b + G(θ) by one Newton–Euler pass, without forming M or C.
  // @note See Eq. (8).
  void slotine_li_torque(const Vec& q, const Vec& qd, const Vec& a, const Vec& b, Vec& tau) const;
  // C(θ, θ̇) b by one Newton–Euler pass.
  void coriolis_product(const Vec& q, const Vec& qd, const Vec& b, Vec& Cb) const;
  // Pose of link frame `link` (0-based) in the base frame.
  Eigen::Isometry3d link_pose(const Vec& q, int link) const;

 protected:
  void DoMassMatrix(const Vec& q, Mat& M) const override;
  void DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const override;
  void DoGravity(const Vec& q, Vec& G) const override;
  void DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                   Regressor& Omega1) const override;
  // p, Jp from chain_tool_kinematics; J̇p as the dual part of Jp evaluated at θ + ε θ̇.
  void DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const override;
  void DoAccept(RobotMathsVisitor& visitor) const override;

 private:
  SerialChain(SerialChainDescription description, const ChainModel<double>& model);

  SerialChainDescription description_;
  ChainModel<double> model_;
  ChainModel<ceres::Jet<double, 1>> model_dual_;
};

// make_serial_chain(t) = SerialChain(describe_dh(t)).
std::shared_ptr<SerialChain> make_serial_chain(const DhTable& table);

}  // namespace hinfcon
