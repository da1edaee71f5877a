#define BOOST_TEST_MODULE inspect
// `hinfcon inspect` (issue 20): the report against independent values — the two-link arm's
// textbook inertia matrix and Coriolis matrix (Slotine & Li, Applied Nonlinear Control, §9.1, with
// the end effector's offset angle 0), J against central differences of Ψ, the identities JL = 0,
// Ω1ᵀΦ1 = M a + C b + G and the skew symmetry of Ṁ − 2C on a chain — and the robot-only file.
// Issue 20, item 5: the robot files of lib/robots/ — the PUMA 560 as published (Corke &
// Armstrong-Hélouvry) against the numbers of Corke's Robotics Toolbox, loaded with its warnings;
// the Slotine–Li two-link arm (Example 9.1) against its closed-form H(q) — and the refusal where
// M(q) is not positive definite.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hinfcon/analysis/inspect/inspect.h"
#include "hinfcon/common/error.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
namespace tt = boost::test_tools;

namespace {

struct Loaded {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const Constraint> constraint;
};

Loaded load(const std::string& name) {
  const RobotFile f = load_robot_file(name);
  Loaded l;
  l.robot = build_robot(f.robot);
  if (f.constraint) l.constraint = build_constraint(*f.constraint, l.robot);
  return l;
}

std::string robot_file(const std::string& stem) {
  return (std::filesystem::path(HINFCON_SOURCE_DIR) / "lib" / "robots" / (stem + ".toml")).string();
}

// The number of entries of `lines` that contain every fragment.
int count_lines(const std::vector<std::string>& lines, std::initializer_list<const char*> fragments) {
  return static_cast<int>(std::count_if(lines.begin(), lines.end(), [&](const std::string& l) {
    return std::all_of(fragments.begin(), fragments.end(),
                       [&](const char* f) { return l.find(f) != std::string::npos; });
  }));
}

// Writes `text` to a scratch file and returns its path.
std::string scratch_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "hinfcon_inspect_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

BOOST_AUTO_TEST_CASE(two_link_matrices_are_the_textbook_ones) {
  const Loaded l = load("planar2-wall");  // l1 = 1, lc = 0.5, m = 1, I = 1/12, no gravity
  Vec q(2), qd(2);
  q << 0.4, 1.1;
  qd << -0.7, 0.9;
  const inspect::InspectReport r = inspect::inspect(*l.robot, l.constraint.get(), q, qd);
  const double m1 = 1, m2 = 1, l1 = 1, lc1 = 0.5, lc2 = 0.5, I1 = 1.0 / 12, I2 = 1.0 / 12;
  const double c2 = std::cos(q[1]), h = -m2 * l1 * lc2 * std::sin(q[1]);
  BOOST_TEST(r.M(0, 0) == m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I2,
             tt::tolerance(1e-13));
  BOOST_TEST(r.M(0, 1) == m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2, tt::tolerance(1e-13));
  BOOST_TEST(r.M(1, 1) == m2 * lc2 * lc2 + I2, tt::tolerance(1e-13));
  BOOST_TEST(r.C(0, 0) == h * qd[1], tt::tolerance(1e-13));
  BOOST_TEST(r.C(0, 1) == h * (qd[0] + qd[1]), tt::tolerance(1e-13));
  BOOST_TEST(r.C(1, 0) == -h * qd[0], tt::tolerance(1e-13));
  BOOST_TEST(std::abs(r.C(1, 1)) < 1e-15);
  BOOST_TEST(r.M_eigenvalues.minCoeff() > 0.0);
  BOOST_TEST(r.regressor_residual < 1e-14);  // an identity: rounding
  // central differences with a 1e-5 rad step: truncation ~1e-10 relative
  BOOST_TEST(r.skew_residual < 1e-8);
  BOOST_TEST(r.base.rank == 3);  // G = 0 in the horizontal plane: m1 lc1 + m2 l1, m2 lc2 drop
}

BOOST_AUTO_TEST_CASE(constraint_view_matches_central_differences_and_L_spans_the_null_space) {
  for (const char* name : {"planar2-wall", "planar3-wall"}) {
    BOOST_TEST_CONTEXT(name) {
      const Loaded l = load(name);
      const int n = l.robot->dof();
      Vec q = Vec::LinSpaced(n, 0.2, 0.9), qd = Vec::Constant(n, 0.3);
      const inspect::InspectReport r = inspect::inspect(*l.robot, l.constraint.get(), q, qd);
      BOOST_REQUIRE(r.constraint.has_value());
      const double step = 1e-6;
      for (int k = 0; k < n; ++k) {
        Vec qp = q, qm = q;
        qp[k] += step;
        qm[k] -= step;
        VecC pp, pm;
        MatCN J;
        l.constraint->value_and_jacobian(qp, pp, J);
        l.constraint->value_and_jacobian(qm, pm, J);
        // central differences: O(step²) truncation plus rounding ~1e-16/step
        BOOST_TEST(r.constraint->J(0, k) == (pp[0] - pm[0]) / (2 * step), tt::tolerance(1e-8));
      }
      BOOST_TEST(r.constraint->JL_norm < 1e-14);
      BOOST_TEST(r.constraint->L.cols() == n - 1);
      BOOST_TEST(r.constraint->J2_singular_values.size() == 1);
      BOOST_TEST(r.regressor_residual < 1e-12);
      BOOST_TEST(r.skew_residual < 1e-8);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_robot_file_needs_only_the_robot) {
  const auto dir = std::filesystem::temp_directory_path() / "hinfcon_inspect_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "arm.toml";
  {
    std::ofstream out(path);
    out << "[robot]\ntype = \"builtin\"\nname = \"planar3\"\n";
  }
  const RobotFile f = load_robot_file(path.string());
  BOOST_TEST(!f.constraint.has_value());
  const std::shared_ptr<const RobotModel> robot = build_robot(f.robot);
  BOOST_TEST(robot->dof() == 3);
  const inspect::InspectReport r =
      inspect::inspect(*robot, nullptr, Vec::Constant(3, 0.1), Vec::Constant(3, 0.2));
  BOOST_TEST(!r.constraint.has_value());
  BOOST_TEST(inspect::inspect_json(r).find("\"M_eigenvalues\"") != std::string::npos);
  BOOST_CHECK_THROW(inspect::inspect(*robot, nullptr, Vec::Constant(2, 0.1), Vec::Constant(3, 0.2)),
                    ConfigError);
  Vec bad = Vec::Constant(3, 0.1);
  bad[1] = NAN;
  BOOST_CHECK_THROW(inspect::inspect(*robot, nullptr, bad, Vec::Constant(3, 0.2)), ConfigError);
  {
    std::ofstream out(path);
    out << "[constraint]\ntype = \"line\"\n";
  }
  BOOST_CHECK_THROW(load_robot_file(path.string()), ConfigError);  // no [robot]
  std::filesystem::remove_all(dir);
}

// The toolbox's figures are printed to 4 decimals: each is within 5e-5 of the exact value of its
// model. Both models evaluate the same rigid-body equations in double precision, so the only
// difference left is that rounding of the printed figure.
constexpr double kPrinted4 = 5e-5 + 1e-9;

BOOST_AUTO_TEST_CASE(puma560_as_published_gives_the_toolbox_gravity_load) {
  const Loaded l = load(robot_file("puma560"));
  BOOST_TEST(l.robot->dof() == 6);
  BOOST_TEST(l.robot->name() == "puma560-corke");
  Vec qn(6);
  qn << 0.0, kPi / 4, kPi, 0.0, kPi / 4, 0.0;  // the toolbox's nominal pose qn
  const inspect::InspectReport r = inspect::inspect(*l.robot, nullptr, qn, Vec::Zero(6));
  // robotics-toolbox-python tests/test_DHRobot.py, test_rne: rne(qn, 0, 0) = gravload(qn).
  const double published[6] = {0.0, 31.6399, 6.0351, 0.0, 0.0283, 0.0};
  for (int k = 0; k < 6; ++k) {
    BOOST_TEST_CONTEXT("joint " << k + 1 << ": G = " << r.G[k] << ", published " << published[k]) {
      BOOST_TEST(std::abs(r.G[k] - published[k]) <= kPrinted4);
    }
  }
  BOOST_TEST(r.M_eigenvalues.minCoeff() > 0.0);
  BOOST_TEST(r.regressor_residual < 1e-13);  // an identity: rounding

  // robotics-toolbox-matlab unit_test/SerialLinkTest.m, Test_gravload and Test_inertia, at two
  // other poses (the same p560 model). The toolbox's inertia() adds the motor armature Jm G² of
  // mdl_puma560.m to the diagonal, which the rigid-body M of (8) leaves out (lib/robots/puma560.toml):
  // it is subtracted here.
  const double armature[6] = {200e-6 * 62.6111 * 62.6111, 200e-6 * 107.815 * 107.815,
                              200e-6 * 53.7063 * 53.7063, 33e-6 * 76.0364 * 76.0364,
                              33e-6 * 71.923 * 71.923,    33e-6 * 76.686 * 76.686};
  Vec q1(6), q2(6);
  q1 << 0.0, kPi / 4, -kPi, 1.0, kPi / 4, 0.0;
  q2 << 0.0, kPi / 2, -kPi, 1.0, kPi / 2, 0.0;
  const double G1[6] = {0.0, 31.6334, 6.0286, -0.0119, 0.0218, 0.0};
  const double G2[6] = {0.0, 7.7198, 8.7439, -0.0238, 0.0, 0.0};
  const double M1[6][6] = {{3.6591, -0.4042, 0.1013, -0.0021, -0.0015, -0.0000},
                           {-0.4042, 4.4128, 0.3504, -0.0008, 0.0017, 0.0000},
                           {0.1013, 0.3504, 0.9377, -0.0008, 0.0008, 0.0000},
                           {-0.0021, -0.0008, -0.0008, 0.1925, 0.0000, 0.0000},
                           {-0.0015, 0.0017, 0.0008, 0.0000, 0.1713, 0.0000},
                           {-0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941}};
  Vec G;
  Mat M;
  l.robot->gravity(q1, G);
  for (int k = 0; k < 6; ++k) BOOST_TEST(std::abs(G[k] - G1[k]) <= kPrinted4, "G(q1)_" << k + 1);
  l.robot->gravity(q2, G);
  for (int k = 0; k < 6; ++k) BOOST_TEST(std::abs(G[k] - G2[k]) <= kPrinted4, "G(q2)_" << k + 1);
  l.robot->mass_matrix(q1, M);
  // The armature terms are exact products of the file's numbers; the printed M1 carries 5e-5.
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const double toolbox = M1[i][j] - (i == j ? armature[i] : 0.0);
      BOOST_TEST(std::abs(M(i, j) - toolbox) <= kPrinted4,
                 "M(q1)_" << i + 1 << j + 1 << " = " << M(i, j) << ", toolbox " << toolbox);
    }
}

BOOST_AUTO_TEST_CASE(puma560_as_published_is_loaded_with_its_warnings) {
  // Link 1: massless (Armstrong found no mass) with I_yy = 0.35 kg m² and I_xx = I_zz = 0; link 3:
  // 0.0125 + 0.066 < 0.086 kg m². Each violation one line, naming the link; no other link warns.
  const Loaded l = load(robot_file("puma560"));
  const std::vector<std::string>& w = l.robot->warnings();
  for (const std::string& line : w) BOOST_TEST_MESSAGE(line);
  BOOST_TEST(w.size() == 5u);
  BOOST_TEST(count_lines(w, {"joint 1 (joint1) link: massless link (mass 0 kg)"}) == 1);
  BOOST_TEST(count_lines(w, {"joint 1 (joint1) link: massless link with a non-zero inertia",
                             "0, 0, 0.35"}) == 1);
  BOOST_TEST(count_lines(w, {"joint 1 (joint1) link: inertia about the centre of mass is not "
                             "positive definite"}) == 1);
  BOOST_TEST(count_lines(w, {"joint 1 (joint1) link: principal moments 0, 0, 0.35",
                             "triangle inequality"}) == 1);
  BOOST_TEST(count_lines(w, {"joint 3 (joint3) link: principal moments 0.0125, 0.066, 0.086",
                             "break the triangle inequality (0.0125 + 0.066 < 0.086)"}) == 1);
  BOOST_TEST(count_lines(w, {"serial chain puma560-corke: "}) == 5);
  for (const std::string& line : w) BOOST_TEST(line.find('\n') == std::string::npos);
  // The report carries them, in the text and in the JSON.
  Vec qn(6);
  qn << 0.0, kPi / 4, kPi, 0.0, kPi / 4, 0.0;
  const inspect::InspectReport r = inspect::inspect(*l.robot, nullptr, qn, Vec::Zero(6));
  BOOST_TEST(r.warnings == w);
  const std::string text = inspect::inspect_text(r);
  for (const std::string& line : w)
    BOOST_TEST(text.find("warning: " + line + "\n") != std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(inspect::inspect_json(r));
  BOOST_TEST(j.at("warnings").get<std::vector<std::string>>() == w);
}

BOOST_AUTO_TEST_CASE(slotine_li_two_link_arm_has_the_textbook_inertia_matrix) {
  const Loaded l = load(robot_file("slotine-li-two-link"));
  BOOST_TEST(l.robot->warnings().empty());  // a physically consistent table
  // Applied Nonlinear Control, Example 9.1 (the numbers as lib/robots/slotine-li-two-link.toml
  // states them).
  const double m1 = 1, l1 = 1, me = 2, de = 30 * kPi / 180, I1 = 0.12, lc1 = 0.5, Ie = 0.25,
               lce = 0.6;
  const double a1 = I1 + m1 * lc1 * lc1 + Ie + me * lce * lce + me * l1 * l1;
  const double a2 = Ie + me * lce * lce;
  const double a3 = me * l1 * lce * std::cos(de), a4 = me * l1 * lce * std::sin(de);
  // The a's to the digits the book prints them (3.34, 0.97, 1.04, 0.6): half a unit of 0.01.
  BOOST_TEST(std::abs(a1 - 3.34) <= 0.005);
  BOOST_TEST(std::abs(a2 - 0.97) <= 0.005);
  BOOST_TEST(std::abs(a3 - 1.04) <= 0.005);
  BOOST_TEST(std::abs(a4 - 0.6) <= 0.005);
  // The file's centre of mass is lce (cos δe, −sin δe) to 16 digits (a relative error ≤ 1.1e-16
  // each); the recursions add some ten O(1) products. Rounding stays below 20 ε · a1 ≈ 1.5e-14.
  const double kRounding = 20 * 2.22e-16 * a1;
  for (const double q2v : {0.0, 0.4, 1.3, kPi / 2, 2.5, -1.1, kPi}) {
    Vec q(2), qd(2);
    q << -0.7, q2v;
    qd << 0.8, -1.3;
    const inspect::InspectReport r = inspect::inspect(*l.robot, nullptr, q, qd);
    const double c2 = std::cos(q2v), s2 = std::sin(q2v);
    BOOST_TEST_CONTEXT("q2 = " << q2v) {
      BOOST_TEST(std::abs(r.M(0, 0) - (a1 + 2 * a3 * c2 + 2 * a4 * s2)) <= kRounding);
      BOOST_TEST(std::abs(r.M(0, 1) - (a2 + a3 * c2 + a4 * s2)) <= kRounding);
      BOOST_TEST(std::abs(r.M(1, 0) - (a2 + a3 * c2 + a4 * s2)) <= kRounding);
      BOOST_TEST(std::abs(r.M(1, 1) - a2) <= kRounding);
      // The book's C of the same example, h = a3 sin q2 − a4 cos q2:
      //   C = [−h q̇2, −h (q̇1 + q̇2); h q̇1, 0].
      const double h = a3 * s2 - a4 * c2;
      BOOST_TEST(std::abs(r.C(0, 0) - (-h * qd[1])) <= kRounding * 2);
      BOOST_TEST(std::abs(r.C(0, 1) - (-h * (qd[0] + qd[1]))) <= kRounding * 2);
      BOOST_TEST(std::abs(r.C(1, 0) - h * qd[0]) <= kRounding * 2);
      BOOST_TEST(std::abs(r.C(1, 1)) <= kRounding * 2);
      BOOST_TEST(r.G.norm() <= kRounding);  // horizontal plane
    }
  }
}

BOOST_AUTO_TEST_CASE(a_robot_is_refused_only_where_M_is_not_positive_definite) {
  // Link 2 of a planar arm (frame 2 on joint 2) has m2 = 1 kg at lc2 = 0.5 m and I_zz = −0.24
  // kg m², a physically impossible body: M22 = m2 lc2² + I_zz = ε = 0.01 and with
  // A = I1 + m1 lc1² + m2 l1² = 1.35, b = m2 l1 lc2 = 0.5, det M = ε A − b² cos² q2. So M is
  // positive definite at q2 = π/2 (det = 0.0135) and not at q2 = 0, where
  // M = [2.36, 0.51; 0.51, 0.01] has the eigenvalue (2.37 − √(2.35² + 4·0.51²)) / 2 = −0.0959.
  const std::string path = scratch_file("negative_moment.toml", R"([robot]
type = "dh"
name = "impossible"
convention = "standard"
gravity = [0.0, 0.0, -9.81]
[[robot.links]]
a = 1.0
alpha = 0.0
d = 0.0
mass = 1.0
com = [-0.5, 0.0, 0.0]
inertia = [1e-4, 0.0, 0.0, 0.1, 0.0, 0.1]
[[robot.links]]
a = 0.0
alpha = 0.0
d = 0.0
mass = 1.0
com = [0.5, 0.0, 0.0]
inertia = [1e-4, 0.0, 0.0, 0.24, 0.0, -0.24]
)");
  const Loaded l = load(path);
  BOOST_TEST(count_lines(l.robot->warnings(), {"joint 2 (joint2) link: inertia about the centre "
                                               "of mass is not positive definite"}) == 1);
  Vec q(2), qd(2);
  q << 0.3, kPi / 2;
  qd << 0.1, 0.2;
  const inspect::InspectReport r = inspect::inspect(*l.robot, nullptr, q, qd);
  BOOST_TEST(r.M_eigenvalues.minCoeff() > 0.0);
  BOOST_TEST(r.M(1, 1) == 0.01, tt::tolerance(1e-12));
  q << 0.3, 0.0;
  const double lmin = (2.37 - std::sqrt(2.35 * 2.35 + 4 * 0.51 * 0.51)) / 2;
  BOOST_CHECK_EXCEPTION(inspect::inspect(*l.robot, nullptr, q, qd), ConfigError,
                        [&](const ConfigError& e) {
                          const std::string m = e.what();
                          BOOST_TEST_MESSAGE(m);
                          return m.rfind("inspect: --q: M(theta) of robot impossible is not "
                                         "positive definite at theta = [0.3, 0]: smallest "
                                         "eigenvalue ", 0) == 0 &&
                                 m.find(format_approx(lmin).substr(0, 6)) != std::string::npos &&
                                 m.find('\n') == std::string::npos;
                        });
}

BOOST_AUTO_TEST_CASE(non_finite_and_negative_masses_stay_errors_with_their_line) {
  const std::string good = R"([robot]
type = "dh"
convention = "standard"
gravity = [0.0, 0.0, -9.81]
[[robot.links]]
a = 1.0
alpha = 0.0
d = 0.0
mass = 1.0
com = [-0.5, 0.0, 0.0]
inertia = [1e-4, 0.0, 0.0, 0.1, 0.0, 0.1]
[[robot.links]]
a = 1.0
alpha = 0.0
d = 0.0
mass = MASS
com = [-0.5, 0.0, 0.0]
inertia = [1e-4, 0.0, 0.0, INERTIA, 0.0, 0.1]
)";
  const auto with = [&](const std::string& mass, const std::string& inertia) {
    std::string t = good;
    t.replace(t.find("MASS"), 4, mass);
    t.replace(t.find("INERTIA"), 7, inertia);
    return scratch_file("bad.toml", t);
  };
  const auto expect = [](const std::string& path, const std::string& prefix) {
    BOOST_CHECK_EXCEPTION(load(path), ConfigError, [&](const ConfigError& e) {
      BOOST_TEST_MESSAGE(e.what());
      return std::string(e.what()).find(prefix) != std::string::npos;
    });
  };
  expect(with("-1.0", "0.1"), "bad.toml:16: robot.links[2].mass: must not be negative");
  expect(with("nan", "0.1"), "bad.toml:16: robot.links[2].mass: expected a finite number");
  expect(with("1.0", "inf"), "bad.toml:18: robot.links[2].inertia: expected a finite number");
  BOOST_TEST(load(with("0.0", "0.1")).robot->warnings().size() == 3u);  // massless, I, com
}
