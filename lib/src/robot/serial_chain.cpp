#include "hinfcon/robot/serial_chain.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "hinfcon/common/error.h"
#include "hinfcon/common/limits.h"
#include "hinfcon/robot/maths_visitor.h"

namespace hinfcon {

namespace {

using Jet1 = ceres::Jet<double, 1>;

template <class... Args>
std::string fmt(const char* format, Args... args) {
  char buf[240];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

// (cᵀc 𝟙 − c cᵀ): the parallel-axis term per unit mass.
Eigen::Matrix3d parallel_axis(const Vec3& c) {
  return c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
}

void check_rotation(const Eigen::Isometry3d& T, const std::string& where) {
  const Eigen::Matrix3d R = T.linear();
  if (!T.matrix().allFinite() ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      R.determinant() < 0.0)
    throw ConfigError(where + ": the rotation is not a proper orthonormal matrix");
}

// "serial chain <name>: joint i (<joint name>) link ['<link name>']", naming a link in messages.
std::string link_where(const SerialChainDescription& d, int i) {
  const RevoluteJoint& j = d.joints[i];
  return "serial chain " + d.name + ": joint " + std::to_string(i + 1) + " (" + j.name + ") link" +
         (j.link_name.empty() ? "" : " '" + j.link_name + "'");
}

ChainModel<double> build_model(const SerialChainDescription& d) {
  const std::string chain = "serial chain " + d.name;
  const int n = static_cast<int>(d.joints.size());
  if (n < 2 || n > kMaxDof)
    throw ConfigError(chain + ": expected 2 to " + std::to_string(kMaxDof) + " joints, got " +
                      std::to_string(n));
  if (!d.gravity.allFinite()) throw ConfigError(chain + ": gravity must be finite");
  if (!d.tool.allFinite()) throw ConfigError(chain + ": tool point must be finite");
  ChainModel<double> m;
  m.n = n;
  m.gravity = d.gravity;
  m.tool = d.tool;
  for (int i = 0; i < n; ++i) {
    const RevoluteJoint& j = d.joints[i];
    const std::string where = chain + ": joint " + std::to_string(i + 1) + " (" + j.name + ")";
    check_rotation(j.before, where + " placement before the rotation");
    check_rotation(j.after, where + " placement after the rotation");
    const double len = j.axis.norm();
    if (!std::isfinite(len) || !(len > 1e-12))
      throw ConfigError(where + ": the joint axis must be a non-zero vector");
    check_link_inertia(j.link, link_where(d, i));  // the warnings: SerialChain's constructor
    const Vec3 k = j.axis / len;
    const Eigen::Matrix3d K = spatial::skew<double>(k), K2 = K * K;
    const Eigen::Matrix3d RP = j.before.linear(), RQ = j.after.linear();
    const Vec3 pP = j.before.translation(), pQ = j.after.translation();
    m.R0[i] = RP * RQ;
    m.R1[i] = RP * K * RQ;
    m.R2[i] = RP * K2 * RQ;
    m.p0[i] = pP + RP * pQ;
    m.p1[i] = RP * K * pQ;
    m.p2[i] = RP * K2 * pQ;
    m.S[i] << RQ.transpose() * k, -RQ.transpose() * pQ.cross(k);
    m.axis_point[i] = -RQ.transpose() * pQ;
    m.inertia[i] = spatial::RigidBodyInertia<double>::from_parameters(inertial_parameters(j.link));
  }
  return m;
}

// 2 when every joint axis is parallel to the base z axis (then so it stays for every θ).
int task_dim_of(const ChainModel<double>& m) {
  PoseArray<double> X;
  const Vec zero = Vec::Zero(m.n);
  chain_joint_poses(m, zero.data(), X);
  spatial::Pose<double> P = X[0];
  for (int i = 0; i < m.n; ++i) {
    if (i > 0) P = spatial::compose(P, X[i]);
    const Vec3 z = P.R * m.S[i].head<3>();
    if (std::abs(z.x()) > 1e-12 || std::abs(z.y()) > 1e-12) return 3;
  }
  return 2;
}

ParamVec parameters_of(const ChainModel<double>& m) {
  ParamVec phi(10 * m.n);
  for (int i = 0; i < m.n; ++i) phi.segment<10>(10 * i) = m.inertia[i].parameters();
  return phi;
}

std::vector<std::string> names_of(int n) {
  static const char* kNames[10] = {"m",   "mcx", "mcy", "mcz", "Ixx",
                                   "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i)
    for (const char* s : kNames) names.push_back(s + std::to_string(i + 1));
  return names;
}

}  // namespace

Eigen::Matrix<double, 10, 1> inertial_parameters(const LinkInertia& link) {
  const Eigen::Matrix3d I = link.inertia + link.mass * parallel_axis(link.com);
  const Vec3 h = link.mass * link.com;
  Eigen::Matrix<double, 10, 1> phi;
  phi << link.mass, h, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return phi;
}

LinkInertia link_inertia_from_parameters(const Eigen::Matrix<double, 10, 1>& phi) {
  const bool massless = phi[0] == 0.0 && phi.segment<3>(1) == Vec3::Zero();
  if (!(phi[0] > 0.0) && !massless)
    throw ConfigError(fmt("link inertia: mass must be positive (or 0 with m c = 0), got %.17g kg "
                          "and m c = (%g, %g, %g) kg m",
                          phi[0], phi[1], phi[2], phi[3]));
  LinkInertia link;
  link.mass = phi[0];
  link.com = massless ? Vec3::Zero() : Vec3(phi.segment<3>(1) / phi[0]);
  Eigen::Matrix3d I;
  I << phi[4], phi[5], phi[6], phi[5], phi[7], phi[8], phi[6], phi[8], phi[9];
  link.inertia = I - link.mass * parallel_axis(link.com);
  return link;
}

LinkInertia transform_inertia(const LinkInertia& link, const Eigen::Isometry3d& a_T_b) {
  const Eigen::Matrix3d R = a_T_b.linear();
  LinkInertia out;
  out.mass = link.mass;
  out.com = a_T_b * link.com;
  out.inertia = R * link.inertia * R.transpose();
  return out;
}

std::vector<std::string> check_link_inertia(const LinkInertia& link, const std::string& where) {
  if (!std::isfinite(link.mass) || !link.com.allFinite() || !link.inertia.allFinite())
    throw ConfigError(where + ": mass, centre of mass and inertia must be finite");
  if (link.mass < 0.0)
    throw ConfigError(where + fmt(": mass must not be negative, got %g kg", link.mass));
  if (link.mass > 0.0 && !range_problem(limits::kLinkMass, link.mass).empty())
    throw ConfigError(where + ": mass " + range_problem(limits::kLinkMass, link.mass));
  const Eigen::Matrix3d& I = link.inertia;
  const double scale = I.cwiseAbs().maxCoeff();
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    throw ConfigError(where + fmt(": inertia tensor is not symmetric (Ixy %g vs Iyx %g kg m^2)",
                                  I(0, 1), I(1, 0)));
  std::vector<std::string> warnings;
  const auto warn = [&](const std::string& what) { warnings.push_back(where + ": " + what); };
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (I + I.transpose()),
                                                           Eigen::EigenvaluesOnly);
  const Vec3 l = eig.eigenvalues();  // ascending
  if (link.mass == 0.0) {
    warn("massless link (mass 0 kg)");
    if (scale > 0.0)
      warn(fmt("massless link with a non-zero inertia (principal moments %g, %g, %g kg m^2 about "
               "the frame origin)",
               l[0], l[1], l[2]));
    if (link.com != Vec3::Zero())
      warn(fmt("centre of mass (%g, %g, %g) m of a massless link (it has no effect: m c = 0)",
               link.com.x(), link.com.y(), link.com.z()));
  }
  if (!(l[0] > 0.0))
    warn(fmt("inertia about the centre of mass is not positive definite (principal moments %g, "
             "%g, %g kg m^2)",
             l[0], l[1], l[2]));
  if (l[0] + l[1] < l[2] * (1.0 - 1e-9))
    warn(fmt("principal moments %g, %g, %g kg m^2 break the triangle inequality (%g + %g < %g)",
             l[0], l[1], l[2], l[0], l[1], l[2]));
  return warnings;
}

SerialChainDescription describe_dh(const DhTable& table) {
  SerialChainDescription d;
  d.name = table.name;
  d.gravity = table.gravity;
  d.tool = table.tool;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const DhRow& r = table.rows[i];
    RevoluteJoint j;
    j.name = "joint" + std::to_string(i + 1);
    j.axis = Vec3::UnitZ();
    j.link = r.link;
    const Eigen::AngleAxisd offset(r.theta_offset, Vec3::UnitZ());
    if (table.convention == DhConvention::kStandard) {
      // Rot_z(θ0) · Rot_z(q) · [Trans_z(d) Trans_x(a) Rot_x(α)]
      j.before = Eigen::Isometry3d(offset);
      j.after = Eigen::Translation3d(r.a, 0.0, r.d) * Eigen::AngleAxisd(r.alpha, Vec3::UnitX());
    } else {
      // [Rot_x(α) Trans_x(a) Trans_z(d) Rot_z(θ0)] · Rot_z(q), as Rot_z commutes with Trans_z.
      j.before =
          Eigen::AngleAxisd(r.alpha, Vec3::UnitX()) * Eigen::Translation3d(r.a, 0.0, r.d) * offset;
      j.after = Eigen::Isometry3d::Identity();
    }
    d.joints.push_back(j);
  }
  return d;
}

SerialChain::SerialChain(SerialChainDescription description)
    : SerialChain(description, build_model(description)) {}

SerialChain::SerialChain(SerialChainDescription description, const ChainModel<double>& model)
    : RobotModel(model.n, task_dim_of(model), parameters_of(model), names_of(model.n)),
      description_(std::move(description)),
      model_(model),
      model_dual_(model.cast<Jet1>()) {
  for (const std::string& w : description_.warnings) add_warning(w);
  for (int i = 0; i < dof(); ++i)
    for (std::string& w : check_link_inertia(description_.joints[i].link, link_where(description_, i)))
      add_warning(std::move(w));
}

void SerialChain::DoMassMatrix(const Vec& q, Mat& M) const {
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  chain_mass_matrix(model_, X, M);
}

void SerialChain::DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const {
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  chain_coriolis(model_, X, qd.data(), C);
}

void SerialChain::DoGravity(const Vec& q, Vec& G) const {
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  chain_gravity(model_, X, G.data());
}

void SerialChain::DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                              Regressor& Omega1) const {
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  chain_regressor(model_, X, qd.data(), a.data(), b.data(), Omega1);
}

