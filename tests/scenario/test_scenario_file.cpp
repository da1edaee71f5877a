#define BOOST_TEST_MODULE scenario_file
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/scenario/desired.h"
#include "hinfcon/scenario/scenario_file.h"

using hinfcon::ConfigError;
using hinfcon::kPi;
using hinfcon::parse_scenario;
using hinfcon::Scenario;
using hinfcon::test::matrices_near;

namespace {

constexpr double kExact = 1e-15;

// A small valid scenario; the bad cases below change one line of it. Line numbers matter.
const std::string kBase = R"(# line 1 is this comment
[robot]
type = "planar2"
l = [1.0, 1.0]
lc = [0.5, 0.5]
m = [1.0, 1.0]
I = [0.1, 0.1]
gravity = [0.0, 0.0]

[constraint]
type = "line"
point = [1.2, 0.0]
normal = [1.0, 0.0]
theta1 = [1]

[task]
elbow = 1
path = { offset = 0.0, amplitude = 0.25, omega = 3.0 }
lambda_d = [[0.0, -5.0], [10.0, -8.0]]

[start]
path_parameter = 0.1

[actuator.deadzone]
m_r = [1.2, 1.0]
b_r = [2.0, 1.0]
m_l = [0.9, 1.1]
b_l = [-1.5, -1.2]

[actuator.backlash]
m = [1.1, 0.9]
b_r = [1.0, 0.6]
b_l = [-0.8, -0.7]

[controller]
K = 20.0
K_R = 20.0
gamma_hinf1 = [1.5, 2.0, 1.0]
gamma_hinf2 = [2.0, 1.0]
Gamma1 = 2.0
Gamma2 = 1.0
)";

// A scenario text and the line of the edit.
struct Edit {
  std::string text;
  int line;
};

// 1-based number of the line of `text` that equals `line` exactly.
int line_number(const std::string& text, const std::string& line) {
  int k = 1;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find('\n', begin), text.size());
    if (text.compare(begin, end - begin, line) == 0) return k;
    begin = end + 1;
    ++k;
  }
  BOOST_FAIL("line not found: " + line);
  return 0;
}

Edit replace(const std::string& old_line, const std::string& new_line) {
  const int k = line_number(kBase, old_line);
  std::string text = kBase;
  text.replace(text.find(old_line + "\n"), old_line.size(), new_line);
  return {text, k};
}

// Puts `new_line` right after the line `after`.
Edit insert_after(const std::string& after, const std::string& new_line) {
  const int k = line_number(kBase, after) + 1;
  std::string text = kBase;
  text.insert(text.find(after + "\n") + after.size() + 1, new_line + "\n");
  return {text, k};
}

// kBase without the line `old_line`.
std::string erase_line(const std::string& old_line) {
  std::string text = kBase;
  text.erase(text.find(old_line + "\n"), old_line.size() + 1);
  return text;
}

Scenario parse(const std::string& text) { return parse_scenario(text, "bad.toml", "bad"); }

// The message is one line "bad.toml:<line>: <field>: ..." and contains `fragment`.
void expect_error(const std::string& text, int line, const std::string& field,
                  const std::string& fragment) {
  try {
    parse(text);
    BOOST_ERROR("no ConfigError for " + field);
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    BOOST_TEST_CONTEXT("message: " << msg) {
      BOOST_TEST(msg.rfind("bad.toml:" + std::to_string(line) + ": " + field + ": ", 0) == 0u);
      BOOST_TEST(msg.find(fragment) != std::string::npos);
      BOOST_TEST(msg.find('\n') == std::string::npos);
    }
  }
}
void expect_error(const Edit& e, const std::string& field, const std::string& fragment) {
  expect_error(e.text, e.line, field, fragment);
}

Eigen::MatrixXd identity(int n) { return Eigen::MatrixXd::Identity(n, n); }

}  // namespace

BOOST_AUTO_TEST_SUITE(builtins)

BOOST_AUTO_TEST_CASE(names_are_sorted_and_unknown_names_are_refused) {
  const std::vector<std::string> names = hinfcon::builtin_scenario_names();
  BOOST_TEST(names == (std::vector<std::string>{"planar2-wall", "planar2-wall-vertical",
                                                "planar3-wall", "puma560-plane"}),
             boost::test_tools::per_element());
  try {
    hinfcon::builtin_scenario_text("planar3");
    BOOST_ERROR("unknown built-in accepted");
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    BOOST_TEST(msg.find("planar3") != std::string::npos);
    BOOST_TEST(msg.find("planar2-wall, planar2-wall-vertical, planar3-wall, puma560-plane") !=
               std::string::npos);
  }
}

