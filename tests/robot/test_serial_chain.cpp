#define BOOST_TEST_MODULE serial_chain
// Generic revolute chains (serial_chain.h): the planar two-link chain against the analytic
// Planar2Arm, C against the Christoffel symbols of M by automatic differentiation, Property 2,
// the regressor identity (8), finite-difference checks of G, M, Jp and J̇p against the forward
// kinematics, built-in robots, argument checks, and no heap allocation inside an evaluation.
#include <ceres/jet.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/robot/christoffel.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/robot/serial_chain.h"

// Every heap allocation of the process passes through malloc/calloc/realloc (operator new and
// Eigen's aligned_malloc included); count them while `g_counting` is set. Sanitizer builds
// intercept malloc themselves, so the count is unavailable there (GCC says so with
// __SANITIZE_ADDRESS__, clang 14 only through __has_feature: its ASan failed at start-up when
// this file defined malloc).
#if defined(__SANITIZE_ADDRESS__)
#define HINFCON_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HINFCON_TEST_ASAN 1
#endif
#endif
#if defined(HINFCON_TEST_ASAN)
constexpr bool kCountingAvailable = false;
static long g_allocations = 0;
static bool g_counting = false;
#else
constexpr bool kCountingAvailable = true;
static long g_allocations = 0;
static bool g_counting = false;
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t s) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}
#endif