void SerialChain::DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const {
  const int n = dof();
  Jet1 qe[kMaxDof];
  for (int i = 0; i < n; ++i) {
    qe[i] = Jet1(q[i]);
    qe[i].v[0] = qd[i];
  }
  PoseArray<Jet1> X;
  chain_joint_poses(model_dual_, qe, X);
  spatial::V3<Jet1> p;
  JacobianP<Jet1> Jp(3, n);
  chain_tool_kinematics(model_dual_, X, p, Jp);
  for (int r = 0; r < 3; ++r) {
    out.p[r] = p[r].a;
    for (int c = 0; c < n; ++c) {
      out.Jp(r, c) = Jp(r, c).a;
      out.Jp_dot(r, c) = Jp(r, c).v[0];
    }
  }
  if (task_dim() == 2) {
    out.p[2] = 0.0;
    out.Jp.row(2).setZero();
    out.Jp_dot.row(2).setZero();
  }
}

void SerialChain::slotine_li_torque(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                                    Vec& tau) const {
  check_size("slotine_li_torque: joint vector", dof(), q.size());
  check_size("slotine_li_torque: joint velocity", dof(), qd.size());
  check_size("slotine_li_torque: a", dof(), a.size());
  check_size("slotine_li_torque: b", dof(), b.size());
  tau.resize(dof());
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  chain_slotine_li(model_, X, qd.data(), a.data(), b.data(), true, tau.data());
}