// Every number of shared/scenarios/planar2-wall.md.
BOOST_AUTO_TEST_CASE(planar2_wall_holds_the_reference_numbers) {
  const Scenario sc = hinfcon::load_scenario("planar2-wall");
  BOOST_TEST(sc.name == "planar2-wall");
  BOOST_TEST(sc.source == "builtin:planar2-wall");
  BOOST_TEST(sc.text == hinfcon::builtin_scenario_text("planar2-wall"));
  BOOST_TEST(sc.hash().size() == 16u);

  const hinfcon::Planar2Params& r = sc.robot.planar2;
  BOOST_TEST(sc.robot.type == "planar2");
  BOOST_TEST(r.l1 == 1.0);
  BOOST_TEST(r.l2 == 1.0);
  BOOST_TEST(r.lc1 == 0.5);
  BOOST_TEST(r.lc2 == 0.5);
  BOOST_TEST(r.m1 == 1.0);
  BOOST_TEST(r.m2 == 1.0);
  BOOST_TEST(std::abs(r.I1 - 1.0 / 12) <= kExact);
  BOOST_TEST(std::abs(r.I2 - 1.0 / 12) <= kExact);
  BOOST_TEST(r.gx == 0.0);
  BOOST_TEST(r.gy == 0.0);
  Eigen::Matrix<double, 5, 1> phi;
  phi << 4.0 / 3, 1.0 / 3, 0.5, 1.5, 0.5;
  BOOST_TEST(matrices_near(r.phi(), phi, kExact));

  // Ψ = x − 1.2 with θ¹ = θ1, θ² = θ2.
  BOOST_TEST(sc.constraint.type == "line");
  BOOST_TEST(matrices_near(sc.constraint.point, Eigen::Vector2d(1.2, 0.0), 0.0));
  BOOST_TEST(matrices_near(sc.constraint.normal, Eigen::Vector2d(1.0, 0.0), 0.0));
  BOOST_REQUIRE(sc.constraint.partition.has_value());
  BOOST_TEST(sc.constraint.partition->independent == std::vector<int>{0},
             boost::test_tools::per_element());
  BOOST_TEST(sc.constraint.partition->dependent == std::vector<int>{1},
             boost::test_tools::per_element());

  // y_d(t) = 0.25 sin(π t) on the branch θ2 > 0; λ_d = −5 N, then −8 N from t = 10 s.
  BOOST_TEST(sc.task.path.elbow == 1);
  BOOST_TEST(sc.task.path.offset == 0.0);
  BOOST_TEST(sc.task.path.amplitude == 0.25);
  BOOST_TEST(std::abs(sc.task.path.omega - kPi) <= kExact);
  BOOST_TEST(sc.task.path.phase == 0.0);
  BOOST_TEST(sc.task.lambda_d.time == (std::vector<double>{0.0, 10.0}),
             boost::test_tools::per_element());
  BOOST_REQUIRE_EQUAL(sc.task.lambda_d.value.size(), 2u);
  BOOST_TEST(sc.task.lambda_d.value[0].size() == 1);
  BOOST_TEST(sc.task.lambda_d.value[0][0] == -5.0);
  BOOST_TEST(sc.task.lambda_d.value[1][0] == -8.0);

  // Start on the wall at y(0) = 0.10 at rest.
  BOOST_REQUIRE(sc.start.path_parameter.has_value());
  BOOST_TEST(*sc.start.path_parameter == 0.10);
  BOOST_TEST(!sc.start.theta.has_value());
  BOOST_TEST(matrices_near(sc.start.theta_dot, Eigen::Vector2d::Zero(), 0.0));
  BOOST_TEST(!sc.start.project);
  const auto arm = std::make_shared<const hinfcon::Planar2Arm>(r);
  const hinfcon::DesiredTrajectory desired(arm, sc.constraint, sc.task);
  const hinfcon::Vec q0 = desired.theta_at(*sc.start.path_parameter);
  BOOST_TEST(q0[1] > 0.0);
  BOOST_TEST(std::abs(std::cos(q0[0]) + std::cos(q0[0] + q0[1]) - 1.2) <= hinfcon::test::kRoundoff);
  BOOST_TEST(std::abs(std::sin(q0[0]) + std::sin(q0[0] + q0[1]) - 0.10) <=
             hinfcon::test::kRoundoff);

  BOOST_REQUIRE(sc.actuator.deadzone.has_value());
  const hinfcon::DeadzoneSpec& dz = *sc.actuator.deadzone;
  BOOST_TEST(dz.m_r == (std::vector<double>{1.2, 1.0}), boost::test_tools::per_element());
  BOOST_TEST(dz.b_r == (std::vector<double>{2.0, 1.0}), boost::test_tools::per_element());
  BOOST_TEST(dz.m_l == (std::vector<double>{0.9, 1.1}), boost::test_tools::per_element());
  BOOST_TEST(dz.b_l == (std::vector<double>{-1.5, -1.2}), boost::test_tools::per_element());
  BOOST_REQUIRE(sc.actuator.backlash.has_value());
  const hinfcon::BacklashSpec& bl = *sc.actuator.backlash;
  BOOST_TEST(bl.m == (std::vector<double>{1.1, 0.9}), boost::test_tools::per_element());
  BOOST_TEST(bl.b_r == (std::vector<double>{1.0, 0.6}), boost::test_tools::per_element());
  BOOST_TEST(bl.b_l == (std::vector<double>{-0.8, -0.7}), boost::test_tools::per_element());

  const hinfcon::ControllerSpec& c = sc.controller;
  BOOST_TEST(c.Lambda == 5.0);
  BOOST_TEST(c.kappa == 20.0);
  BOOST_TEST(c.alpha == 1.0);
  BOOST_TEST(matrices_near(c.K, 20.0 * identity(2), 0.0));
  BOOST_TEST(matrices_near(c.K_R, 20.0 * identity(2), 0.0));
  BOOST_TEST(matrices_near(c.gamma_hinf1, Eigen::Vector3d(1.5, 2.0, 1.0), 0.0));
  BOOST_TEST(matrices_near(c.gamma_hinf2, Eigen::Vector2d(2.0, 1.0), 0.0));
  BOOST_TEST(matrices_near(c.Gamma1, 2.0 * identity(5), 0.0));
  BOOST_TEST(matrices_near(c.Gamma2, identity(8), 0.0));  // 4n: the dead-zone Φ2
  BOOST_TEST(c.e0 == 0.2);
  BOOST_TEST(matrices_near(c.phi1_hat0, 0.5 * phi, kExact));
  BOOST_TEST(matrices_near(c.phi1_box.lower, 0.25 * phi, kExact));
  BOOST_TEST(matrices_near(c.phi1_box.upper, 4.0 * phi, kExact));
  BOOST_TEST(c.slope_hat0 == 1.0);
  BOOST_TEST(c.mb_hat0 == 0.0);
  BOOST_TEST(matrices_near(c.slope_box, Eigen::Vector2d(0.5, 2.0), 0.0));
  BOOST_TEST(matrices_near(c.mb_r_box, Eigen::Vector2d(0.0, 5.0), 0.0));
  BOOST_TEST(matrices_near(c.mb_l_box, Eigen::Vector2d(-5.0, 0.0), 0.0));

  BOOST_TEST(sc.numerics.T == 20.0);
  BOOST_TEST(sc.numerics.rtol == 1e-8);
  BOOST_TEST(sc.numerics.atol == 1e-10);
  BOOST_TEST(sc.numerics.output_rate == 100.0);
}

