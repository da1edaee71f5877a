#define BOOST_TEST_MODULE kdl_crosscheck
// M, G and C θ̇ of 3- and 6-joint chains against an implementation we did not write: Orocos KDL
// (ChainDynParam, ChainFkSolverPos_recursive, ChainJntToJacSolver), with the KDL chain built from
// the DH numbers by KDL's own Frame::DH / Frame::DH_Craig1989.
#include <boost/test/unit_test.hpp>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/robot/serial_chain.h"

namespace hinfcon {
namespace {

using test::matrices_near;
using test::uniform;

// The agreement level for two independent double-precision implementations.
constexpr double kCrossTol = 1e-10;

KDL::Vector kdl_vector(const Vec3& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::RigidBodyInertia kdl_inertia(const LinkInertia& l) {
  const Eigen::Matrix3d& I = l.inertia;
  return KDL::RigidBodyInertia(
      l.mass, kdl_vector(l.com),
      KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

// A KDL segment's pose is joint.pose(q) · joint.pose(0)⁻¹ · f_tip (KDL keeps f_tip relative to the
// joint's zero pose, offset included); its inertia is given in its tip frame. So
//   standard: Rot_z(q + θ0) Trans_z(d) Trans_x(a) Rot_x(α) is f_tip = DH(a, α, d, θ0),
//   modified: [DH_Craig1989(a, α, 0, 0)] (fixed), then Rot_z(q + θ0) Trans_z(d) is
//             f_tip = Rot_z(θ0) Trans_z(d).
KDL::Chain kdl_chain(const DhTable& t) {
  KDL::Chain chain;
  for (const DhRow& r : t.rows) {
    const KDL::Joint joint(KDL::Joint::RotZ, 1.0, r.theta_offset);
    if (t.convention == DhConvention::kStandard) {
      chain.addSegment(KDL::Segment(joint, KDL::Frame::DH(r.a, r.alpha, r.d, r.theta_offset),
                                    kdl_inertia(r.link)));
    } else {
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed),
                                    KDL::Frame::DH_Craig1989(r.a, r.alpha, 0.0, 0.0)));
      chain.addSegment(KDL::Segment(
          joint, KDL::Frame(KDL::Rotation::RotZ(r.theta_offset), KDL::Vector(0.0, 0.0, r.d)),
          kdl_inertia(r.link)));
    }
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), KDL::Frame(kdl_vector(t.tool))));
  return chain;
}

DhTable spatial3(DhConvention convention) {
  DhTable t;
  t.name = "spatial3";
  t.convention = convention;
  const double dh[3][4] = {{0.1, 1.2, 0.3, 0.2}, {0.7, -0.4, 0.1, -0.5}, {0.5, 0.9, -0.2, 0.3}};
  for (int i = 0; i < 3; ++i) {
    DhRow r;
    r.a = dh[i][0];
    r.alpha = dh[i][1];
    r.d = dh[i][2];
    r.theta_offset = dh[i][3];
    r.link.mass = 2.0 - 0.5 * i;
    r.link.com = Vec3(0.1 * (i + 1), -0.05, 0.02 * i);
    Eigen::Matrix3d I;
    I << 0.30, 0.02, -0.01, 0.02, 0.25, 0.03, -0.01, 0.03, 0.20;
    r.link.inertia = (1.0 - 0.2 * i) * I;
    t.rows.push_back(r);
  }
  t.gravity = Vec3(0.5, -1.0, -9.81);
  t.tool = Vec3(0.05, 0.1, 0.15);
  return t;
}

void crosscheck(const DhTable& table) {
  const auto arm = make_serial_chain(table);
  const KDL::Chain chain = kdl_chain(table);
  const int n = arm->dof();
  BOOST_TEST(static_cast<int>(chain.getNrOfJoints()) == n);
  KDL::ChainDynParam dyn(chain, kdl_vector(table.gravity));
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  for (int trial = 0; trial < 20; ++trial) {
    KDL::JntArray q(n), qd(n), G(n), Cqd(n);
    Vec qv(n), qdv(n);
    for (int i = 0; i < n; ++i) {
      q(i) = qv[i] = uniform(-3.1, 3.1);
      qd(i) = qdv[i] = uniform(-2, 2);
    }
    KDL::JntSpaceInertiaMatrix M(n);
    BOOST_REQUIRE(dyn.JntToMass(q, M) >= 0);
    BOOST_REQUIRE(dyn.JntToGravity(q, G) >= 0);
    BOOST_REQUIRE(dyn.JntToCoriolis(q, qd, Cqd) >= 0);
    Mat Mh, Ch;
    Vec Gh;
    arm->mass_matrix(qv, Mh);
    arm->gravity(qv, Gh);
    arm->coriolis(qv, qdv, Ch);
    BOOST_TEST(matrices_near(Mh, M.data, kCrossTol));
    BOOST_TEST(matrices_near(Gh, G.data, kCrossTol));
    BOOST_TEST(matrices_near(Ch * qdv, Cqd.data, kCrossTol));

    KDL::Frame tip;
    KDL::Jacobian J(n);
    BOOST_REQUIRE(fk.JntToCart(q, tip) >= 0);
    BOOST_REQUIRE(jac.JntToJac(q, J) >= 0);
    TaskKinematics k;
    arm->kinematics(qv, qdv, k);
    const Eigen::Vector3d p(tip.p.x(), tip.p.y(), tip.p.z());
    BOOST_TEST(matrices_near(k.p, p, kCrossTol));
    BOOST_TEST(matrices_near(k.Jp, J.data.topRows(3), kCrossTol));
  }
}

BOOST_AUTO_TEST_CASE(three_joint_chains_agree_with_kdl) {
  crosscheck(spatial3(DhConvention::kStandard));
  crosscheck(spatial3(DhConvention::kModified));
}

BOOST_AUTO_TEST_CASE(planar3_agrees_with_kdl) {
  DhTable t = builtin_robot_table("planar3");
  t.gravity = Vec3(0.0, -9.81, 0.0);  // in the plane, so that G is not zero
  t.tool = Vec3::Zero();
  // planar3's task space is 2-D (p_z = 0); its chain lies in the plane z = 0 anyway.
  crosscheck(t);
}

BOOST_AUTO_TEST_CASE(puma560_agrees_with_kdl) {
  DhTable t = builtin_robot_table("puma560");
  crosscheck(t);
  t.tool = Vec3(0.02, -0.01, 0.1);
  crosscheck(t);
}

}  // namespace
}  // namespace hinfcon