void SerialChain::coriolis_product(const Vec& q, const Vec& qd, const Vec& b, Vec& Cb) const {
  check_size("coriolis_product: joint vector", dof(), q.size());
  check_size("coriolis_product: joint velocity", dof(), qd.size());
  check_size("coriolis_product: b", dof(), b.size());
  Cb.resize(dof());
  const Vec zero = Vec::Zero(dof());
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  chain_slotine_li(model_, X, qd.data(), zero.data(), b.data(), false, Cb.data());
}

Eigen::Isometry3d SerialChain::link_pose(const Vec& q, int link) const {
  check_size("link_pose: joint vector", dof(), q.size());
  if (link < 0 || link >= dof())
    throw ConfigError("link_pose: link index must be in [0, " + std::to_string(dof() - 1) +
                      "], got " + std::to_string(link));
  PoseArray<double> X;
  chain_joint_poses(model_, q.data(), X);
  const spatial::Pose<double> P = chain_link_pose(model_, X, link);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = P.R;
  T.translation() = P.p;
  return T;
}

void SerialChain::DoAccept(RobotMathsVisitor& visitor) const {
  visitor.visit(model_, parameters());
}

std::shared_ptr<SerialChain> make_serial_chain(const DhTable& table) {
  return std::make_shared<SerialChain>(describe_dh(table));
}

}  // namespace hinfcon
