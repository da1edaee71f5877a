#define BOOST_TEST_MODULE scenario_chain
// Scenarios with serial-chain robots (robot.type builtin, dh, urdf), spatial constraints, the
// joint form of the desired motion, and a short closed-loop run of planar3-wall.
#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "common/scenarios.h"
#include "common/test_utils.h"
#include "hinfcon/actuator/projection.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
using hinfcon::test::matrices_near;

namespace {

// Both models are exact closed forms evaluated in double precision on O(1) numbers.
constexpr double kModelTol = 1e-12;
// Newton in solve_dependent stops at |Ψ| ≤ 1e-13 m; J θ̇_d = 0 is then exact to round-off.
constexpr double kOnManifold = 1e-12;
// The closed loop keeps Ψ = 0 by solving θ² at every evaluation (coordinate partitioning).
constexpr double kLoopPsi = 1e-9;

// The planar2 reference arm with gravity in the plane (so G is not zero), in three forms: the
// analytic type, a standard DH table (frame i at the far end of link i, so the centre of mass is
// at lc − l on x_i; the out-of-plane moments Ixx = 1e-4, Iyy = I make each link a valid thin bar
// and do not enter the planar dynamics), and a URDF file (frames on the joint axes).
const std::string kTail = R"(
[constraint]
type = "line"
point = [1.2, 0.0]
normal = [1.0, 0.0]
theta1 = [1]

[task]
joint = { offset = [0.3], amplitude = [0.2], omega = [2.0], guess = [0.0, 1.6] }
lambda_d = [[0.0, -5.0]]

[start]
desired = true

[controller]
K = 20.0
K_R = 20.0
gamma_hinf1 = [1.5, 2.0, 1.0]
gamma_hinf2 = [2.0, 1.0]
Gamma1 = 2.0
Gamma2 = 1.0
phi1_box_margin = 0.5
)";

const std::string kPlanar2 = R"([robot]
type = "planar2"
l = [1.0, 0.8]
lc = [0.45, 0.3]
m = [1.3, 0.7]
I = [0.11, 0.05]
gravity = [2.0, -9.81]
)";

const std::string kDhTwin = R"([robot]
type = "dh"
convention = "standard"
gravity = [2.0, -9.81, 0.0]
[[robot.links]]
a = 1.0
alpha = 0.0
d = 0.0
mass = 1.3
com = [-0.55, 0.0, 0.0]
inertia = [1e-4, 0.0, 0.0, 0.11, 0.0, 0.11]
[[robot.links]]
a = 0.8
alpha = 0.0
d = 0.0
mass = 0.7
com = [-0.5, 0.0, 0.0]
inertia = [1e-4, 0.0, 0.0, 0.05, 0.0, 0.05]
)";

// The same arm in URDF: link i's frame on joint axis i, the tip a fixed link 0.8 m along x2.
const std::string kUrdf = R"(<?xml version="1.0"?>
<robot name="twin">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0.45 0 0"/><mass value="1.3"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.11" iyz="0" izz="0.11"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.3 0 0"/><mass value="0.7"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="1.0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="0.8 0 0"/></joint>
</robot>
)";

Scenario parse(const std::string& text, const std::string& source = "chain.toml") {
  return parse_scenario(text, source, "chain");
}

// A folder of its own under the temporary directory for the URDF cases.
std::filesystem::path scratch() {
  const auto dir = std::filesystem::temp_directory_path() / "hinfcon_test_scenario_chain";
  std::filesystem::create_directories(dir);
  return dir;
}

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

// Loads a scenario whose robot is the URDF text `urdf`, written next to the scenario file.
Scenario load_urdf_scenario(const std::string& urdf, const std::string& stem,
                            const std::string& tail = kTail) {
  const auto dir = scratch();
  write(dir / (stem + ".urdf"), urdf);
  write(dir / (stem + ".toml"),
        "[robot]\ntype = \"urdf\"\nfile = \"" + stem + ".urdf\"\ngravity = [2.0, -9.81, 0.0]\n" +
            tail);
  return load_scenario((dir / (stem + ".toml")).string());
}

// Expects loading the URDF scenario `stem` (robot text `urdf`) to fail with a message at the
// scenario's robot.file line (3) that contains `fragment`.
void expect_urdf_error(const std::string& urdf, const std::string& stem,
                       const std::string& fragment) {
  try {
    load_urdf_scenario(urdf, stem);
    BOOST_ERROR("no ConfigError for the URDF scenario " + stem);
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    BOOST_TEST_CONTEXT(msg) {
      BOOST_TEST(msg.find(stem + ".toml:3: robot.file: ") != std::string::npos);
      BOOST_TEST(msg.find(fragment) != std::string::npos);
    }
  }
}

