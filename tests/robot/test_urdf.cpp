#define BOOST_TEST_MODULE urdf
// URDF import (urdf_chain.h): a small chain written as URDF gives the same M, C, G and regressor
// torques as its DH description, also when every link frame is rotated (general joint axes,
// rotated inertial frames), with fixed joints merged; anything but a revolute chain is a
// ConfigError naming the culprit.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/robot/serial_chain.h"
#include "hinfcon/robot/urdf_chain.h"

namespace hinfcon {
namespace {

using test::kRoundoff;
using test::matrices_near;
using test::uniform;

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string triple(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// <origin xyz rpy> of a rigid transform; URDF's rpy means R = Rz(yaw) Ry(pitch) Rx(roll).
std::string origin(const Eigen::Isometry3d& T) {
  const Vec3 ypr = T.linear().eulerAngles(2, 1, 0);
  return "<origin xyz=\"" + triple(T.translation()) + "\" rpy=\"" + num(ypr[2]) + " " +
         num(ypr[1]) + " " + num(ypr[0]) + "\"/>";
}

// <inertial> of a body, with the tensor given in a frame rotated by R from the link frame.
std::string inertial(const LinkInertia& l, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d I = R.transpose() * l.inertia * R;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = l.com;
  return "<inertial>" + origin(T) + "<mass value=\"" + num(l.mass) + "\"/><inertia ixx=\"" +
         num(I(0, 0)) + "\" ixy=\"" + num(I(0, 1)) + "\" ixz=\"" + num(I(0, 2)) + "\" iyy=\"" +
         num(I(1, 1)) + "\" iyz=\"" + num(I(1, 2)) + "\" izz=\"" + num(I(2, 2)) + "\"/></inertial>";
}

std::string link(const std::string& name, const std::string& body = "") {
  return "<link name=\"" + name + "\">" + body + "</link>\n";
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const Eigen::Isometry3d& T,
                  const Vec3& axis = Vec3::UnitZ()) {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + origin(T) + "<axis xyz=\"" + triple(axis) +
         "\"/>" +
         (type == "revolute" || type == "prismatic"
              ? "<limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"5\"/>"
              : "") +
         "</joint>\n";
}

std::string robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"small\">\n" + body + "</robot>\n";
}

Eigen::Matrix3d random_rotation() {
  return Eigen::AngleAxisd(uniform(-3, 3),
                           Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).normalized())
      .toRotationMatrix();
}

// A spatial three-joint arm, modified DH (frame i on joint axis i, as in URDF).
DhTable small_arm() {
  DhTable t;
  t.name = "small";
  t.convention = DhConvention::kModified;
  const double dh[3][4] = {{0.0, 0.0, 0.3, 0.1}, {0.2, -1.1, 0.1, -0.4}, {0.6, 0.4, -0.2, 0.7}};
  for (int i = 0; i < 3; ++i) {
    DhRow r;
    r.a = dh[i][0];
    r.alpha = dh[i][1];
    r.d = dh[i][2];
    r.theta_offset = dh[i][3];
    r.link.mass = 3.0 - i;
    r.link.com = Vec3(0.1, -0.02 * i, 0.05);
    Eigen::Matrix3d I;
    I << 0.20, 0.01, -0.02, 0.01, 0.15, 0.03, -0.02, 0.03, 0.12;
    r.link.inertia = (1.0 - 0.3 * i) * I;
    t.rows.push_back(r);
  }
  t.gravity = Vec3(0.0, 0.0, -9.81);
  return t;
}

// ⁱ⁻¹T_i at q = 0 for a modified-DH row: Rot_x(α) Trans_x(a) Trans_z(d) Rot_z(θ0), computed here
// from the definition.
Eigen::Isometry3d dh_origin(const DhRow& r) {
  const double ca = std::cos(r.alpha), sa = std::sin(r.alpha), ct = std::cos(r.theta_offset),
               st = std::sin(r.theta_offset);
  Eigen::Matrix3d Rx, Rz;
  Rx << 1, 0, 0, 0, ca, -sa, 0, sa, ca;
  Rz << ct, -st, 0, st, ct, 0, 0, 0, 1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Rx * Rz;
  T.translation() = Vec3(r.a, -sa * r.d, ca * r.d);
  return T;
}

void expect_same_dynamics(const SerialChain& a, const SerialChain& b) {
  BOOST_TEST(a.dof() == b.dof());
  const int n = a.dof();
  for (int trial = 0; trial < 10; ++trial) {
    Vec q(n), qd(n), x(n), y(n);
    for (int i = 0; i < n; ++i) {
      q[i] = uniform(-3, 3), qd[i] = uniform(-2, 2), x[i] = uniform(-2, 2), y[i] = uniform(-2, 2);
    }
    Mat Ma, Mb, Ca, Cb;
    Vec Ga, Gb;
    a.mass_matrix(q, Ma);
    b.mass_matrix(q, Mb);
    a.coriolis(q, qd, Ca);
    b.coriolis(q, qd, Cb);
    a.gravity(q, Ga);
    b.gravity(q, Gb);
    BOOST_TEST(matrices_near(Ma, Mb, kRoundoff));
    BOOST_TEST(matrices_near(Ca, Cb, kRoundoff));
    BOOST_TEST(matrices_near(Ga, Gb, 10 * kRoundoff));
    Regressor Wa, Wb;
    a.regressor(q, qd, x, y, Wa);
    b.regressor(q, qd, x, y, Wb);
    BOOST_TEST(matrices_near(Wa.transpose() * a.parameters(), Wb.transpose() * b.parameters(),
                             10 * kRoundoff));
    TaskKinematics ka, kb;
    a.kinematics(q, qd, ka);
    b.kinematics(q, qd, kb);
    BOOST_TEST(matrices_near(ka.Jp, kb.Jp, kRoundoff));
    BOOST_TEST(matrices_near(ka.Jp_dot, kb.Jp_dot, kRoundoff));
  }
}

BOOST_AUTO_TEST_CASE(urdf_chain_equals_its_dh_description) {
  DhTable table = small_arm();
  // URDF: a fixed base offset (a translation: gravity unchanged), a fixed spacer with mass between
  // joints 2 and 3, and a fixed tool with mass after joint 3; inertial frames rotated.
  const Eigen::Isometry3d base(Eigen::Translation3d(0.0, 0.0, 0.5));
  const Eigen::Isometry3d spacer =
      Eigen::Translation3d(0.1, 0.2, -0.1) * Eigen::AngleAxisd(0.8, Vec3(1, -1, 2).normalized());
  const Eigen::Isometry3d tool(Eigen::Translation3d(0.05, 0.1, 0.15));
  LinkInertia spacer_body, tool_body;
  spacer_body.mass = 0.4;
  spacer_body.com = Vec3(0.02, 0.0, 0.01);
  spacer_body.inertia = Vec3(0.002, 0.003, 0.004).asDiagonal();
  tool_body.mass = 0.25;
  tool_body.com = Vec3(0.0, 0.01, 0.02);
  tool_body.inertia = Vec3(0.001, 0.001, 0.0015).asDiagonal();

  std::string body = link("world") + link("base");
  body += joint("fix_base", "fixed", "world", "base", base);
  const char* names[3] = {"l1", "l2", "l3"};
  for (int i = 0; i < 3; ++i) {
    body += link(names[i], inertial(table.rows[i].link, random_rotation()));
    const std::string parent = i == 0 ? "base" : (i == 1 ? "l1" : "spacer");
    const Eigen::Isometry3d T =
        i == 2 ? spacer.inverse() * dh_origin(table.rows[i]) : dh_origin(table.rows[i]);
    body +=
        joint("j" + std::to_string(i + 1), i == 1 ? "continuous" : "revolute", parent, names[i], T);
    if (i == 1) {
      body += link("spacer", inertial(spacer_body, random_rotation()));
      body += joint("fix_spacer", "fixed", "l2", "spacer", spacer);
    }
  }
  body += link("tool", inertial(tool_body, random_rotation()));
  body += joint("fix_tool", "fixed", "l3", "tool", tool);
  const std::string xml = robot(body);

  const SerialChainDescription d = load_urdf_string(xml);
  BOOST_TEST(d.name == "small");
  BOOST_TEST(d.joints.size() == 3u);
  BOOST_TEST(d.joints[1].name == "j2");
  BOOST_TEST(matrices_near(d.tool, tool.translation(), kRoundoff));
  const SerialChain from_urdf(d);

  // The DH description with the spacer and the tool merged by hand (parameters add about the
  // link origin, inertial_parameters) and the base offset absent.
  table.rows[1].link =
      link_inertia_from_parameters(inertial_parameters(table.rows[1].link) +
                                   inertial_parameters(transform_inertia(spacer_body, spacer)));
  table.rows[2].link =
      link_inertia_from_parameters(inertial_parameters(table.rows[2].link) +
                                   inertial_parameters(transform_inertia(tool_body, tool)));
  table.tool = tool.translation();
  const auto from_dh = make_serial_chain(table);
  expect_same_dynamics(from_urdf, *from_dh);
  TaskKinematics ku, kd;
  const Vec q = Vec::Constant(3, 0.3), qd = Vec::Constant(3, 0.1);
  from_urdf.kinematics(q, qd, ku);
  from_dh->kinematics(q, qd, kd);
  BOOST_TEST(matrices_near(ku.p, kd.p + base.translation(), kRoundoff));

  // The same file read from disk.
  const std::string path = std::string(HINFCON_BINARY_DIR) + "/test_urdf_small.urdf";
  std::ofstream(path) << xml;
  BOOST_TEST(load_urdf_file(path).joints.size() == 3u);
}

BOOST_AUTO_TEST_CASE(rotated_link_frames_and_general_axes_give_the_same_robot) {
  // Link frame i of robot B is link frame i of robot A turned by a fixed rotation Q_i, so joint i
  // of B has origin Q_{i−1}ᵀ O_i Q_i and axis Q_iᵀ z, and its inertial data and tool point are
  // expressed in the turned frames. Same physics, same joint angles: same M, C, G.
  const DhTable table = small_arm();
  std::string a = link("base"), b = link("base");
  Eigen::Matrix3d Q_prev = Eigen::Matrix3d::Identity();
  std::string parent = "base";
  Eigen::Matrix3d Q = Q_prev;
  for (int i = 0; i < 3; ++i) {
    const std::string name = "l" + std::to_string(i + 1);
    Q = random_rotation();
    const LinkInertia& l = table.rows[i].link;
    LinkInertia lb = l;
    lb.com = Q.transpose() * l.com;
    lb.inertia = Q.transpose() * l.inertia * Q;
    a += link(name, inertial(l, Eigen::Matrix3d::Identity()));
    b += link(name, inertial(lb, random_rotation()));
    const Eigen::Isometry3d O = dh_origin(table.rows[i]);
    Eigen::Isometry3d Ob = Eigen::Isometry3d::Identity();
    Ob.linear() = Q_prev.transpose() * O.linear() * Q;
    Ob.translation() = Q_prev.transpose() * O.translation();
    a += joint("j" + std::to_string(i + 1), "revolute", parent, name, O);
    b += joint("j" + std::to_string(i + 1), "revolute", parent, name, Ob,
               Q.transpose() * Vec3::UnitZ());
    parent = name;
    Q_prev = Q;
  }
  SerialChainDescription da = load_urdf_string(robot(a), "A"), db = load_urdf_string(robot(b), "B");
  da.tool = Vec3(0.1, 0.2, 0.3);
  db.tool = Q.transpose() * da.tool;
  expect_same_dynamics(SerialChain(da), SerialChain(db));
  DhTable with_tool = table;
  with_tool.tool = da.tool;
  expect_same_dynamics(SerialChain(da), *make_serial_chain(with_tool));
}

BOOST_AUTO_TEST_CASE(anything_but_a_revolute_chain_is_a_config_error) {
  LinkInertia good;
  good.mass = 1.0;
  good.inertia = Vec3(0.1, 0.1, 0.1).asDiagonal();
  const Eigen::Isometry3d T(Eigen::Translation3d(0.0, 0.0, 0.2));
  const std::string I = inertial(good, Eigen::Matrix3d::Identity());
  const std::string two_links =
      link("a") + link("b", I) + link("c", I) + joint("j1", "revolute", "a", "b", T);
  auto expect_error = [](const std::string& xml, const std::string& fragment) {
    BOOST_TEST_CONTEXT(fragment) {
      BOOST_CHECK_EXCEPTION(load_urdf_string(xml, "test.urdf"), ConfigError,
                            [&](const ConfigError& e) {
                              BOOST_TEST_MESSAGE(e.what());
                              return std::string(e.what()).find(fragment) != std::string::npos;
                            });
    }
  };
  expect_error(robot(two_links + joint("j2", "prismatic", "b", "c", T)),
               "urdf test.urdf: joint 'j2' is prismatic");
  expect_error(robot(two_links + joint("j2", "floating", "b", "c", T)), "joint 'j2' is floating");
  expect_error(robot(two_links + joint("j2", "revolute", "a", "c", T)),
               "link 'a' has 2 child joints ('j1', 'j2')");
  expect_error(robot(link("a") + link("b", I) + link("c") + joint("j1", "revolute", "a", "b", T) +
                     joint("j2", "revolute", "b", "c", T)),
               "link 'c' (turned by joint 'j2') has no <inertial>");
  // Issue 20: a massless or physically inconsistent <inertial> was refused here; published tables
  // hold such bodies, so it is a warning of the chain naming the URDF link (a link fixed to a
  // moving one: of the description, as the chain only sees the merged body). A negative mass
  // stays an error.
  auto expect_warning = [](const std::string& xml, const std::string& fragment) {
    BOOST_TEST_CONTEXT(fragment) {
      const SerialChainDescription d = load_urdf_string(xml, "test.urdf");
      const SerialChain chain(d);
      const std::vector<std::string>& w = chain.warnings();
      for (const std::string& line : w) BOOST_TEST_MESSAGE(line);
      BOOST_TEST(std::count_if(w.begin(), w.end(), [&](const std::string& line) {
                   return line.find(fragment) != std::string::npos;
                 }) == 1);
    }
  };
  LinkInertia bad = good;
  bad.inertia(2, 2) = -0.05;
  expect_warning(robot(two_links + link("d", inertial(bad, Eigen::Matrix3d::Identity())) +
                       joint("j2", "revolute", "b", "c", T) + joint("j3", "revolute", "c", "d", T)),
                 "joint 3 (j3) link 'd': inertia about the centre of mass is not positive definite");
  bad.inertia = Vec3(0.1, 0.1, 0.25).asDiagonal();
  expect_warning(robot(two_links + link("d", inertial(bad, random_rotation())) +
                       joint("j2", "revolute", "b", "c", T) + joint("j3", "revolute", "c", "d", T)),
                 "link 'd': principal moments 0.1, 0.1, 0.25 kg m^2 break the triangle inequality");
  expect_warning(robot(two_links + link("d", inertial(bad, random_rotation())) +
                       joint("j2", "revolute", "b", "c", T) + joint("j3", "fixed", "c", "d", T)),
                 "urdf test.urdf: link 'd' (fixed to link 'c'): principal moments 0.1, 0.1, 0.25");
  bad = good;
  bad.mass = 0.0;
  expect_warning(robot(two_links + link("d", inertial(bad, Eigen::Matrix3d::Identity())) +
                       joint("j2", "revolute", "b", "c", T) + joint("j3", "revolute", "c", "d", T)),
                 "link 'd': massless link (mass 0 kg)");
  bad.mass = -1.0;
  expect_error(robot(two_links + link("d", inertial(bad, Eigen::Matrix3d::Identity())) +
                     joint("j2", "revolute", "b", "c", T) + joint("j3", "revolute", "c", "d", T)),
               "link 'd': mass must not be negative");
  expect_error(robot(two_links + joint("j2", "revolute", "b", "c", T, Vec3::Zero())),
               "joint 'j2' has a zero <axis>");
  // Issue 18: urdfdom reads "nan" as 0 kg; the number is refused with its line instead.
  const std::string with_nan = robot(two_links + joint("j2", "revolute", "b", "c", T));
  std::string nan_mass = with_nan;
  const size_t at = nan_mass.find("<mass value=\"") + 13;
  nan_mass.replace(at, nan_mass.find('"', at) - at, "nan");
  const long line = 1 + std::count(nan_mass.begin(), nan_mass.begin() + at, '\n');
  expect_error(nan_mass, "urdf test.urdf:" + std::to_string(line) +
                             ": <mass value>: expected finite numbers, got 'nan'");
  bad = good;
  bad.mass = 2e6;
  expect_error(robot(two_links + link("d", inertial(bad, Eigen::Matrix3d::Identity())) +
                     joint("j2", "revolute", "b", "c", T) + joint("j3", "revolute", "c", "d", T)),
               "link 'd': mass must be in (0, 1e+06] kg, got 2e+06");
  expect_error(robot(link("a") + link("b", I) + joint("j1", "fixed", "a", "b", T)),
               "the chain has no revolute joint");
  expect_error("<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"></robot>",
               "urdf test.urdf: not a valid URDF document");
  BOOST_CHECK_EXCEPTION(
      load_urdf_file("/nonexistent/arm.urdf"), ConfigError, [](const ConfigError& e) {
        return std::string(e.what()) == "urdf /nonexistent/arm.urdf: cannot open the file";
      });
  // A valid two-joint chain for contrast.
  BOOST_CHECK_NO_THROW(SerialChain(load_urdf_string(
      robot(two_links + joint("j2", "revolute", "b", "c", T, Vec3(0.0, 2.0, 0.0))))));
}

}  // namespace
}  // namespace hinfcon