namespace hinfcon {
namespace {

using test::kCentralStep;
using test::kCentralTol;
using test::kRoundoff;
using test::matrices_near;
using test::uniform;

Vec random_vec(int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
  return v;
}

// Tolerance relative to the size of the reference.
template <class D>
double scaled(double tol, const Eigen::MatrixBase<D>& ref) {
  return tol * std::max(1.0, ref.cwiseAbs().maxCoeff());
}

// The planar2 reference arm as a standard-DH chain: frame i at the far end of link i, centre of
// mass at (lc − l, 0, 0), in-plane gravity (gx, gy, 0).
DhTable planar2_table(const Planar2Params& p) {
  DhTable t;
  t.name = "planar2-chain";
  const double l[2] = {p.l1, p.l2}, lc[2] = {p.lc1, p.lc2}, m[2] = {p.m1, p.m2},
               I[2] = {p.I1, p.I2};
  for (int i = 0; i < 2; ++i) {
    DhRow r;
    r.a = l[i];
    r.link.mass = m[i];
    r.link.com = Vec3(lc[i] - l[i], 0.0, 0.0);
    r.link.inertia = Vec3(1e-3, I[i], I[i]).asDiagonal();
    t.rows.push_back(r);
  }
  t.gravity = Vec3(p.gx, p.gy, 0.0);
  return t;
}

// A spatial three-joint arm with general inertias (products of inertia, offset centres of mass).
DhTable spatial3_table(DhConvention convention) {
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

// M(θ) of a chain on any scalar, row-major, for christoffel_coriolis and exact Ṁ.
struct ChainMass {
  const SerialChain* chain;
  template <class T>
  void operator()(const T* q, T* M) const {
    const ChainModel<T> m = chain->model().template cast<T>();
    PoseArray<T> X;
    chain_joint_poses(m, q, X);
    MatN<T> Mt(m.n, m.n);
    chain_mass_matrix(m, X, Mt);
    for (int i = 0; i < m.n; ++i)
      for (int j = 0; j < m.n; ++j) M[i * m.n + j] = Mt(i, j);
  }
};

// Ṁ = Σ_k ∂M/∂θ_k θ̇_k exactly, from a dual number seeded with θ̇.
Mat mass_matrix_dot(const SerialChain& chain, const Vec& q, const Vec& qd) {
  using D = ceres::Jet<double, 1>;
  const int n = chain.dof();
  D qe[kMaxDof], Me[kMaxDof * kMaxDof];
  for (int i = 0; i < n; ++i) {
    qe[i] = D(q[i]);
    qe[i].v[0] = qd[i];
  }
  ChainMass{&chain}(static_cast<const D*>(qe), Me);
  Mat Md(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Md(i, j) = Me[i * n + j].v[0];
  return Md;
}

template <int N>
Mat christoffel_of(const SerialChain& chain, const Vec& q, const Vec& qd) {
  double C[N * N];
  christoffel_coriolis<N>(ChainMass{&chain}, q.data(), qd.data(), C);
  Mat out(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) out(i, j) = C[i * N + j];
  return out;
}

// U(θ) = −Σ_i m_i gᵀ (p_i + R_i c_i) from the forward kinematics.
double potential_energy(const SerialChain& chain, const Vec& q) {
  double U = 0.0;
  const SerialChainDescription& d = chain.description();
  for (int i = 0; i < chain.dof(); ++i) {
    const LinkInertia& l = d.joints[i].link;
    U -= l.mass * d.gravity.dot(chain.link_pose(q, i) * l.com);
  }
  return U;
}

// Σ_i ½ m_i |ċ_i|² + ½ ω_iᵀ R_i I_ci R_iᵀ ω_i with ċ and ω = vee(Ṙ Rᵀ) by central differences
// along θ̇.
double kinetic_energy_fd(const SerialChain& chain, const Vec& q, const Vec& qd, double h) {
  double K = 0.0;
  const SerialChainDescription& d = chain.description();
  for (int i = 0; i < chain.dof(); ++i) {
    const LinkInertia& l = d.joints[i].link;
    const Eigen::Isometry3d Tp = chain.link_pose(q + h * qd, i),
                            Tm = chain.link_pose(q - h * qd, i), T = chain.link_pose(q, i);
    const Vec3 cdot = (Tp * l.com - Tm * l.com) / (2 * h);
    const Eigen::Matrix3d W = (Tp.linear() - Tm.linear()) / (2 * h) * T.linear().transpose();
    const Vec3 w(W(2, 1), W(0, 2), W(1, 0));
    K += 0.5 * l.mass * cdot.squaredNorm() +
         0.5 * w.dot(T.linear() * l.inertia * T.linear().transpose() * w);
  }
  return K;
}

std::vector<std::shared_ptr<SerialChain>> spatial_arms() {
  return {make_builtin_robot("planar3"), make_serial_chain(spatial3_table(DhConvention::kStandard)),
          make_serial_chain(spatial3_table(DhConvention::kModified)),
          make_builtin_robot("puma560")};
}

BOOST_AUTO_TEST_CASE(planar_two_link_chain_matches_the_analytic_arm) {
  Planar2Params p;
  p.l1 = 1.1, p.l2 = 0.8, p.lc1 = 0.45, p.lc2 = 0.3, p.m1 = 1.3, p.m2 = 0.7;
  p.I1 = 0.11, p.I2 = 0.05, p.gx = 2.0, p.gy = -9.81;
  const Planar2Arm arm(p);
  const SerialChain chain(describe_dh(planar2_table(p)));
  BOOST_TEST(chain.task_dim() == 2);
  BOOST_TEST(chain.num_params() == 20);

  // Planar2's Φ1 = L Φ_chain on the in-plane parameters (m_i, h_x,i, I_zz,i about the far end):
  //   Φ1₁ = Izz1 + 2 l1 hx1 + l1² (m1 + m2),  Φ1₂ = Izz2 + 2 l2 hx2 + l2² m2,
  //   Φ1₃ = l1 (hx2 + l2 m2),  Φ1₄ = hx1 + l1 (m1 + m2),  Φ1₅ = hx2 + l2 m2.
  Eigen::Matrix<double, 5, 20> L = Eigen::Matrix<double, 5, 20>::Zero();
  const int m1 = 0, hx1 = 1, izz1 = 9, m2 = 10, hx2 = 11, izz2 = 19;
  L(0, izz1) = 1, L(0, hx1) = 2 * p.l1, L(0, m1) = p.l1 * p.l1, L(0, m2) = p.l1 * p.l1;
  L(1, izz2) = 1, L(1, hx2) = 2 * p.l2, L(1, m2) = p.l2 * p.l2;
  L(2, hx2) = p.l1, L(2, m2) = p.l1 * p.l2;
  L(3, hx1) = 1, L(3, m1) = p.l1, L(3, m2) = p.l1;
  L(4, hx2) = 1, L(4, m2) = p.l2;
  BOOST_TEST(matrices_near(L * chain.parameters(), arm.parameters(), kRoundoff));
  // Rows of Ω1 that planar motion never excites: h_z, I_xx, I_xy, I_xz, I_yy, I_yz of each link.
  const int out_of_plane[6] = {3, 4, 5, 6, 7, 8};

  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_vec(2, -3.1, 3.1), qd = random_vec(2, -2, 2), a = random_vec(2, -2, 2),
              b = random_vec(2, -2, 2);
    Mat Mc, Ma, Cc, Ca;
    Vec Gc, Ga;
    chain.mass_matrix(q, Mc);
    arm.mass_matrix(q, Ma);
    chain.coriolis(q, qd, Cc);
    arm.coriolis(q, qd, Ca);
    chain.gravity(q, Gc);
    arm.gravity(q, Ga);
    BOOST_TEST(matrices_near(Mc, Ma, kRoundoff));
    BOOST_TEST(matrices_near(Cc, Ca, kRoundoff));
    BOOST_TEST(matrices_near(Gc, Ga, scaled(kRoundoff, Ga)));

    Regressor Wc, Wa;
    chain.regressor(q, qd, a, b, Wc);
    arm.regressor(q, qd, a, b, Wa);
    const Vec tc = Wc.transpose() * chain.parameters(), ta = Wa.transpose() * arm.parameters();
    BOOST_TEST(matrices_near(tc, ta, scaled(kRoundoff, ta)));
    const Eigen::Matrix<double, 20, 2> mapped = L.transpose() * Wa;
    for (int link = 0; link < 2; ++link) {
      for (int k : {0, 1, 9})
        BOOST_TEST(matrices_near(Wc.row(10 * link + k), mapped.row(10 * link + k),
                                 scaled(kRoundoff, mapped)));
      for (int k : out_of_plane)
        BOOST_TEST(matrices_near(Wc.row(10 * link + k), Eigen::RowVector2d::Zero(), kRoundoff));
    }

    TaskKinematics kc, ka;
    chain.kinematics(q, qd, kc);
    arm.kinematics(q, qd, ka);
    BOOST_TEST(matrices_near(kc.p, ka.p, kRoundoff));
    BOOST_TEST(matrices_near(kc.Jp, ka.Jp, kRoundoff));
    BOOST_TEST(matrices_near(kc.Jp_dot, ka.Jp_dot, kRoundoff));
  }
}

BOOST_AUTO_TEST_CASE(coriolis_is_the_christoffel_form_of_the_mass_matrix) {
  const auto planar3 = make_builtin_robot("planar3");
  const auto arm3 = make_serial_chain(spatial3_table(DhConvention::kModified));
  const auto puma = make_builtin_robot("puma560");
  for (int trial = 0; trial < 10; ++trial) {
    const Vec q3 = random_vec(3, -3.1, 3.1), qd3 = random_vec(3, -2, 2);
    const Vec q6 = random_vec(6, -3.1, 3.1), qd6 = random_vec(6, -2, 2);
    Mat C;
    planar3->coriolis(q3, qd3, C);
    BOOST_TEST(matrices_near(C, christoffel_of<3>(*planar3, q3, qd3), kRoundoff));
    arm3->coriolis(q3, qd3, C);
    BOOST_TEST(matrices_near(C, christoffel_of<3>(*arm3, q3, qd3), kRoundoff));
    puma->coriolis(q6, qd6, C);
    BOOST_TEST(matrices_near(C, christoffel_of<6>(*puma, q6, qd6), kRoundoff));
  }
}

BOOST_AUTO_TEST_CASE(skew_symmetry_of_mdot_minus_two_c) {
  for (const auto& arm : spatial_arms()) {
    BOOST_TEST_CONTEXT(arm->name()) {
      const int n = arm->dof();
      for (int trial = 0; trial < 10; ++trial) {
        const Vec q = random_vec(n, -3.1, 3.1), qd = random_vec(n, -2, 2);
        Mat C, Mp, Mm;
        arm->coriolis(q, qd, C);
        const Mat Md = mass_matrix_dot(*arm, q, qd);
        const Mat N = Md - 2 * C;
        BOOST_TEST(matrices_near(N + N.transpose(), Mat::Zero(n, n), scaled(kRoundoff, Md)));
        // The same with Ṁ by central differences along θ̇: error O(h²) + O(ε/h).
        const double h = kCentralStep;
        arm->mass_matrix(q + h * qd, Mp);
        arm->mass_matrix(q - h * qd, Mm);
        BOOST_TEST(matrices_near((Mp - Mm) / (2 * h), C + C.transpose(), scaled(kCentralTol, Md)));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(regressor_identity_and_newton_euler_torques) {
  for (const auto& arm : spatial_arms()) {
    BOOST_TEST_CONTEXT(arm->name()) {
      const int n = arm->dof();
      BOOST_TEST(arm->num_params() == 10 * n);
      BOOST_TEST(static_cast<int>(arm->parameter_names().size()) == 10 * n);
      for (int trial = 0; trial < 10; ++trial) {
        const Vec q = random_vec(n, -3.1, 3.1), qd = random_vec(n, -2, 2), a = random_vec(n, -2, 2),
                  b = random_vec(n, -2, 2);
        Mat M, C, Mphi;
        Vec G, tau, Cb;
        Regressor W;
        arm->mass_matrix(q, M);
        arm->coriolis(q, qd, C);
        arm->gravity(q, G);
        arm->regressor(q, qd, a, b, W);
        const Vec expected = M * a + C * b + G;
        const double tol = scaled(kRoundoff, expected);
        BOOST_TEST(matrices_near(W.transpose() * arm->parameters(), expected, tol));
        arm->slotine_li_torque(q, qd, a, b, tau);
        BOOST_TEST(matrices_near(tau, expected, tol));
        arm->coriolis_product(q, qd, b, Cb);
        BOOST_TEST(matrices_near(Cb, C * b, scaled(kRoundoff, Cb)));
        arm->mass_matrix_for(arm->parameters(), q, Mphi);
        BOOST_TEST(matrices_near(Mphi, M, scaled(kRoundoff, M)));
        // Property 1: M symmetric positive definite.
        BOOST_TEST(matrices_near(M, M.transpose(), 0.0));
        BOOST_TEST(Eigen::SelfAdjointEigenSolver<Mat>(M).eigenvalues().minCoeff() > 0.0);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(gravity_and_mass_matrix_agree_with_the_forward_kinematics) {
  // Central differences: error O(h²) from truncation plus O(ε/h) from round-off (test_utils.h).
  const double h = kCentralStep;
  for (const auto& arm : spatial_arms()) {
    BOOST_TEST_CONTEXT(arm->name()) {
      const int n = arm->dof();
      for (int trial = 0; trial < 10; ++trial) {
        const Vec q = random_vec(n, -3.1, 3.1), qd = random_vec(n, -2, 2);
        Vec G, gradU(n);
        arm->gravity(q, G);
        for (int k = 0; k < n; ++k) {
          Vec e = Vec::Zero(n);
          e[k] = h;
          gradU[k] = (potential_energy(*arm, q + e) - potential_energy(*arm, q - e)) / (2 * h);
        }
        BOOST_TEST(matrices_near(G, gradU, scaled(kCentralTol, G)));
        Mat M;
        arm->mass_matrix(q, M);
        const double K = 0.5 * qd.dot(M * qd);
        BOOST_TEST(std::abs(K - kinetic_energy_fd(*arm, q, qd, h)) <=
                   kCentralTol * std::max(1.0, K));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(task_jacobian_and_its_derivative_by_finite_differences) {
  const double h = kCentralStep;
  for (const auto& arm : spatial_arms()) {
    BOOST_TEST_CONTEXT(arm->name()) {
      const int n = arm->dof();
      for (int trial = 0; trial < 10; ++trial) {
        const Vec q = random_vec(n, -3.1, 3.1), qd = random_vec(n, -2, 2);
        TaskKinematics k, kp, km;
        arm->kinematics(q, qd, k);
        Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof> J(3, n);
        for (int c = 0; c < n; ++c) {
          Vec e = Vec::Zero(n);
          e[c] = h;
          arm->kinematics(q + e, qd, kp);
          arm->kinematics(q - e, qd, km);
          J.col(c) = (kp.p - km.p) / (2 * h);
        }
        BOOST_TEST(matrices_near(k.Jp, J, kCentralTol));
        arm->kinematics(q + h * qd, qd, kp);
        arm->kinematics(q - h * qd, qd, km);
        BOOST_TEST(matrices_near(k.Jp_dot, (kp.Jp - km.Jp) / (2 * h), kCentralTol));
        // The tool point is where the forward kinematics puts it.
        const Vec3 p = arm->link_pose(q, n - 1) * arm->description().tool;
        if (arm->task_dim() == 3) BOOST_TEST(matrices_near(k.p, p, kRoundoff));
        if (arm->task_dim() == 2) BOOST_TEST(matrices_near(k.p.head<2>(), p.head<2>(), kRoundoff));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(built_in_robots) {
  BOOST_TEST(builtin_robot_names().size() == 2u);
  const auto planar3 = make_builtin_robot("planar3");
  BOOST_TEST(planar3->dof() == 3);
  BOOST_TEST(planar3->task_dim() == 2);
  Vec G;
  planar3->gravity(random_vec(3, -3, 3), G);
  BOOST_TEST(matrices_near(G, Vec::Zero(3), kRoundoff));  // horizontal plane
  const auto puma = make_builtin_robot("puma560");
  BOOST_TEST(puma->dof() == 6);
  BOOST_TEST(puma->task_dim() == 3);
  BOOST_CHECK_EXCEPTION(make_builtin_robot("kuka"), ConfigError, [](const ConfigError& e) {
    return std::string(e.what()).find("known: planar3, puma560") != std::string::npos;
  });

  // The PUMA's link-1 placeholders (mass, moments about x1 and y1) leave M, C and G unchanged.
  DhTable other = builtin_robot_table("puma560");
  other.rows[0].link.mass = 7.0;
  other.rows[0].link.inertia.diagonal() << 0.2, 0.3, 0.35;
  const auto puma_other = make_serial_chain(other);
  for (int trial = 0; trial < 5; ++trial) {
    const Vec q = random_vec(6, -3.1, 3.1), qd = random_vec(6, -2, 2);
    Mat M1, M2, C1, C2;
    Vec G1, G2;
    puma->mass_matrix(q, M1);
    puma_other->mass_matrix(q, M2);
    puma->coriolis(q, qd, C1);
    puma_other->coriolis(q, qd, C2);
    puma->gravity(q, G1);
    puma_other->gravity(q, G2);
    BOOST_TEST(matrices_near(M1, M2, kRoundoff));
    BOOST_TEST(matrices_near(C1, C2, kRoundoff));
    BOOST_TEST(matrices_near(G1, G2, kRoundoff));
  }
}

BOOST_AUTO_TEST_CASE(invalid_descriptions_are_config_errors) {
  auto expect_error = [](const DhTable& t, const char* fragment) {
    BOOST_TEST_CONTEXT(fragment) {
      BOOST_CHECK_EXCEPTION(make_serial_chain(t), ConfigError, [&](const ConfigError& e) {
        BOOST_TEST_MESSAGE(e.what());
        return std::string(e.what()).find(fragment) != std::string::npos;
      });
    }
  };
  const DhTable good = spatial3_table(DhConvention::kStandard);
  DhTable t = good;
  t.rows.resize(1);
  expect_error(t, "expected 2 to 7 joints, got 1");
  t = good;
  t.rows.resize(8, good.rows[0]);
  expect_error(t, "expected 2 to 7 joints, got 8");
  // Issue 20: a massless link and a physically inconsistent inertia were refused here; published
  // tables hold them (lib/robots/puma560.toml), so they are accepted with a warning naming the
  // link and what is violated. Negative and non-finite masses stay errors.
  auto expect_warning = [](const DhTable& t, const char* fragment) {
    BOOST_TEST_CONTEXT(fragment) {
      const auto arm = make_serial_chain(t);
      const std::vector<std::string>& w = arm->warnings();
      for (const std::string& line : w) BOOST_TEST_MESSAGE(line);
      BOOST_TEST(std::count_if(w.begin(), w.end(), [&](const std::string& line) {
                   return line.find(fragment) != std::string::npos;
                 }) == 1);
    }
  };
  BOOST_TEST(make_serial_chain(good)->warnings().empty());
  t = good;
  t.rows[1].link.mass = 0.0;
  expect_warning(t, "serial chain spatial3: joint 2 (joint2) link: massless link (mass 0 kg)");
  expect_warning(t, "joint 2 (joint2) link: massless link with a non-zero inertia");
  expect_warning(t, "joint 2 (joint2) link: centre of mass (");
  t.rows[1].link.mass = -0.5;
  expect_error(t, "joint 2 (joint2) link: mass must not be negative, got -0.5 kg");
  t.rows[1].link.mass = NAN;
  expect_error(t, "joint 2 (joint2) link: mass, centre of mass and inertia must be finite");
  t = good;
  t.rows[2].link.inertia(2, 2) = -0.1;
  expect_warning(t, "joint 3 (joint3) link: inertia about the centre of mass is not positive "
                    "definite");
  t = good;
  t.rows[0].link.inertia = Vec3(0.1, 0.1, 0.3).asDiagonal();
  expect_warning(t, "joint 1 (joint1) link: principal moments 0.1, 0.1, 0.3 kg m^2 break the "
                    "triangle inequality (0.1 + 0.1 < 0.3)");
  t = good;
  t.rows[0].link.inertia(0, 1) += 0.01;
  expect_error(t, "not symmetric");
  SerialChainDescription d = describe_dh(good);
  d.joints[1].axis = Vec3::Zero();
  BOOST_CHECK_THROW(SerialChain{d}, ConfigError);
  d = describe_dh(good);
  d.joints[1].before.linear() *= 2.0;
  BOOST_CHECK_THROW(SerialChain{d}, ConfigError);

  const auto arm = make_serial_chain(good);
  Mat M;
  BOOST_CHECK_THROW(arm->mass_matrix(Vec::Zero(2), M), ConfigError);
  BOOST_CHECK_THROW(arm->link_pose(Vec::Zero(3), 3), ConfigError);
}

BOOST_AUTO_TEST_CASE(inertial_parameter_conversions_round_trip) {
  const LinkInertia l = spatial3_table(DhConvention::kStandard).rows[0].link;
  const LinkInertia back = link_inertia_from_parameters(inertial_parameters(l));
  BOOST_TEST(std::abs(back.mass - l.mass) <= kRoundoff);
  BOOST_TEST(matrices_near(back.com, l.com, kRoundoff));
  BOOST_TEST(matrices_near(back.inertia, l.inertia, kRoundoff));
  // A massless body (issue 20): m = 0 and m c = 0 come back as mass 0 at the origin with the same
  // tensor; m = 0 with m c != 0 and a negative mass have no body.
  LinkInertia massless;
  massless.inertia = Vec3(0.0, 0.35, 0.0).asDiagonal();
  const LinkInertia m0 = link_inertia_from_parameters(inertial_parameters(massless));
  BOOST_TEST(m0.mass == 0.0);
  BOOST_TEST(m0.com == Vec3::Zero());
  BOOST_TEST(matrices_near(m0.inertia, massless.inertia, 0.0));
  Eigen::Matrix<double, 10, 1> phi = inertial_parameters(massless);
  phi[2] = 0.1;
  BOOST_CHECK_THROW(link_inertia_from_parameters(phi), ConfigError);
  phi = inertial_parameters(l);
  phi[0] = -1.0;
  BOOST_CHECK_THROW(link_inertia_from_parameters(phi), ConfigError);
  // A body rotated and moved keeps its mass; its centre of mass and tensor follow the frame.
  const Eigen::Isometry3d T =
      Eigen::Translation3d(0.3, -0.2, 0.1) * Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized());
  const LinkInertia moved = transform_inertia(l, T);
  BOOST_TEST(matrices_near(moved.com, T * l.com, kRoundoff));
  BOOST_TEST(
      matrices_near(moved.inertia, T.linear() * l.inertia * T.linear().transpose(), kRoundoff));
}

BOOST_AUTO_TEST_CASE(no_heap_allocation_inside_an_evaluation) {
  if (!kCountingAvailable) {
    BOOST_TEST_MESSAGE("allocation count unavailable under the address sanitizer");
    return;
  }
  for (const auto& arm : spatial_arms()) {
    const int n = arm->dof();
    const Vec q = random_vec(n, -3, 3), qd = random_vec(n, -2, 2), a = random_vec(n, -2, 2),
              b = random_vec(n, -2, 2);
    Mat M, C;
    Vec G, tau, Cb;
    Regressor W;
    TaskKinematics k;
    const RobotModel& model = *arm;
    g_allocations = 0;
    g_counting = true;
    model.mass_matrix(q, M);
    model.coriolis(q, qd, C);
    model.gravity(q, G);
    model.regressor(q, qd, a, b, W);
    model.kinematics(q, qd, k);
    model.mass_matrix_for(model.parameters(), q, M);
    arm->slotine_li_torque(q, qd, a, b, tau);
    arm->coriolis_product(q, qd, b, Cb);
    const Eigen::Isometry3d T = arm->link_pose(q, n - 1);
    g_counting = false;
    BOOST_TEST(g_allocations == 0, arm->name() << ": " << g_allocations << " allocations");
    BOOST_TEST(T.matrix().allFinite());
  }
  // The counter does see allocations.
  g_allocations = 0;
  g_counting = true;
  void* (*volatile allocate)(std::size_t) = std::malloc;
  void* probe = allocate(16);
  g_counting = false;
  std::free(probe);
  BOOST_TEST(g_allocations >= 1);
}

}  // namespace
}  // namespace hinfcon