// The variant: g = 9.81 along −y, y_d = 0.25 sin(π t / 2), λ_d = −10 N then −15 N.
BOOST_AUTO_TEST_CASE(planar2_wall_vertical_differs_only_where_the_document_says) {
  const Scenario v = hinfcon::load_scenario("planar2-wall-vertical");
  const Scenario h = hinfcon::load_scenario("planar2-wall");
  BOOST_TEST(v.source == "builtin:planar2-wall-vertical");
  BOOST_TEST(v.robot.planar2.gx == 0.0);
  BOOST_TEST(v.robot.planar2.gy == -9.81);
  BOOST_TEST(matrices_near(v.robot.planar2.phi(), h.robot.planar2.phi(), 0.0));
  BOOST_TEST(std::abs(v.task.path.omega - kPi / 2) <= kExact);
  BOOST_TEST(v.task.path.amplitude == 0.25);
  BOOST_TEST(v.task.lambda_d.time == (std::vector<double>{0.0, 10.0}),
             boost::test_tools::per_element());
  BOOST_TEST(v.task.lambda_d.value[0][0] == -10.0);
  BOOST_TEST(v.task.lambda_d.value[1][0] == -15.0);
  BOOST_TEST(*v.start.path_parameter == 0.10);
  BOOST_TEST(v.actuator.deadzone->b_l == h.actuator.deadzone->b_l,
             boost::test_tools::per_element());
  BOOST_TEST(matrices_near(v.controller.K, h.controller.K, 0.0));
  BOOST_TEST(matrices_near(v.controller.phi1_box.upper, h.controller.phi1_box.upper, 0.0));
  BOOST_TEST(v.numerics.T == h.numerics.T);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(files)

BOOST_AUTO_TEST_CASE(a_file_is_named_by_its_stem) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path path = dir / "hinfcon-test-my-wall.toml";
  {
    std::ofstream out(path);
    out << kBase;
  }
  const Scenario sc = hinfcon::load_scenario(path.string());
  std::filesystem::remove(path);
  BOOST_TEST(sc.name == "hinfcon-test-my-wall");
  BOOST_TEST(sc.source == path.string());
  BOOST_TEST(sc.text == kBase);
}