Vec random_vec(int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = hinfcon::test::uniform(lo, hi);
  return v;
}

// The one-line "<source>:<line>: <field>: ..." error containing `fragment`.
void expect_error(const std::string& text, int line, const std::string& field,
                  const std::string& fragment, const std::string& source = "chain.toml") {
  try {
    parse(text, source);
    BOOST_ERROR("no ConfigError for " + field);
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    BOOST_TEST_CONTEXT("message: " << msg) {
      BOOST_TEST(msg.rfind(source + ":" + std::to_string(line) + ": " + field + ": ", 0) == 0u);
      BOOST_TEST(msg.find(fragment) != std::string::npos);
      BOOST_TEST(msg.find('\n') == std::string::npos);
    }
  }
}

// kDhTwin + kTail with `old` replaced by `now`.
std::string dh_with(const std::string& old, const std::string& now) {
  std::string text = kDhTwin + kTail;
  const size_t at = text.find(old);
  BOOST_REQUIRE(at != std::string::npos);
  return text.replace(at, old.size(), now);
}

// 1-based line of the first occurrence of `what` in `text`.
int line_of(const std::string& text, const std::string& what) {
  const size_t at = text.find(what);
  BOOST_REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// A spatial scenario: the PUMA 560 with its wrist centre on a plane (tests/common/scenarios.h).
const std::string& kPuma = hinfcon::test::kPumaWristOnPlane;

// Ψ(θ_d) = 0, J θ̇_d = 0 and central differences of θ_d, θ̇_d at sample times.
void check_desired(const ScenarioSetup& s, double T) {
  const double h = hinfcon::test::kCentralStep;
  for (double t = 0.05; t <= T; t += T / 23.0) {
    DesiredState d, dp, dm;
    s.desired->evaluate(t, d);
    s.desired->evaluate(t + h, dp);
    s.desired->evaluate(t - h, dm);
    ConstraintEval c;
    s.constraint->evaluate(d.theta, d.theta_dot, c);
    BOOST_TEST_CONTEXT("t = " << t) {
      BOOST_TEST(c.psi.lpNorm<Eigen::Infinity>() <= kOnManifold);
      BOOST_TEST((c.J * d.theta_dot).lpNorm<Eigen::Infinity>() <= kOnManifold);
      // Ψ̈ = J θ̈_d + J̇ θ̇_d = 0 as well.
      BOOST_TEST((c.J * d.theta_ddot + c.J_dot * d.theta_dot).lpNorm<Eigen::Infinity>() <=
                 kOnManifold);
      BOOST_TEST(matrices_near(d.theta_dot, (dp.theta - dm.theta) / (2 * h),
                               hinfcon::test::kCentralTol));
      BOOST_TEST(matrices_near(d.theta_ddot, (dp.theta_dot - dm.theta_dot) / (2 * h),
                               hinfcon::test::kCentralTol));
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(robots)

BOOST_AUTO_TEST_CASE(dh_twin_of_planar2_gives_the_same_M_G_and_regressor) {
  const Scenario a = parse(kPlanar2 + kTail), b = parse(kDhTwin + kTail);
  BOOST_TEST(b.robot.type == "dh");
  const auto arm = build_robot(a.robot), chain = build_robot(b.robot);
  BOOST_TEST(chain->dof() == 2);
  BOOST_TEST(chain->num_params() == 20);
  // Planar2's Φ1 = L Φ_chain (tests/robot/test_serial_chain.cpp, from the in-plane parameters
  // m_i, h_x,i = m_i c_x,i and I_zz,i about the far end), hence Ω1_chain = Lᵀ Ω1_planar2 on every
  // row but h_y,i = m_i c_y,i: with gravity in the plane a centre of mass off the link axis would
  // enter G, which the analytic arm (centre of mass on the axis) has no parameter for. The true
  // h_y,i are zero, so the torques Ω1ᵀΦ1 agree.
  const double l1 = 1.0, l2 = 0.8;
  Eigen::Matrix<double, 5, 20> L = Eigen::Matrix<double, 5, 20>::Zero();
  const int m1 = 0, hx1 = 1, izz1 = 9, m2 = 10, hx2 = 11, izz2 = 19;
  L(0, izz1) = 1, L(0, hx1) = 2 * l1, L(0, m1) = l1 * l1, L(0, m2) = l1 * l1;
  L(1, izz2) = 1, L(1, hx2) = 2 * l2, L(1, m2) = l2 * l2;
  L(2, hx2) = l1, L(2, m2) = l1 * l2;
  L(3, hx1) = 1, L(3, m1) = l1, L(3, m2) = l1;
  L(4, hx2) = 1, L(4, m2) = l2;
  BOOST_TEST(matrices_near(Eigen::VectorXd(arm->parameters()),
                           Eigen::VectorXd(L * chain->parameters()), kModelTol));
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_vec(2, -3.1, 3.1), qd = random_vec(2, -2, 2);
    const Vec x = random_vec(2, -2, 2), y = random_vec(2, -2, 2);
    Mat Ma, Mb;
    Vec Ga, Gb;
    Regressor Wa, Wb;
    arm->mass_matrix(q, Ma);
    chain->mass_matrix(q, Mb);
    arm->gravity(q, Ga);
    chain->gravity(q, Gb);
    arm->regressor(q, qd, x, y, Wa);
    chain->regressor(q, qd, x, y, Wb);
    BOOST_TEST(matrices_near(Ma, Mb, kModelTol));
    BOOST_TEST(matrices_near(Ga, Gb, kModelTol));
    BOOST_TEST(matrices_near(Wb.transpose() * chain->parameters(), Wa.transpose() * arm->parameters(),
                             kModelTol));
    const int hy1 = 2, hy2 = 12;
    Eigen::MatrixXd W_in_plane = Wb;
    W_in_plane.row(hy1).setZero();
    W_in_plane.row(hy2).setZero();
    BOOST_TEST(matrices_near(W_in_plane, Eigen::MatrixXd(L.transpose() * Wa), kModelTol));
  }
}

BOOST_AUTO_TEST_CASE(urdf_scenario_gives_the_same_M_as_its_dh_twin) {
  const Scenario u = load_urdf_scenario(kUrdf, "twin");
  BOOST_TEST(u.robot.type == "urdf");
  BOOST_TEST(u.robot.urdf_path == (scratch() / "twin.urdf").lexically_normal().string());
  const auto a = build_robot(u.robot), b = build_robot(parse(kDhTwin + kTail).robot);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_vec(2, -3.1, 3.1), qd = Vec::Zero(2);
    Mat Ma, Mb;
    Vec Ga, Gb;
    a->mass_matrix(q, Ma);
    b->mass_matrix(q, Mb);
    a->gravity(q, Ga);
    b->gravity(q, Gb);
    BOOST_TEST(matrices_near(Ma, Mb, kModelTol));
    BOOST_TEST(matrices_near(Ga, Gb, kModelTol));
    TaskKinematics ka, kb;  // the URDF tip link and the DH frame 2 are the same point
    a->kinematics(q, qd, ka);
    b->kinematics(q, qd, kb);
    BOOST_TEST(matrices_near(ka.p, kb.p, kModelTol));
  }
}

BOOST_AUTO_TEST_CASE(builtin_robots_and_the_tool_point) {
  const Scenario p3 = load_scenario("planar3-wall");
  BOOST_TEST(p3.robot.type == "builtin");
  BOOST_TEST(build_robot(p3.robot)->dof() == 3);
  const Scenario puma = parse(kPuma);
  const auto robot = build_robot(puma.robot);
  BOOST_TEST(robot->dof() == 6);
  BOOST_TEST(robot->task_dim() == 3);
  // Without constraint.tool the end-effector point is the origin of frame 6 (the wrist centre,
  // builtin_robots.cpp); with tool = [0, 0, 0.05] it lies 0.05 m along z6 from it.
  const auto bare = make_builtin_robot("puma560");
  TaskKinematics k0, k1;
  const Vec q = random_vec(6, -1, 1), qd = Vec::Zero(6);
  bare->kinematics(q, qd, k0);
  robot->kinematics(q, qd, k1);
  const Eigen::Isometry3d T6 = bare->link_pose(q, 5);
  BOOST_TEST(matrices_near(k1.p, Vec3(T6 * Vec3(0.0, 0.0, 0.05)), kModelTol));
  BOOST_TEST(matrices_near(k0.p, Vec3(T6.translation()), kModelTol));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(errors)

BOOST_AUTO_TEST_CASE(prismatic_dh_joint) {
  const std::string text = dh_with("a = 0.8\n", "joint = \"prismatic\"\na = 0.8\n");
  expect_error(text, line_of(text, "joint = \"prismatic\""), "robot.links[2].joint",
               "only revolute joints are supported, got \"prismatic\"");
}

BOOST_AUTO_TEST_CASE(missing_dh_inertia) {
  const std::string text = dh_with("inertia = [1e-4, 0.0, 0.0, 0.05, 0.0, 0.05]\n", "");
  // A missing key is reported at the line of its table.
  expect_error(text, line_of(text, "a = 0.8") - 1, "robot.links[2].inertia",
               "missing required value");
}

// Issue 20: a physically inconsistent inertia and a massless link were refused here; published
// tables hold them (lib/robots/puma560.toml), so the scenario loads and the robot carries a
// warning naming the link and what is violated. Refused is a start where M(θ) is not positive
// definite, a negative mass and a non-finite number.
int warnings_with(const Scenario& sc, const std::string& fragment) {
  const std::shared_ptr<const RobotModel> robot = build_robot(sc.robot);
  const std::vector<std::string>& w = robot->warnings();
  for (const std::string& line : w) BOOST_TEST_MESSAGE(line);
  return static_cast<int>(std::count_if(w.begin(), w.end(), [&](const std::string& line) {
    return line.find(fragment) != std::string::npos;
  }));
}

BOOST_AUTO_TEST_CASE(inertia_not_positive_definite) {
  // I_zz = −0.04: M22 = m2 lc2² + I_zz = ε = 0.023 and, with A = I1 + m1 lc1² + m2 l1² = 1.07325
  // and b = m2 l1 lc2 = 0.21, det M = ε A − b² cos² q2 = 0.0247 − 0.0441 cos² q2 > 0 at the start
  // (q2 = 0.96), so M(θ) is positive definite there. (With −0.05 it is not: the next case.)
  const std::string text = dh_with("[1e-4, 0.0, 0.0, 0.05, 0.0, 0.05]", "[1e-4, 0.0, 0.0, 0.05, 0.0, -0.04]");
  BOOST_TEST(warnings_with(parse(text), "joint 2 (joint2) link: inertia about the centre of mass "
                                        "is not positive definite") == 1);
}

BOOST_AUTO_TEST_CASE(start_where_M_is_not_positive_definite) {
  // I_zz = −0.07: M22 = 0.063 − 0.07 < 0 for every θ. I_zz = −0.05: ε = 0.013 and
  // det M = 0.01395 − 0.0441 cos² q2 < 0 at the start q2 = 0.96 (cos² = 0.329), though M is
  // positive definite elsewhere (|cos q2| < 0.562): refused because of where the run starts.
  for (const char* izz : {"-0.07]", "-0.05]"}) {
    const std::string text =
        dh_with("[1e-4, 0.0, 0.0, 0.05, 0.0, 0.05]", std::string("[1e-4, 0.0, 0.0, 0.05, 0.0, ") + izz);
    BOOST_TEST_CONTEXT(izz) {
      expect_error(text, line_of(text, "desired = true"), "start.desired",
                   "the start configuration: M(theta) of robot dh is not positive definite at "
                   "theta = [");
      expect_error(text, line_of(text, "desired = true"), "start.desired", "smallest eigenvalue -");
    }
  }
}

BOOST_AUTO_TEST_CASE(inertia_breaks_the_triangle_inequality) {
  const std::string text = dh_with("[1e-4, 0.0, 0.0, 0.05, 0.0, 0.05]", "[0.01, 0.0, 0.0, 0.01, 0.0, 0.05]");
  BOOST_TEST(warnings_with(parse(text), "joint 2 (joint2) link: principal moments 0.01, 0.01, "
                                        "0.05 kg m^2 break the triangle inequality") == 1);
}

BOOST_AUTO_TEST_CASE(massless_and_negative_mass) {
  std::string text = dh_with("mass = 0.7", "mass = 0.0");
  const Scenario sc = parse(text);
  BOOST_TEST(warnings_with(sc, "joint 2 (joint2) link: massless link (mass 0 kg)") == 1);
  BOOST_TEST(warnings_with(sc, "joint 2 (joint2) link: massless link with a non-zero inertia") == 1);
  BOOST_TEST(warnings_with(sc, "joint 2 (joint2) link: centre of mass (-0.5, 0, 0) m of a massless "
                               "link") == 1);
  text = dh_with("mass = 0.7", "mass = -0.7");
  expect_error(text, line_of(text, "mass = -0.7"), "robot.links[2].mass", "must not be negative");
}

BOOST_AUTO_TEST_CASE(wrong_sizes) {
  std::string text = dh_with("com = [-0.5, 0.0, 0.0]", "com = [-0.5, 0.0]");
  expect_error(text, line_of(text, "com = [-0.5, 0.0]"), "robot.links[2].com",
               "expected 3 values, got 2");
  text = dh_with("[1e-4, 0.0, 0.0, 0.05, 0.0, 0.05]", "[1e-4, 0.05, 0.05]");
  expect_error(text, line_of(text, "[1e-4, 0.05, 0.05]"), "robot.links[2].inertia",
               "expected 6 values, got 3");
  text = dh_with("gravity = [2.0, -9.81, 0.0]", "gravity = [2.0, -9.81]");
  expect_error(text, line_of(text, "gravity ="), "robot.gravity", "expected 3 values, got 2");
  text = dh_with("offset = [0.3]", "offset = [0.3, 0.1]");
  expect_error(text, line_of(text, "joint = {"), "task.joint.offset", "expected 1 values, got 2");
  text = dh_with("guess = [0.0, 1.6]", "guess = [0.0]");
  expect_error(text, line_of(text, "joint = {"), "task.joint.guess", "expected 2 values, got 1");
  text = dh_with("lambda_d = [[0.0, -5.0]]", "lambda_d = [[0.0, -5.0, 1.0]]");
  expect_error(text, line_of(text, "lambda_d"), "task.lambda_d", "expected 2 values, got 3");
  // One link is not a chain of 2 to kMaxDof joints.
  const std::string one = kDhTwin.substr(0, kDhTwin.rfind("[[robot.links]]")) + kTail;
  expect_error(one, line_of(one, "[[robot.links]]"), "robot.links", "expected 2 to 7 links ([[robot.links]] tables), got 1");
}

BOOST_AUTO_TEST_CASE(unknown_convention_and_builtin) {
  std::string text = dh_with("\"standard\"", "\"craig\"");
  expect_error(text, line_of(text, "convention"), "robot.convention",
               "expected \"standard\" or \"modified\"");
  text = "[robot]\ntype = \"builtin\"\nname = \"kuka\"\n" + kTail;
  expect_error(text, 3, "robot.name", "known: planar3, puma560");
}

BOOST_AUTO_TEST_CASE(urdf_prismatic_joint) {
  std::string urdf = kUrdf;
  const std::string revolute = "name=\"j2\" type=\"revolute\"";
  urdf.replace(urdf.find(revolute), revolute.size(), "name=\"j2\" type=\"prismatic\"");
  expect_urdf_error(urdf, "prismatic", "joint 'j2' is prismatic");
}

BOOST_AUTO_TEST_CASE(urdf_branch) {
  std::string urdf = kUrdf;
  urdf.insert(urdf.find("</robot>"),
              "  <link name=\"side\"/>\n  <joint name=\"j4\" type=\"fixed\"><parent link=\"link1\"/>"
              "<child link=\"side\"/></joint>\n");
  expect_urdf_error(urdf, "branch", "link 'link1' has 2 child joints");
}

BOOST_AUTO_TEST_CASE(urdf_missing_inertia) {
  std::string urdf = kUrdf;
  const size_t a = urdf.find("<inertial><origin xyz=\"0.3 0 0\"/>");
  urdf.erase(a, urdf.find("</inertial>", a) + 11 - a);
  expect_urdf_error(urdf, "noinertia", "link 'link2' (turned by joint 'j2') has no <inertial>");
}

BOOST_AUTO_TEST_CASE(urdf_missing_file) {
  try {
    load_urdf_scenario(kUrdf, "nofile", kTail);
    std::filesystem::remove(scratch() / "nofile.urdf");
    load_scenario((scratch() / "nofile.toml").string());
    BOOST_ERROR("missing URDF file accepted");
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    BOOST_TEST_CONTEXT(msg) {
      BOOST_TEST(msg.find("nofile.toml:3: robot.file: ") != std::string::npos);
      BOOST_TEST(msg.find("cannot open the file") != std::string::npos);
    }
  }
}

BOOST_AUTO_TEST_CASE(surface_does_not_fit_the_robot) {
  std::string text = kPuma;
  text.replace(text.find("type = \"plane\""), 14, "type = \"line\"");
  expect_error(text, line_of(text, "type = \"line\""), "constraint.type",
               "needs a planar robot");
  text = dh_with("type = \"line\"\npoint = [1.2, 0.0]\nnormal = [1.0, 0.0]",
                 "type = \"sphere\"\ncentre = [0.0, 0.0, 0.0]\nradius = 1.0");
  expect_error(text, line_of(text, "type = \"sphere\""), "constraint.type",
               "needs a spatial robot");
}

BOOST_AUTO_TEST_CASE(tool_on_planar2) {
  std::string text = kPlanar2 + kTail;
  text.insert(text.find("theta1 = [1]"), "tool = [0.1, 0.0, 0.0]\n");
  expect_error(text, line_of(text, "tool ="), "constraint.tool", "only chain robots");
}

BOOST_AUTO_TEST_CASE(path_form_needs_planar2) {
  std::string text = dh_with("joint = { offset = [0.3], amplitude = [0.2], omega = [2.0], guess = [0.0, 1.6] }",
                             "elbow = 1\npath = { offset = 0.0, amplitude = 0.25, omega = 3.0 }");
  expect_error(text, line_of(text, "path = {"), "task.path", "the path form needs robot.type");
}

BOOST_AUTO_TEST_CASE(zero_parameters_need_a_margin) {
  const std::string text = dh_with("phi1_box_margin = 0.5\n", "");
  expect_error(text, line_of(text, "[controller]"), "controller.phi1_box_scale",
               "set controller.phi1_box_margin > 0");
}

BOOST_AUTO_TEST_CASE(desired_motion_through_a_singular_J2) {
  // The shoulder sweep 0.3 ± 1.2 rad takes the wall out of reach: at θ1 = 1.5 rad the tip has
  // x ≤ cos 1.5 + 0.8 = 0.87 < 1.2, so on the way θ2_d(θ1) meets its other branch (∂Ψ/∂θ2 = 0).
  const std::string text = dh_with("amplitude = [0.2]", "amplitude = [1.2]");
  expect_error(text, line_of(text, "joint = {"), "task.joint.amplitude",
               "the desired motion fails at t = ");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(desired)

BOOST_AUTO_TEST_CASE(joint_form_on_planar3_lies_on_the_wall_with_exact_derivatives) {
  const Scenario sc = load_scenario("planar3-wall");
  const ScenarioSetup s = build_setup(sc);
  BOOST_TEST(s.desired->joint_form());
  BOOST_TEST(s.desired->lambda_d(0.0).size() == 1);
  check_desired(s, sc.numerics.T);
  // θ¹_d is the sinusoid of the file: θ1_d(t) = 0.2 sin(πt/2), θ2_d(t) = 0.9 + 0.15 sin(πt).
  DesiredState d;
  s.desired->evaluate(0.7, d);
  BOOST_TEST(std::abs(d.theta[0] - 0.2 * std::sin(M_PI / 2 * 0.7)) <= kModelTol);
  BOOST_TEST(std::abs(d.theta[1] - (0.9 + 0.15 * std::sin(M_PI * 0.7))) <= kModelTol);
  // The branch of the guess: link 3 points up, q1 + q2 + q3 in (0, π).
  const double phi3 = d.theta.sum();
  BOOST_TEST((phi3 > 0.0 && phi3 < M_PI));
  // The result does not depend on the order of the calls (continuation nodes, not a cache).
  DesiredState late, again;
  s.desired->evaluate(19.3, late);
  const ScenarioSetup fresh = build_setup(sc);
  fresh.desired->evaluate(19.3, again);
  BOOST_TEST(matrices_near(late.theta, again.theta, 0.0));
}

BOOST_AUTO_TEST_CASE(joint_form_on_puma560_on_a_plane) {
  const Scenario sc = parse(kPuma);
  const ScenarioSetup s = build_setup(sc);
  BOOST_TEST(s.partition.dependent == std::vector<int>{1});
  check_desired(s, sc.numerics.T);
  // The tool point is on z = 0.3 m.
  TaskKinematics k;
  DesiredState d;
  s.desired->evaluate(2.0, d);
  s.robot->kinematics(d.theta, d.theta_dot, k);
  BOOST_TEST(std::abs(k.p.z() - 0.3) <= kOnManifold);
}

BOOST_AUTO_TEST_CASE(joint_form_on_planar2_matches_the_constraint) {
  const ScenarioSetup s = build_setup(parse(kPlanar2 + kTail));
  check_desired(s, 5.0);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(closed_loop)

// planar3-wall as shipped, run for T seconds under a controller on an actuator.
Trajectory run_planar3_wall(const std::string& controller, const std::string& actuator, double T) {
  const Scenario sc = load_scenario("planar3-wall");
  ScenarioSetup s = build_setup(sc);
  s.options.T = T;
  Simulator sim(make_closed_loop(sc, s, ControllerRequest{controller, actuator, false}), s.options);
  return sim.run(s.q0, s.qd0);
}

BOOST_AUTO_TEST_CASE(planar3_wall_runs_on_the_wall) {
  // Computed torque with the true model: λ = λ_d and ë + kd ė + kp e = 0 on θ¹
  // (computed_torque.h), so θ¹ converges to θ¹_d while coordinate partitioning keeps Ψ = 0.
  const Trajectory traj = run_planar3_wall("computed-torque", "ideal", 2.0);
  BOOST_TEST(!traj.stopped_early);
  BOOST_TEST(traj.max_abs("psi1") <= kLoopPsi);
  // e(0) = 0, ė(0) = −θ̇¹_d(0) = −(0.2 π/2, 0.15 π) and kp = 100, kd = 20 (a double pole at −10):
  // e(t) = ė(0) t e^{−10 t}, at most 0.15 π · 1.5 e^{−15} = 2.17e-7 rad for t ≥ 1.5 s.
  const double kErrorBound = 2.5e-7;  // the closed form plus the integrator's rtol = 1e-8 share
  const std::vector<double> e1 = traj.series("theta_err1"), e2 = traj.series("theta_err2");
  const std::vector<double> t = traj.series("t");
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] >= 1.5) {
      BOOST_TEST(std::abs(e1[k]) < kErrorBound);
      BOOST_TEST(std::abs(e2[k]) < kErrorBound);
    }
}

// planar3-wall's controller before issue 20: the law on the 30 chain parameters with the box
// projection and Γ1 = 2 I unscaled, started at rest.
Scenario planar3_wall_as_before() {
  Scenario sc = load_scenario("planar3-wall");
  sc.controller.parameters = Phi1Coordinates::kFull;
  sc.controller.phi1_projection = Phi1Projection::kBox;
  sc.controller.Gamma1_nominal_scaling = false;
  sc.controller.Gamma1 = 2.0 * Eigen::MatrixXd::Identity(30, 30);
  sc.start.theta_dot.setZero();
  return sc;
}

BOOST_AUTO_TEST_CASE(planar3_wall_folds_under_the_adaptive_law_and_the_stop_says_so) {
  // Section III's law from rest on planar3-wall as it was before issue 20: the loop slope
  // det(dF/dλ) falls from about 29 at t = 0 towards 0 within 0.3 ms, λ̇ grows without bound and
  // CVODES's error test fails at the smallest step before any loop solve does. The stop message
  // must carry both slopes.
  const Scenario sc = planar3_wall_as_before();
  ScenarioSetup s = build_setup(sc);
  s.options.T = 0.01;
  Simulator sim(make_closed_loop(sc, s, ControllerRequest{"adaptive", "deadzone", false}),
                s.options);
  const Trajectory traj = sim.run(s.q0, s.qd0);
  BOOST_REQUIRE(traj.stopped_early);
  BOOST_TEST(traj.stop_time < 1e-3);
  const std::string& msg = traj.stop_message;
  const std::string key = "det(dG/dlambda) was ";
  const size_t at = msg.find(key);
  BOOST_REQUIRE_MESSAGE(at != std::string::npos, msg);
  const double slope_last = std::stod(msg.substr(at + key.size()));
  const double slope_start = traj.rows.front()[traj.column("loop_slope")];
  BOOST_TEST(slope_start > 10.0);
  BOOST_TEST(msg.find(format_number(slope_start)) != std::string::npos, msg);
  BOOST_TEST(std::abs(slope_last) < 1e-2 * slope_start, msg);  // the slope collapsed
}

// Issue horizon: planar3-wall from rest under hinf2 with gamma(Phi1~) raised to 40 or 100: the
// continued root of the force loop runs into joint 3's dead-zone breakpoint b_r within 3.4 ms
// (a border collision: slope about 51 below the kink, -22 above; the next positive-slope root lies
// 0.056 N away). CVODES's first step depends on its first stop, min(lambda_d step at 10 s, T), so
// the step sequences of a 0.3 s and a 20 s run differ from the first step. A long trial stage past
// the fold once took that other root as the continuation (within 4 times the predicted change of a
// long step), and the retried, shorter step continued from it before the fold: with gamma 100
// the 0.3 s run jumped silently at 3.26 ms and ran on while the 20 s run stopped at the fold at
// 3.34 ms (with gamma 40 the other way round). A run's common part must not depend on its horizon.
BOOST_AUTO_TEST_CASE(planar3_wall_from_rest_does_not_depend_on_the_horizon) {
  // Both runs integrate one ODE at rtol 1e-8; their recorded samples differed by at most 3e-9 rad/s
  // and 3.4e-9 N before the fix, up to the jump (0.057 N in lambda). 1e-6 is 300 times that.
  constexpr double kCommonPartTol = 1e-6;
  // The fold's time is located by steps that shrink towards it (last step 1.5e-12 s); the two
  // runs' stops differed by 4e-12 s (gamma 100) and 6e-11 s (gamma 40).
  constexpr double kStopTimeTol = 1e-8;
  for (const double gamma : {40.0, 100.0}) {
    Scenario sc = load_scenario("planar3-wall");
    sc.start.theta_dot.setZero();
    sc.controller.gamma_hinf2[0] = gamma;
    std::vector<Trajectory> runs;
    for (const double T : {0.3, 20.0}) {
      ScenarioSetup s = build_setup(sc);
      s.options.T = T;
      s.options.output_rate = 1e4;  // 33 samples before the fold
      Simulator sim(make_closed_loop(sc, s, ControllerRequest{"hinf2", "deadzone", false}),
                    s.options);
      runs.push_back(sim.run(s.q0, s.qd0));
    }
    const Trajectory &a = runs[0], &b = runs[1];
    BOOST_TEST_CONTEXT("gamma(Phi1~) = " << gamma) {
      BOOST_TEST(a.stopped_early == b.stopped_early);
      BOOST_TEST(std::abs(a.stop_time - b.stop_time) <= kStopTimeTol,
                 a.stop_time << " vs " << b.stop_time);
      BOOST_TEST((a.stop.kind == b.stop.kind));
      const size_t n = std::min(a.rows.size(), b.rows.size());
      BOOST_TEST(n > 30u);
      double worst = 0.0;
      for (const std::string col : {"theta_dot1", "theta_dot2", "theta_dot3", "lambda1"})
        for (size_t k = 0; k < n; ++k) {
          BOOST_REQUIRE(a.rows[k][0] == b.rows[k][0]);
          worst = std::max(worst, std::abs(a.rows[k][a.column(col)] - b.rows[k][b.column(col)]));
        }
      BOOST_TEST(worst <= kCommonPartTol);
    }
  }
}

// The energy balance E(t) = S(t) − S(0) − ∫Ṡ_pred is an identity (sim/accounting.h), so E is
// integration error. Measured at rtol 1e-8: 1.3e-8 (adaptive-inverse) to 2.3e-8 (hinf1);
// adaptive on the ideal actuator 2.3e-8 or 7.4e-8 depending on rounding alone: M⁻¹Jᵀ solved
// column by column instead of as one block (the same RHS count, 20,241) moves CVODES's steps
// through the transient at t = 0.5–1 s, where E grows (at rtol 1e-9: 7.0e-9 and 4.7e-9).
// Planar2's is 2.3e-9..1.24e-8 under its bound of 2e-8 (tests/control/test_controllers.cpp); this
// arm integrates 3 joints and 30 estimates. The bound at rtol 1e-8 is 1e-7, above that
// rounding-level spread, and the sharp check is E's fall with the tolerance
// (planar3_wall_energy_balance_shrinks_with_the_tolerance).
constexpr double kEnergyBalanceTol = 1e-7;

BOOST_AUTO_TEST_CASE(planar3_wall_runs_the_four_laws_for_20_s) {
  // The shipped gains (the file's header says how they were chosen): each of the paper's laws
  // runs the whole horizon on the dead-zone plant, the constraint holds, the force loop keeps a
  // positive slope (condition 3 along the run, recorded for n = 3) and the energy balances.
  // Section III on the ideal actuator (Theorem 1's setting: it inverts no nonlinearity; on the
  // dead-zone it also runs 20 s, with 1.1e7 right-hand sides crossing the breakpoints and
  // |E| = 5.2e-7), the others on the dead-zone they invert.
  for (const auto& [c, a] : std::vector<std::pair<std::string, std::string>>{
           {"adaptive", "ideal"}, {"adaptive-inverse", "deadzone"}, {"hinf1", "deadzone"},
           {"hinf2", "deadzone"}}) {
    const Trajectory traj = run_planar3_wall(c, a, 20.0);
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(!traj.stopped_early, traj.stop_message);
      BOOST_TEST(traj.rows.back()[traj.column("t")] == 20.0);
      BOOST_TEST(traj.max_abs("psi1") <= kLoopPsi);
      double slope_min = INFINITY;
      for (double v : traj.series("loop_slope")) slope_min = std::min(slope_min, v);
      BOOST_TEST(slope_min > 0.0);
      BOOST_TEST(traj.max_abs("energy_balance") <= kEnergyBalanceTol);
      // Φ̂1 stayed physically consistent: every link's pseudo-inertia ⪰ 0 at every sample, to the
      // integration error of the estimate (rtol 1e-8 of O(1) entries).
      const int c0 = traj.column("phi1_hat1");
      double lam_min = INFINITY;
      for (const auto& row : traj.rows) {
        Eigen::VectorXd phi(30);
        for (int k = 0; k < 30; ++k) phi[k] = row[c0 + k];
        lam_min = std::min(lam_min, pseudo_inertia_min_eigenvalues(phi, 3).minCoeff());
      }
      BOOST_TEST(lam_min >= -1e-8);
    }
  }
}

BOOST_AUTO_TEST_CASE(planar3_wall_energy_balance_shrinks_with_the_tolerance) {
  // Integration error, not a modelling error: ten times tighter tolerances, about three times
  // smaller E (measured 7.4e-8 at rtol 1e-8 and 4.7e-9 at rtol 1e-9, adaptive on ideal; before
  // the column-wise M⁻¹Jᵀ, 2.3e-8 and 7.0e-9).
  const Scenario sc = load_scenario("planar3-wall");
  ScenarioSetup s = build_setup(sc);
  s.options.rtol *= 0.1;
  s.options.atol *= 0.1;
  Simulator sim(make_closed_loop(sc, s, ControllerRequest{"adaptive", "ideal", false}), s.options);
  const Trajectory traj = sim.run(s.q0, s.qd0);
  BOOST_TEST(!traj.stopped_early, traj.stop_message);
  BOOST_TEST(traj.max_abs("energy_balance") <= 1e-8);
}

BOOST_AUTO_TEST_SUITE_END()