BOOST_AUTO_TEST_CASE(a_missing_file_is_a_config_error) {
  const std::string path = "/nonexistent/hinfcon/none.toml";
  try {
    hinfcon::load_scenario(path);
    BOOST_ERROR("missing file accepted");
  } catch (const ConfigError& e) {
    BOOST_TEST(std::string(e.what()).rfind("cannot read scenario file " + path + ": ", 0) == 0u);
  }
}

BOOST_AUTO_TEST_CASE(the_small_base_is_valid_and_fills_the_defaults) {
  const Scenario sc = parse(kBase);
  BOOST_TEST(sc.name == "bad");
  BOOST_TEST(sc.source == "bad.toml");
  BOOST_TEST(sc.task.path.phase == 0.0);
  BOOST_TEST(sc.controller.Lambda == 5.0);
  BOOST_TEST(sc.controller.e0 == 0.2);
  BOOST_TEST(sc.controller.ct_kp == 100.0);
  BOOST_TEST(matrices_near(sc.controller.phi1_hat0, 0.5 * sc.robot.planar2.phi(), 0.0));
  BOOST_TEST(matrices_near(sc.controller.phi1_box.upper, 4.0 * sc.robot.planar2.phi(), 0.0));
  BOOST_TEST(sc.numerics.T == 20.0);
  BOOST_TEST(sc.numerics.output_rate == 100.0);
}

BOOST_AUTO_TEST_CASE(a_circle_constraint_is_read) {
  Edit e = replace("type = \"line\"", "type = \"circle\"");
  e.text.replace(e.text.find("point = [1.2, 0.0]"), 18, "centre = [0.0, 0.0]");
  e.text.replace(e.text.find("normal = [1.0, 0.0]"), 19, "radius = 1.5");
  const Scenario sc = parse(e.text);
  BOOST_TEST(sc.constraint.type == "circle");
  BOOST_TEST(sc.constraint.radius == 1.5);
  BOOST_TEST(matrices_near(sc.constraint.centre, Eigen::Vector2d::Zero(), 0.0));

  Edit zero = e;
  zero.text.replace(zero.text.find("radius = 1.5"), 12, "radius = 0.0");
  expect_error(zero.text, 13, "constraint.radius", "must be positive, got 0");
  Edit line_key = e;
  line_key.text.replace(line_key.text.find("radius = 1.5"), 12, "normal = [1.0, 0.0]");
  expect_error(line_key.text, 13, "constraint.normal", "unknown key");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(bad_files)

BOOST_AUTO_TEST_CASE(toml_syntax_error) {
  expect_error(replace("l = [1.0, 1.0]", "l = [1.0 1.0]"), "TOML syntax", "(column ");
}

BOOST_AUTO_TEST_CASE(unknown_keys) {
  expect_error(insert_after("gravity = [0.0, 0.0]", "mass = 2.0"), "robot.mass",
               "unknown key (allowed here: type, l, lc, m, I, gravity)");
  expect_error(insert_after("Gamma2 = 1.0", "[extras]"), "extras", "unknown key");
  expect_error(replace("path = { offset = 0.0, amplitude = 0.25, omega = 3.0 }",
                       "path = { offset = 0.0, amplitude = 0.25, omega = 3.0, freq = 1.0 }"),
               "task.path.freq", "unknown key");
  expect_error(insert_after("Gamma2 = 1.0", "gamma = 1.0"), "controller.gamma", "unknown key");
  expect_error(insert_after("b_l = [-0.8, -0.7]", "[actuator.friction]"), "actuator.friction",
               "unknown key");
  expect_error(insert_after("normal = [1.0, 0.0]", "radius = 1.0"), "constraint.radius",
               "unknown key");
  expect_error(insert_after("b_l = [-1.5, -1.2]", "m = [1.0, 1.0]"), "actuator.deadzone.m",
               "unknown key");
}

BOOST_AUTO_TEST_CASE(wrong_types) {
  expect_error(replace("l = [1.0, 1.0]", "l = \"long\""), "robot.l",
               "expected an array, got a string");
  expect_error(replace("l = [1.0, 1.0]", "l = [1.0, \"1\"]"), "robot.l",
               "expected a number, got a string");
  expect_error(replace("type = \"planar2\"", "type = 2"), "robot.type",
               "expected a string, got an integer");
  expect_error(replace("elbow = 1", "elbow = 1.0"), "task.elbow",
               "expected an integer, got a floating-point number");
  expect_error(insert_after("path_parameter = 0.1", "project = 1"), "start.project",
               "expected true or false, got an integer");
  expect_error(replace("theta1 = [1]", "theta1 = [\"1\"]"), "constraint.theta1",
               "expected 1-based joint indices, got a string");
  expect_error(replace("K = 20.0", "K = \"big\""), "controller.K",
               "expected a positive number (times the identity) or a 2x2 matrix, got a string");
  expect_error("numerics = 1\n" + kBase, 1, "numerics", "expected a table, got an integer");
  expect_error(insert_after("Gamma2 = 1.0", "e0 = nan"), "controller.e0",
               "expected a finite number, got nan");
}

BOOST_AUTO_TEST_CASE(wrong_sizes) {
  expect_error(replace("l = [1.0, 1.0]", "l = [1.0, 1.0, 1.0]"), "robot.l",
               "robot.l: expected 2 values, got 3");
  expect_error(replace("b_r = [2.0, 1.0]", "b_r = [2.0]"), "actuator.deadzone.b_r",
               "expected 2 values, got 1");
  expect_error(replace("gamma_hinf1 = [1.5, 2.0, 1.0]", "gamma_hinf1 = [1.5, 2.0]"),
               "controller.gamma_hinf1", "expected 3 values, got 2");
  expect_error(replace("path_parameter = 0.1", "theta = [0.5, 0.5, 0.5]"), "start.theta",
               "expected 2 values, got 3");
}

BOOST_AUTO_TEST_CASE(missing_values) {
  expect_error(erase_line("m = [1.0, 1.0]"), 2, "robot.m", "missing required value");
  expect_error(erase_line("K = 20.0"), 35, "controller.K", "missing required value");
  expect_error(erase_line("Gamma2 = 1.0"), 35, "controller.Gamma2", "missing required value");
  expect_error(replace("path = { offset = 0.0, amplitude = 0.25, omega = 3.0 }",
                       "path = { offset = 0.0, amplitude = 0.25 }"),
               "task.path.omega", "missing required value");
  std::string no_start = erase_line("[start]");
  no_start.erase(no_start.find("path_parameter = 0.1\n"), 21);
  expect_error(no_start, 1, "start", "missing required table [start]");
  expect_error(erase_line("path_parameter = 0.1"), 21, "start",
               "missing start.path_parameter or start.theta");
}

BOOST_AUTO_TEST_CASE(impossible_robots) {
  expect_error(replace("m = [1.0, 1.0]", "m = [-1.0, 1.0]"), "robot.m",
               "masses must be positive, got -1 (link 1)");
  expect_error(replace("l = [1.0, 1.0]", "l = [1.0, 0.0]"), "robot.l",
               "link lengths must be positive, got 0 (link 2)");
  expect_error(replace("lc = [0.5, 0.5]", "lc = [0.5, 1.5]"), "robot.lc",
               "0 <= lc <= l = 1, got 1.5 (link 2)");
  expect_error(replace("lc = [0.5, 0.5]", "lc = [-0.1, 0.5]"), "robot.lc", "got -0.1 (link 1)");
  expect_error(replace("I = [0.1, 0.1]", "I = [0.1, 0.0]"), "robot.I",
               "inertias must be positive (M(theta) positive definite), got 0 (link 2)");
  expect_error(replace("type = \"planar2\"", "type = \"scara\""), "robot.type",
               "unknown robot type \"scara\"");
}

BOOST_AUTO_TEST_CASE(bad_constraints) {
  expect_error(replace("normal = [1.0, 0.0]", "normal = [0.0, 0.0]"), "constraint.normal",
               "must be non-zero");
  expect_error(replace("type = \"line\"", "type = \"cone\""), "constraint.type",
               "unknown constraint type \"cone\" (known: line, circle, plane, sphere)");
  expect_error(replace("type = \"line\"", "type = \"plane\""), "constraint.type",
               "a plane needs a spatial robot");
  expect_error(replace("theta1 = [1]", "theta1 = [3]"), "constraint.theta1",
               "joint index 3 out of range 1..2");
  expect_error(replace("theta1 = [1]", "theta1 = [0]"), "constraint.theta1",
               "joint index 0 out of range 1..2");
  expect_error(replace("theta1 = [1]", "theta1 = [1, 1]"), "constraint.theta1",
               "joint index 1 is listed twice");
  expect_error(replace("theta1 = [1]", "theta1 = [1, 2]"), "constraint.theta1",
               "expected 1 independent joint(s) (n = 2 joints, m = 1 constraint), got 2");
}

BOOST_AUTO_TEST_CASE(bad_tasks) {
  expect_error(replace("elbow = 1", "elbow = 0"), "task.elbow", "must be 1 or -1, got 0");
  const std::string lambda = "lambda_d = [[0.0, -5.0], [10.0, -8.0]]";
  expect_error(replace(lambda, "lambda_d = [[1.0, -5.0], [10.0, -8.0]]"), "task.lambda_d",
               "the first time must be 0, got 1");
  expect_error(replace(lambda, "lambda_d = [[0.0, -5.0], [0.0, -8.0]]"), "task.lambda_d",
               "times must increase strictly, got 0 after 0");
  expect_error(replace(lambda, "lambda_d = [[0.0, -5.0, 1.0]]"), "task.lambda_d",
               "expected 2 values, got 3");
  expect_error(replace(lambda, "lambda_d = []"), "task.lambda_d", "at least one row");
  // Each row reports its own line.
  const Edit multi = replace(lambda, "lambda_d = [[0.0, -5.0],\n  [-1.0, -8.0]]");
  expect_error(multi.text, multi.line + 1, "task.lambda_d", "got -1 after 0");
}

BOOST_AUTO_TEST_CASE(a_start_off_the_constraint_needs_project) {
  const Edit off = replace("path_parameter = 0.1", "theta = [0.0, 0.0]");
  expect_error(off, "start.theta", "is off the constraint: |Psi| = 0.8 > 1e-09");
  expect_error(off, "start.theta", "set start.project = true");
  const Scenario sc =
      parse(replace("path_parameter = 0.1", "theta = [0.3, 1.0]\nproject = true").text);
  BOOST_TEST(sc.start.project);
  BOOST_TEST(matrices_near(*sc.start.theta, Eigen::Vector2d(0.3, 1.0), 0.0));  // as written
  expect_error(insert_after("path_parameter = 0.1", "theta = [0.0, 0.0]"), "start.theta",
               "either start.path_parameter or start.theta, not both");
}

BOOST_AUTO_TEST_CASE(a_singular_J2_at_the_start_is_refused) {
  // θ2 independent: J2 = ∂x/∂θ1 = −y, which vanishes at the start y = 0.
  Edit e = replace("theta1 = [1]", "theta1 = [2]");
  e.text.replace(e.text.find("path_parameter = 0.1"), 20, "path_parameter = 0.0");
  expect_error(e, "constraint.theta1", "J2 is singular at the start");
  e.text.replace(e.text.find("path_parameter = 0.0"), 20, "path_parameter = 0.1");
  BOOST_CHECK_NO_THROW(parse(e.text));
}

BOOST_AUTO_TEST_CASE(an_unreachable_path_is_refused) {
  // y = 2 sin(3 t) leaves reach |y| <= 1.6 first at the sample t = 0.31 s.
  expect_error(replace("path = { offset = 0.0, amplitude = 0.25, omega = 3.0 }",
                       "path = { offset = 0.0, amplitude = 2.0, omega = 3.0 }"),
               "task.path", "leaves the workspace at t = 0.31 s");
  expect_error(replace("path_parameter = 0.1", "path_parameter = 1.7"), "start.path_parameter",
               "start at s = 1.7: the point (1.2, 1.7)");
}

BOOST_AUTO_TEST_CASE(bad_actuators) {
  expect_error(replace("b_l = [-1.5, -1.2]", "b_l = [-1.5, 0.0]"), "actuator.deadzone.b_l",
               "must be negative (b_l < 0 < b_r), got 0 (joint 2)");
  expect_error(replace("b_r = [2.0, 1.0]", "b_r = [-2.0, 1.0]"), "actuator.deadzone.b_r",
               "must be positive (b_l < 0 < b_r), got -2 (joint 1)");
  expect_error(replace("m_l = [0.9, 1.1]", "m_l = [0.9, 0.0]"), "actuator.deadzone.m_l",
               "slopes must be positive, got 0 (entry 2)");
  expect_error(replace("m = [1.1, 0.9]", "m = [-1.1, 0.9]"), "actuator.backlash.m",
               "slopes must be positive, got -1.1 (entry 1)");
  expect_error(replace("b_l = [-0.8, -0.7]", "b_l = [0.8, -0.7]"), "actuator.backlash.b_l",
               "must be negative (b_l < 0 < b_r), got 0.8 (joint 1)");
  expect_error(replace("b_r = [1.0, 0.6]", "b_r = [1.0, 0.0]"), "actuator.backlash.b_r",
               "must be positive (b_l < 0 < b_r), got 0 (joint 2)");
}

BOOST_AUTO_TEST_CASE(bad_boxes_and_estimates) {
  const std::string last = "Gamma2 = 1.0";
  expect_error(insert_after(last, "slope_box = [2.0, 0.5]"), "controller.slope_box",
               "lower < upper, got [2, 0.5]");
  expect_error(insert_after(last, "slope_box = [0.0, 2.0]"), "controller.slope_box",
               "slope estimates must stay positive");
  expect_error(insert_after(last, "slope_hat0 = 3.0"), "controller.slope_hat0",
               "initial estimate 3 lies outside controller.slope_box = [0.5, 2]");
  expect_error(insert_after(last, "mb_hat0 = 1.0"), "controller.mb_hat0",
               "initial estimate 1 lies outside controller.mb_l_box = [-5, 0]");
  expect_error(insert_after(last, "mb_r_box = [1.0, 5.0]"), "controller.mb_r_box",
               "initial estimate 0 lies outside controller.mb_r_box = [1, 5]");
  expect_error(insert_after(last, "phi1_hat0_scale = 5.0"), "controller.phi1_hat0_scale",
               "Phi1_hat(0) = ");
  expect_error(insert_after(last, "phi1_box_scale = [4.0, 0.25]"), "controller.phi1_box_scale",
               "lower < upper");
  expect_error(insert_after(last, "phi1_hat0 = [1.0, 1.0, 1.0, 1.0, 9.0]"), "controller.phi1_hat0",
               "(component 5)");
  expect_error(insert_after(last, "phi1_hat0 = [1.0, 1.0, 1.0, 1.0]"), "controller.phi1_hat0",
               "expected 5 values, got 4");
  expect_error(
      insert_after(last, "phi1_box = { lower = [1, 1, 1, 1, 1], upper = [2, 2, 2, 2, 0] }"),
      "controller.phi1_box", "lower < upper, got [1, 0] (component 5)");
  expect_error(insert_after(last, "phi1_box = { lower = [1, 1, 1, 1, 1], upper = [2, 2, 2, 2] }"),
               "controller.phi1_box.upper", "expected 5 values, got 4");
  expect_error(insert_after(last, "phi1_box = { lower = [1, 1, 1, 1, 1], high = [2, 2, 2, 2, 2] }"),
               "controller.phi1_box.high", "unknown key");
  Edit both = insert_after(last, "phi1_box_scale = [0.25, 4.0]");
  both.text += "phi1_box = { lower = [0, 0, 0, 0, 0], upper = [2, 2, 2, 2, 2] }\n";
  expect_error(both.text, both.line + 1, "controller.phi1_box", "not both");

  // Estimates on a face are inside; absolute boxes and estimates are taken as written.
  Edit ok = insert_after(last, "phi1_box = { lower = [1, 0, 0, 1, 0], upper = [2, 2, 2, 2, 2] }");
  ok.text += "phi1_hat0 = [1.0, 2.0, 0.5, 1.5, 0.0]\nmb_hat0 = 0.0\n";
  const Scenario sc = parse(ok.text);
  Eigen::Matrix<double, 5, 1> hat0;
  hat0 << 1.0, 2.0, 0.5, 1.5, 0.0;
  BOOST_TEST(matrices_near(sc.controller.phi1_hat0, hat0, 0.0));
  BOOST_TEST(matrices_near(sc.controller.phi1_box.lower.head<2>(), Eigen::Vector2d(1, 0), 0.0));
}

// Issue 18: numbers that were accepted and not used, or blamed on another field.
BOOST_AUTO_TEST_CASE(numerics_within_what_the_integrator_can_honour) {
  expect_error(kBase + "[numerics]\nrtol = 1e-300\n", 43, "numerics.rtol",
               "must be in [1e-14, 0.1], got 1e-300");
  expect_error(kBase + "[numerics]\nrtol = 1e308\n", 43, "numerics.rtol", "got 1e+308");
  expect_error(kBase + "[numerics]\natol = 1e-300\n", 43, "numerics.atol",
               "must be in [1e-20, 1], got 1e-300");
  expect_error(kBase + "[numerics]\noutput_rate = 1e308\n", 43, "numerics.output_rate",
               "must be in (0, 1e+05] samples/s, got 1e+308");
  expect_error(kBase + "[numerics]\nT = 1e9\n", 43, "numerics.T",
               "must be in (0, 1e+06] s, got 1e+09");
  expect_error(kBase + "[numerics]\nT = 1e5\n", 43, "numerics.T",
               "records 1e+07 samples, more than the 2e+06");
  expect_error(kBase + "[numerics]\nTs = 1e-300\n", 43, "numerics.Ts",
               "must be in [1e-06, 10] s, got 1e-300");
  expect_error(kBase + "[numerics]\nsensor_bandwidth = 1e308\n", 43, "numerics.sensor_bandwidth",
               "must be in (0, 1e+07] rad/s");
}

BOOST_AUTO_TEST_CASE(an_overflowing_robot_is_the_robots_fault) {
  expect_error(replace("m = [1.0, 1.0]", "m = [1e308, 1.0]"), "robot.m",
               "must be in (0, 1e+06] kg, got 1e+308 (link 1)");
  expect_error(replace("l = [1.0, 1.0]", "l = [1.0, 1e200]"), "robot.l",
               "must be in (0, 1000] m, got 1e+200 (link 2)");
}

BOOST_AUTO_TEST_CASE(bad_controller_and_numerics_values) {
  expect_error(insert_after("Gamma2 = 1.0", "Lambda = 0.0"), "controller.Lambda",
               "must be positive, got 0");
  expect_error(replace("gamma_hinf2 = [2.0, 1.0]", "gamma_hinf2 = [2.0, -1.0]"),
               "controller.gamma_hinf2", "attenuation levels must be positive, got -1 (entry 2)");
  expect_error(replace("Gamma1 = 2.0", "Gamma1 = -2.0"), "controller.Gamma1",
               "a scalar gain must be positive, got -2");
  expect_error(kBase + "[numerics]\nT = 0.0\n", 43, "numerics.T",
               "must be in (0, 1e+06] s, got 0");
  expect_error(kBase + "[numerics]\nrtol = -1e-8\n", 43, "numerics.rtol",
               "must be in [1e-14, 0.1], got -1e-08");
  expect_error(kBase + "[numerics]\ndt = 1e-3\n", 43, "numerics.dt", "unknown key");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(gains)

BOOST_AUTO_TEST_CASE(a_scalar_or_a_matrix_gain) {
  BOOST_TEST(matrices_near(parse(kBase).controller.K, 20.0 * identity(2), 0.0));
  const Scenario m = parse(replace("K = 20.0", "K = [[20.0, 0.0], [0.0, 20.0]]").text);
  BOOST_TEST(matrices_near(m.controller.K, 20.0 * identity(2), 0.0));
  const Scenario full = parse(replace("K_R = 20.0", "K_R = [[4.0, 1.0], [1.0, 3.0]]").text);
  Eigen::Matrix2d KR;
  KR << 4.0, 1.0, 1.0, 3.0;
  BOOST_TEST(matrices_near(full.controller.K_R, KR, 0.0));
}

BOOST_AUTO_TEST_CASE(a_matrix_gain_must_be_symmetric_positive_definite_and_square) {
  expect_error(replace("K = 20.0", "K = [[20.0, 1.0], [0.0, 20.0]]"), "controller.K",
               "matrix must be symmetric, got (1,2) = 1 but (2,1) = 0");
  expect_error(replace("K = 20.0", "K = [[1.0, 2.0], [2.0, 1.0]]"), "controller.K",
               "matrix must be positive definite, got smallest eigenvalue -1");
  expect_error(replace("K_R = 20.0", "K_R = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0, 0, 1]]"),
               "controller.K_R", "expected a 2x2 matrix, got 3 rows");
  expect_error(replace("K_R = 20.0", "K_R = [[1.0, 0.0], [0.0]]"), "controller.K_R",
               "expected 2 values, got 1");
  expect_error(replace("K_R = 20.0", "K_R = [1.0, 0.0]"), "controller.K_R",
               "row 1 is a floating-point number");
  expect_error(replace("K_R = 20.0", "K_R = -20.0"), "controller.K_R",
               "a scalar gain must be positive, got -20");
}

// Gamma2 adapts Φ2: 4n entries with a dead-zone, 3n with a backlash only.
BOOST_AUTO_TEST_CASE(gamma_sizes_follow_the_parameter_vectors) {
  const Scenario sc = parse(kBase);
  BOOST_TEST(matrices_near(sc.controller.Gamma1, 2.0 * identity(5), 0.0));
  BOOST_TEST(matrices_near(sc.controller.Gamma2, identity(8), 0.0));
  std::string backlash_only = kBase;
  const size_t b = backlash_only.find("[actuator.deadzone]");
  backlash_only.erase(b, backlash_only.find("[actuator.backlash]") - b);
  BOOST_TEST(matrices_near(parse(backlash_only).controller.Gamma2, identity(6), 0.0));
  expect_error(replace("Gamma1 = 2.0", "Gamma1 = [[2.0, 0.0], [0.0, 2.0]]"), "controller.Gamma1",
               "expected a 5x5 matrix, got 2 rows");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(phi2_hat0_from_a_fit_fragment_is_read_and_sized) {
  // The key `hinfcon fit … --toml-fragment` writes: 4 values per joint for the dead-zone (56).
  std::string text = hinfcon::builtin_scenario_text("planar2-wall");
  const std::string anchor = "[controller]\n";
  text.replace(text.find(anchor), anchor.size(),
               anchor + "phi2_hat0 = [1.2, -2.4, 0.9, 1.35, 1.0, -1.0, 1.1, 1.32]\n");
  const hinfcon::Scenario sc = hinfcon::parse_scenario(text, "frag.toml", "frag");
  BOOST_TEST(sc.controller.phi2_hat0.size() == 8);
  BOOST_TEST(sc.controller.phi2_hat0[1] == -2.4);
  std::string bad = hinfcon::builtin_scenario_text("planar2-wall");
  bad.replace(bad.find(anchor), anchor.size(), anchor + "phi2_hat0 = [1.0, 2.0]\n");
  BOOST_CHECK_EXCEPTION(hinfcon::parse_scenario(bad, "frag.toml", "frag"), hinfcon::ConfigError,
                        [](const hinfcon::ConfigError& e) {
                          const std::string w = e.what();
                          return w.find("frag.toml:") == 0 &&
                                 w.find("controller.phi2_hat0") != std::string::npos &&
                                 w.find("got 2") != std::string::npos;
                        });
}
