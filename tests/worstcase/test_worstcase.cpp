#define BOOST_TEST_MODULE worstcase
#include <Eigen/Eigenvalues>
#include <boost/test/unit_test.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/linear_systems.h"
#include "common/test_utils.h"
#include "hinfcon/analysis/gain/hinf_norm.h"
#include "hinfcon/analysis/gain/linear_system.h"
#include "hinfcon/analysis/worstcase/disturbance_basis.h"
#include "hinfcon/analysis/worstcase/disturbed_system.h"
#include "hinfcon/analysis/worstcase/linear_response.h"
#include "hinfcon/analysis/worstcase/report.h"
#include "hinfcon/analysis/worstcase/search.h"
#include "hinfcon/common/error.h"

using namespace hinfcon;
using namespace hinfcon::worstcase;
using gain::LinearSystem;

using test::second_order;

namespace {

// A finite-horizon energy ratio from x(0) = 0 never exceeds ‖G‖∞²; the exact simulation and the
// 1e-10 bisection leave round-off only.
constexpr double kNoExcess = 1e-9;

// Two inputs, two outputs, a feedthrough and a terminal storage: every term of the exact
// simulation is exercised.
LinearSystem coupled_system() {
  LinearSystem s;
  s.A.resize(3, 3);
  s.A << -0.5, 2.0, 0.0, -2.0, -0.5, 0.3, 0.1, 0.0, -1.5;
  s.B.resize(3, 2);
  s.B << 1.0, 0.0, 0.5, -1.0, 0.0, 2.0;
  s.C.resize(2, 3);
  s.C << 1.0, 0.0, 0.5, 0.0, -1.0, 1.0;
  s.D.resize(2, 2);
  s.D << 0.2, 0.0, 0.1, -0.3;
  s.P.resize(3, 3);
  s.P << 2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5;
  return s;
}

DisturbanceBasis basis(BasisKind kind, int channels, int K, double T, int h0 = 0) {
  DisturbanceBasis b;
  b.kind = kind;
  b.channels = channels;
  b.terms = K;
  b.horizon = T;
  b.first_harmonic = h0;
  return b;
}

Eigen::VectorXd random_vector(int n) {
  return Eigen::VectorXd::NullaryExpr(n, [] { return test::uniform(-1, 1); });
}

// Classical RK4 on [x; ∫‖z‖²] with `steps` steps; for pwc, w is taken at each step's midpoint
// (steps are aligned with the intervals), for fourier at the stage times. O(h⁴), independent of
// the exponential-based simulation.
Response rk4_response(const LinearSystem& s, const DisturbanceBasis& b, const Eigen::VectorXd& c,
                      int steps) {
  const int n = s.states();
  const double h = b.horizon / steps;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), w(b.channels), wm(b.channels);
  double energy = 0.0;
  const auto f = [&](const Eigen::VectorXd& xs, const Eigen::VectorXd& ws, double& de) {
    const Eigen::VectorXd z = s.C * xs + s.D * ws;
    de = z.squaredNorm();
    return Eigen::VectorXd(s.A * xs + s.B * ws);
  };
  const bool pwc = b.kind == BasisKind::kPiecewiseConstant;
  for (int i = 0; i < steps; ++i) {
    const double t = i * h;
    double e1, e2, e3, e4;
    const auto input = [&](double ts) {
      b.evaluate(c, pwc ? t + 0.5 * h : ts, wm);
      return wm;
    };
    const Eigen::VectorXd k1 = f(x, input(t), e1);
    const Eigen::VectorXd k2 = f(x + 0.5 * h * k1, input(t + 0.5 * h), e2);
    const Eigen::VectorXd k3 = f(x + 0.5 * h * k2, input(t + 0.5 * h), e3);
    const Eigen::VectorXd k4 = f(x + h * k3, input(t + h), e4);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    energy += h / 6.0 * (e1 + 2 * e2 + 2 * e3 + e4);
  }
  Response r;
  r.output_energy = energy;
  if (s.has_storage()) r.terminal_storage = x.dot(s.P * x);
  return r;
}

// The quadratic form of a linear response, from gradients: Q e_i = ∇(cᵀQc)/2 at c = e_i.
Eigen::MatrixXd quadratic_form(const DisturbedSystem& system) {
  const int n = system.basis().size();
  const auto e = system.make_evaluator();
  Eigen::MatrixXd Q(n, n);
  Eigen::VectorXd g(n);
  for (int i = 0; i < n; ++i) {
    e->evaluate(Eigen::VectorXd::Unit(n, i), &g);
    Q.col(i) = 0.5 * g;
  }
  return 0.5 * (Q + Q.transpose());
}

SearchOptions options(Algorithm a, long evaluations, int starts = 1) {
  SearchOptions o;
  o.algorithm = a;
  o.budget_evaluations = evaluations;
  o.starts = starts;
  return o;
}

bool contains(const std::exception& e, const std::string& part) {
  const bool ok = std::string(e.what()).find(part) != std::string::npos;
  if (!ok) BOOST_TEST_MESSAGE("message was: " << e.what());
  return ok;
}

template <class F>
void expect_config_error(F&& f, const std::string& part) {
  try {
    f();
    BOOST_ERROR("no error; expected one containing '" << part << "'");
  } catch (const ConfigError& e) {
    BOOST_TEST(contains(e, part), "missing '" << part << "'");
  }
}

// A nonlinear plug-in without gradients: ẋ = −x − x³ + w, z = x, x(0) = 0, by RK4. With
// V = x²/2, V̇ = −x² − x⁴ + x w ≤ −x²/2 + w²/2, so ∫z² ≤ ∫w²: the L² gain is at most 1 (the
// linearisation's), approached for small w.
class CubicDamper final : public DisturbedSystem {
 public:
  CubicDamper(const DisturbanceBasis& b, int fail_after = -1)
      : DisturbedSystem(b), fail_after_(fail_after) {}

 private:
  class Evaluator final : public ResponseEvaluator {
   public:
    Evaluator(const DisturbanceBasis& b, int fail_after)
        : ResponseEvaluator(b.size()), b_(b), fail_after_(fail_after) {}

   private:
    Response DoEvaluate(const Eigen::VectorXd& c, Eigen::VectorXd*) override {
      if (fail_after_ >= 0 && ++calls_ > fail_after_)
        throw NumericalError("cubic damper diverged", 1.5, "[1e300]", "test");
      const int steps = 400;
      const double h = b_.horizon / steps;
      Eigen::VectorXd w(1);
      const auto u = [&](double t) {
        b_.evaluate(c, std::min(t, b_.horizon), w);
        return w[0];
      };
      const auto f = [](double x, double wi) { return -x - x * x * x + wi; };
      double x = 0.0, e = 0.0;
      for (int i = 0; i < steps; ++i) {
        const double t = i * h;
        const double k1 = f(x, u(t)), k2 = f(x + 0.5 * h * k1, u(t + 0.5 * h)),
                     k3 = f(x + 0.5 * h * k2, u(t + 0.5 * h)), k4 = f(x + h * k3, u(t + h));
        const double x1 = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        e += h / 6 * (x * x + 4 * (0.5 * (x + x1)) * (0.5 * (x + x1)) + x1 * x1);  // Simpson
        x = x1;
      }
      Response r;
      r.output_energy = e;
      return r;
    }
    DisturbanceBasis b_;
    int fail_after_;
    int calls_ = 0;
  };

  bool DoHasGradient() const override { return false; }
  std::string DoDescribe() const override { return "cubic damper"; }
  std::unique_ptr<ResponseEvaluator> DoMakeEvaluator() const override {
    return std::make_unique<Evaluator>(basis(), fail_after_);
  }
  int fail_after_;
};

}  // namespace

BOOST_AUTO_TEST_CASE(basis_is_orthonormal) {
  for (const DisturbanceBasis& b :
       {basis(BasisKind::kPiecewiseConstant, 1, 5, 2.0), basis(BasisKind::kFourier, 1, 7, 3.0),
        basis(BasisKind::kFourier, 1, 6, 3.0, 4)}) {
    // Trapezoid with N points: exact for pwc with N a multiple of K (midpoints), spectrally
    // accurate for trigonometric polynomials.
    const int N = 4000;
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(b.terms, b.terms);
    for (int i = 0; i < N; ++i) {
      const double t = (i + 0.5) * b.horizon / N;
      for (int j = 0; j < b.terms; ++j)
        for (int k = 0; k < b.terms; ++k) G(j, k) += b.term(j, t) * b.term(k, t) * b.horizon / N;
    }
    BOOST_TEST(test::matrices_near(G, Eigen::MatrixXd::Identity(b.terms, b.terms), 1e-10),
               basis_kind_name(b.kind));
  }
  // Term order: first harmonic 4 starts with cos 4ω₁t, then sin 4ω₁t, cos 5ω₁t, …
  const DisturbanceBasis b = basis(BasisKind::kFourier, 1, 3, 2.0, 4);
  int h, type;
  b.fourier_term(2, h, type);
  BOOST_TEST(h == 5);
  BOOST_TEST(type == 1);
  BOOST_TEST(std::abs(b.term(1, 0.3) - std::sqrt(2.0 / 2.0) * std::sin(4 * b.fundamental() * 0.3)) <
             test::kRoundoff);
}

BOOST_AUTO_TEST_CASE(evaluate_layout_is_channel_major) {
  const DisturbanceBasis b = basis(BasisKind::kPiecewiseConstant, 2, 4, 4.0);
  Eigen::VectorXd c(8), w(2);
  c << 1, 2, 3, 4, 5, 6, 7, 8;
  b.evaluate(c, 2.5, w);  // interval 2
  BOOST_TEST(w[0] == 3.0);
  BOOST_TEST(w[1] == 7.0);
  b.evaluate(c, 4.0, w);  // T belongs to the last interval
  BOOST_TEST(w[1] == 8.0);
}

BOOST_AUTO_TEST_CASE(exp_and_gramian_is_accurate_over_long_horizons) {
  // Scalar F = −a, M = 1: e^{−aτ} and (1 − e^{−2aτ})/(2a). At aτ = 500 plain Van Loan would form
  // e^{+500}.
  for (const double tau : {1e-3, 0.7, 10.0}) {
    Eigen::MatrixXd E, W;
    exp_and_gramian(Eigen::MatrixXd::Constant(1, 1, -50.0), Eigen::MatrixXd::Ones(1, 1), tau, E, W);
    BOOST_TEST(std::abs(E(0, 0) - std::exp(-50.0 * tau)) <= 1e-14);
    const double exact = -std::expm1(-100.0 * tau) / 100.0;
    BOOST_TEST(std::abs(W(0, 0) / exact - 1.0) <= 1e-13, "tau = " << tau << ": " << W(0, 0));
  }
  // A rotation: e^{Fτ} is orthogonal and ∫ e^{Fᵀt} e^{Ft} dt = τ I.
  Eigen::MatrixXd F(2, 2), E, W;
  F << 0, -3, 3, 0;
  exp_and_gramian(F, Eigen::MatrixXd::Identity(2, 2), 1000.0, E, W);
  BOOST_TEST(test::matrices_near(E.transpose() * E, Eigen::MatrixXd::Identity(2, 2), 1e-11));
  BOOST_TEST(test::matrices_near(W / 1000.0, Eigen::MatrixXd::Identity(2, 2), 1e-11));
}

BOOST_AUTO_TEST_CASE(exact_simulation_matches_rk4) {
  const LinearSystem s = coupled_system();
  for (const DisturbanceBasis& b :
       {basis(BasisKind::kPiecewiseConstant, 2, 7, 5.0), basis(BasisKind::kFourier, 2, 5, 5.0),
        basis(BasisKind::kFourier, 2, 4, 5.0, 2)}) {
    const LinearResponse system(s, b, "coupled");
    const auto e = system.make_evaluator();
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd c = random_vector(b.size());
      const Response exact = e->evaluate(c, nullptr);
      const Response rk4 = rk4_response(s, b, c, 7 * 400);
      BOOST_TEST(std::abs(exact.output_energy / rk4.output_energy - 1.0) <= 1e-10,
                 basis_kind_name(b.kind)
                     << ": " << exact.output_energy << " vs " << rk4.output_energy);
      BOOST_TEST(std::abs(exact.terminal_storage / rk4.terminal_storage - 1.0) <= 1e-10,
                 basis_kind_name(b.kind)
                     << ": " << exact.terminal_storage << " vs " << rk4.terminal_storage);
    }
  }
}

BOOST_AUTO_TEST_CASE(gradient_matches_central_differences) {
  const LinearSystem s = coupled_system();
  for (const DisturbanceBasis& b : {basis(BasisKind::kPiecewiseConstant, 2, 9, 4.0),
                                    basis(BasisKind::kFourier, 2, 6, 4.0, 1)}) {
    const LinearResponse system(s, b, "coupled");
    const auto e = system.make_evaluator();
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd c = random_vector(b.size());
      Eigen::VectorXd g(b.size()), fd(b.size());
      const double J = e->evaluate(c, &g).total();
      for (int i = 0; i < b.size(); ++i) {
        Eigen::VectorXd cp = c, cm = c;
        cp[i] += test::kCentralStep;
        cm[i] -= test::kCentralStep;
        fd[i] = (e->evaluate(cp, nullptr).total() - e->evaluate(cm, nullptr).total()) /
                (2 * test::kCentralStep);
      }
      BOOST_TEST(test::matrices_near(g, fd, test::kCentralTol * std::max(1.0, J)),
                 basis_kind_name(b.kind));
    }
  }
}

BOOST_AUTO_TEST_CASE(ratio_of_any_disturbance_stays_below_the_norm) {
  // Also the finite-dimensional optimum λ_max(Q) of the basis.
  const LinearSystem s = coupled_system();
  LinearSystem plain = s;
  plain.P.resize(0, 0);
  const double norm = gain::hinf_norm(plain).norm;
  for (const DisturbanceBasis& b : {basis(BasisKind::kPiecewiseConstant, 2, 80, 20.0),
                                    basis(BasisKind::kFourier, 2, 30, 20.0)}) {
    const LinearResponse system(plain, b, "coupled");
    const double top = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(quadratic_form(system))
                           .eigenvalues()
                           .maxCoeff();
    BOOST_TEST(top <= norm * norm * (1 + kNoExcess), basis_kind_name(b.kind));
    BOOST_TEST(top >= 0.8 * norm * norm, basis_kind_name(b.kind) << ": " << top / (norm * norm));
  }
}

BOOST_AUTO_TEST_CASE(fourier_search_reaches_98_percent_of_the_norm_from_below) {
  // ζ = 0.05: ‖G‖∞ = 10.0125 at ω_r = 0.9975. T = 200 periods of ω₁ = 2π/T = 0.005 rad/s;
  // harmonics 190…209 span 0.95…1.045 rad/s around the resonance (±1 half-power width).
  const LinearSystem s = second_order(0.05, 1.0);
  const double norm = gain::hinf_norm(s).norm;
  const DisturbanceBasis b = basis(BasisKind::kFourier, 1, 40, 2 * M_PI * 200, 190);
  const LinearResponse system(s, b, "zeta 0.05");
  const double top = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(quadratic_form(system))
                         .eigenvalues()
                         .maxCoeff();
  for (const Algorithm a : {Algorithm::kSlsqp, Algorithm::kBobyqa}) {
    SearchOptions o = options(a, a == Algorithm::kSlsqp ? 400 : 6000, 2);
    const auto t0 = std::chrono::steady_clock::now();
    const SearchSummary r = search_worst_case(system, o);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    BOOST_TEST_MESSAGE(algorithm_name(a)
                       << ": gain " << r.gain() << " = " << r.gain() / norm
                       << " of the norm, basis optimum " << std::sqrt(top) / norm << ", "
                       << r.evaluations << " evaluations, " << seconds << " s");
    BOOST_TEST(r.gain() >= 0.98 * norm, algorithm_name(a) << ": " << r.gain() / norm);
    BOOST_TEST(r.gain() <= norm * (1 + kNoExcess));
    BOOST_TEST(r.ratio <= top * (1 + 1e-12));
    BOOST_TEST(std::abs(r.coefficients.squaredNorm() - 1.0) <= 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(pwc_search_reaches_98_percent_of_the_norm_from_below) {
  // A fine pwc basis: Δ = 0.25 s (25 samples a period at ω_r), T = 800 s (40 time constants
  // 1/(ζω_n)); the zero-order hold alone costs a factor sinc(ω_r Δ/2) ≈ 0.9974 on the gain, the
  // horizon about 0.3 % more (at T = 400 s the basis optimum is 0.9865 of the norm).
  const LinearSystem s = second_order(0.05, 1.0);
  const double norm = gain::hinf_norm(s).norm;
  const DisturbanceBasis b = basis(BasisKind::kPiecewiseConstant, 1, 3200, 800.0);
  const LinearResponse system(s, b, "zeta 0.05");
  const auto t0 = std::chrono::steady_clock::now();
  const SearchSummary r = search_worst_case(system, options(Algorithm::kMma, 400, 1));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST_MESSAGE("mma, pwc K = 3200: gain " << r.gain() / norm << " of the norm, "
                                                << r.evaluations << " evaluations, " << seconds
                                                << " s");
  BOOST_TEST(r.gain() >= 0.98 * norm, r.gain() / norm);
  BOOST_TEST(r.gain() <= norm * (1 + kNoExcess));
}

// Issue 17: `hinfcon worst-case --linear FILE` with its default settings (the peak basis, BOBYQA,
// 4 starts, seed 1: SearchOptions' defaults, which the command line shares) reaches 98 % of the
// H∞ norm within 800 evaluations on lightly damped second-order systems with different peaks.
// The norm held against is the closed form 1/(2ζ√(1−ζ²)) of the peak gain of
// ω_n²/(s² + 2ζω_n s + ω_n²) for ζ < 1/√2 (independent of the bisection, which is checked
// against it too), at ω_r = ω_n √(1 − 2ζ²).
BOOST_AUTO_TEST_CASE(default_linear_search_reaches_98_percent_of_the_norm_in_800_evaluations) {
  struct Case {
    const char* name;
    double zeta, wn;
  };
  for (const Case k : {Case{"zeta 0.05, wn 1 (experiments/linear/second_order_zeta005.toml)",
                            0.05, 1.0},
                       Case{"zeta 0.02, wn 7", 0.02, 7.0}}) {
    BOOST_TEST_CONTEXT(k.name) {
      const LinearSystem s = second_order(k.zeta, k.wn);
      const double closed_form = 1.0 / (2.0 * k.zeta * std::sqrt(1.0 - k.zeta * k.zeta));
      const gain::HinfNorm h = gain::hinf_norm(s);
      // the bisection's relative tolerance is 1e-10 (hinf_norm.h)
      BOOST_TEST(std::abs(h.norm - closed_form) <= 1e-9 * closed_form);
      const DisturbanceBasis b = peak_basis(s, h.peak_frequency);
      BOOST_TEST((b.kind == BasisKind::kFourier));
      BOOST_TEST(b.terms == kPeakTerms);
      // the basis is centred on the resonance: its harmonics span ω_r
      const double w_r = k.wn * std::sqrt(1.0 - 2.0 * k.zeta * k.zeta);
      int h_lo, h_hi, kind;
      b.fourier_term(0, h_lo, kind);
      b.fourier_term(b.terms - 1, h_hi, kind);
      BOOST_TEST(h_lo * b.fundamental() < w_r);
      BOOST_TEST(h_hi * b.fundamental() > w_r);
      const LinearResponse system(s, b, k.name);
      SearchOptions o;  // the defaults
      o.budget_evaluations = 800;
      const SearchSummary r = search_worst_case(system, o);
      BOOST_TEST_MESSAGE(k.name << ": T = " << b.horizon << " s, harmonics " << h_lo << ".."
                                << h_hi << ", gain " << r.gain() / closed_form
                                << " of the norm after " << r.evaluations << " evaluations");
      BOOST_TEST(r.evaluations <= 800);
      BOOST_TEST(r.gain() >= 0.98 * closed_form, r.gain() / closed_form);
      BOOST_TEST(r.gain() <= closed_form * (1 + kNoExcess));
    }
  }
  // no frequency to place at (‖G‖∞ = σ_max(D) as ω → ∞): the pwc default
  const DisturbanceBasis fallback =
      peak_basis(second_order(0.5, 1.0), std::numeric_limits<double>::infinity());
  BOOST_TEST((fallback.kind == BasisKind::kPiecewiseConstant));
  BOOST_TEST(fallback.horizon == 50.0);
  // a given horizon is kept, and the harmonics follow it
  const DisturbanceBasis given = peak_basis(second_order(0.05, 1.0), 1.0, 8, 100.0 * M_PI);
  BOOST_TEST(given.horizon == 100.0 * M_PI);
  BOOST_TEST(given.first_harmonic == 50 - 2);  // h_p = ω_p T/2π = 50, minus ⌊K/4⌋
}

BOOST_AUTO_TEST_CASE(global_and_other_local_algorithms_run_and_stay_below_the_norm) {
  const LinearSystem s = second_order(0.3, 1.0);
  const double norm = gain::hinf_norm(s).norm;
  const LinearResponse system(s, basis(BasisKind::kPiecewiseConstant, 1, 8, 12.0), "zeta 0.3");
  const double top = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(quadratic_form(system))
                         .eigenvalues()
                         .maxCoeff();
  for (const Algorithm a :
       {Algorithm::kCobyla, Algorithm::kNelderMead, Algorithm::kMma, Algorithm::kDirectL,
        Algorithm::kCrs2, Algorithm::kIsres, Algorithm::kMlsl}) {
    SearchOptions o = options(a, 3000, 2);
    o.local_algorithm = Algorithm::kMma;
    const SearchSummary r = search_worst_case(system, o);
    BOOST_TEST_MESSAGE(algorithm_name(a) << ": " << r.ratio / top << " of the basis optimum");
    BOOST_TEST(r.ratio <= top * (1 + 1e-12), algorithm_name(a));
    BOOST_TEST(r.gain() <= norm * (1 + kNoExcess), algorithm_name(a));
    BOOST_TEST(r.ratio >= 0.5 * top, algorithm_name(a) << ": " << r.ratio / top);
    BOOST_TEST(r.evaluations <= 3000, algorithm_name(a));
    BOOST_TEST(!r.history.empty());
    BOOST_TEST(r.history.back().ratio == r.ratio);
  }
}

BOOST_AUTO_TEST_CASE(result_is_identical_for_any_thread_count) {
  const LinearSystem s = coupled_system();
  const LinearResponse system(s, basis(BasisKind::kPiecewiseConstant, 2, 10, 10.0), "coupled");
  for (const Algorithm a : {Algorithm::kCrs2, Algorithm::kBobyqa, Algorithm::kIsres}) {
    SearchOptions o = options(a, 2003, 5);
    o.seed = 42;
    o.threads = 1;
    const SearchSummary one = search_worst_case(system, o);
    o.threads = 2;
    const SearchSummary two = search_worst_case(system, o);
    BOOST_TEST(one.ratio == two.ratio, algorithm_name(a));  // bit-identical
    BOOST_TEST(one.best_start == two.best_start);
    BOOST_TEST(one.evaluations == two.evaluations);
    BOOST_TEST((one.coefficients.array() == two.coefficients.array()).all());
    BOOST_TEST(one.history.size() == two.history.size());
    for (std::size_t i = 0; i < one.starts.size(); ++i) {
      BOOST_TEST(one.starts[i].seed == two.starts[i].seed);
      BOOST_TEST(one.starts[i].ratio == two.starts[i].ratio);
    }
    o.seed = 43;  // another seed, other starts
    BOOST_TEST(search_worst_case(system, o).starts[0].seed != one.starts[0].seed);
  }
}

BOOST_AUTO_TEST_CASE(evaluation_budget_is_split_over_the_starts) {
  const LinearResponse system(second_order(0.2, 1.0), basis(BasisKind::kFourier, 1, 6, 30.0), "s");
  const SearchSummary r = search_worst_case(system, options(Algorithm::kCrs2, 103, 4));
  BOOST_TEST(r.starts.size() == 4u);
  BOOST_TEST(r.starts[0].evaluations == 26);
  BOOST_TEST(r.starts[3].evaluations == 25);
  BOOST_TEST(r.evaluations == 103);
  for (std::size_t i = 1; i < r.history.size(); ++i) {
    BOOST_TEST(r.history[i].evaluation > r.history[i - 1].evaluation);
    BOOST_TEST(r.history[i].ratio > r.history[i - 1].ratio);
  }
}

BOOST_AUTO_TEST_CASE(seconds_budget_stops_the_search) {
  const LinearResponse system(second_order(0.05, 1.0),
                              basis(BasisKind::kPiecewiseConstant, 1, 200, 100.0), "s");
  SearchOptions o;
  o.algorithm = Algorithm::kCrs2;
  o.budget_seconds = 0.3;
  o.starts = 2;
  const SearchSummary r = search_worst_case(system, o);
  BOOST_TEST(r.time_limited);
  BOOST_TEST(r.time_s < 3.0);
  BOOST_TEST(r.evaluations > 0);
}

BOOST_AUTO_TEST_CASE(ratio_does_not_depend_on_the_energy_for_a_linear_system) {
  const LinearResponse system(coupled_system(), basis(BasisKind::kFourier, 2, 6, 8.0), "coupled");
  SearchOptions o = options(Algorithm::kSlsqp, 300, 1);
  const SearchSummary one = search_worst_case(system, o);
  o.energy = 9.0;
  const SearchSummary nine = search_worst_case(system, o);
  BOOST_TEST(std::abs(nine.ratio / one.ratio - 1.0) <= 1e-9);
  BOOST_TEST(std::abs(nine.coefficients.squaredNorm() - 9.0) <= 1e-12);
}

BOOST_AUTO_TEST_CASE(terminal_storage_of_the_riccati_solution_keeps_the_dissipation_bound) {
  // ẋ = −a x + w, z = x: ‖G‖∞ = 1/a. For γ > 1/a, V = p x² with p = γ²(a − √(a² − γ⁻²)) solves
  // the Riccati equation p²/γ² − 2ap + 1 = 0, and ∫z² + V(x(T)) ≤ γ² ∫w² for every w.
  const double a = 1.0, gamma = 1.5;
  LinearSystem s;
  s.A = Eigen::MatrixXd::Constant(1, 1, -a);
  s.B = s.C = Eigen::MatrixXd::Ones(1, 1);
  s.D = Eigen::MatrixXd::Zero(1, 1);
  const SearchSummary plain = search_worst_case(
      LinearResponse(s, basis(BasisKind::kPiecewiseConstant, 1, 40, 10.0), "first order"),
      options(Algorithm::kMma, 400, 1));
  s.P =
      Eigen::MatrixXd::Constant(1, 1, gamma * gamma * (a - std::sqrt(a * a - 1 / (gamma * gamma))));
  const SearchSummary stored = search_worst_case(
      LinearResponse(s, basis(BasisKind::kPiecewiseConstant, 1, 40, 10.0), "first order"),
      options(Algorithm::kMma, 400, 1));
  BOOST_TEST(plain.ratio <= 1 / (a * a) * (1 + kNoExcess));
  BOOST_TEST(stored.ratio <= gamma * gamma * (1 + kNoExcess));
  BOOST_TEST(stored.response.terminal_storage > 0.0);
  BOOST_TEST(stored.ratio > plain.ratio);
}

BOOST_AUTO_TEST_CASE(a_nonlinear_plug_in_without_gradient) {
  const CubicDamper system(basis(BasisKind::kPiecewiseConstant, 1, 6, 8.0));
  SearchOptions o = options(Algorithm::kBobyqa, 300, 2);
  o.energy = 0.5;
  o.threads = 2;
  const SearchSummary r = search_worst_case(system, o);
  BOOST_TEST(r.ratio <= 1.0 + 1e-6);
  BOOST_TEST(r.ratio >= 0.5);
  expect_config_error([&] { search_worst_case(system, options(Algorithm::kMma, 100)); },
                      "algorithm: mma needs gradients, which cubic damper does not provide");
  SearchOptions mlsl = options(Algorithm::kMlsl, 100);
  mlsl.local_algorithm = Algorithm::kSlsqp;
  expect_config_error([&] { search_worst_case(system, mlsl); }, "slsqp needs gradients");
  const auto e = system.make_evaluator();
  Eigen::VectorXd g(6);
  expect_config_error([&] { e->evaluate(Eigen::VectorXd::Ones(6), &g); }, "provides no gradient");
}

BOOST_AUTO_TEST_CASE(an_evaluation_error_reaches_the_caller) {
  const CubicDamper system(basis(BasisKind::kPiecewiseConstant, 1, 4, 2.0), 5);
  SearchOptions o = options(Algorithm::kBobyqa, 200, 3);
  o.threads = 2;
  try {
    search_worst_case(system, o);
    BOOST_ERROR("no error");
  } catch (const NumericalError& e) {
    BOOST_TEST(contains(e, "cubic damper diverged"));
  }
}

BOOST_AUTO_TEST_CASE(bad_input_gives_clear_errors) {
  const LinearResponse system(second_order(0.2, 1.0), basis(BasisKind::kFourier, 1, 4, 10.0), "s");
  SearchOptions o;
  expect_config_error([&] { search_worst_case(system, o); },
                      "budget: expected --budget-evals or --budget-seconds");
  o.budget_evaluations = 0;
  expect_config_error([&] { search_worst_case(system, o); },
                      "budget-evals: expected a positive number of evaluations, got 0");
  o.budget_evaluations = -5;
  expect_config_error([&] { search_worst_case(system, o); }, "got -5");
  o.budget_evaluations = 2;
  expect_config_error([&] { search_worst_case(system, o); },
                      "expected at least one evaluation per start (4 starts), got 2");
  o.budget_evaluations.reset();
  o.budget_seconds = -1.0;
  expect_config_error([&] { search_worst_case(system, o); },
                      "budget-seconds: expected a positive finite time");
  o = options(Algorithm::kBobyqa, 100);
  o.threads = 0;
  expect_config_error([&] { search_worst_case(system, o); },
                      "threads: must be a whole number in [1, 1024], got 0");
  o.threads = 40000;  // issue 18: was std::terminate when the system refused the threads
  expect_config_error([&] { search_worst_case(system, o); }, "got 40000");
  o = options(Algorithm::kMlsl, 100);
  o.local_algorithm = Algorithm::kCrs2;
  expect_config_error([&] { search_worst_case(system, o); }, "expected a local method for mlsl");
  expect_config_error([] { parse_algorithm("lbfgs"); },
                      "unknown algorithm 'lbfgs' (known: bobyqa, cobyla, nelder-mead, mma, "
                      "slsqp, direct-l, crs2, isres, mlsl)");
  BOOST_TEST(std::string(algorithm_name(parse_algorithm("nelder-mead"))) == "nelder-mead");
  BOOST_TEST(is_local(Algorithm::kSlsqp));
  BOOST_TEST(!is_local(Algorithm::kMlsl));
  BOOST_TEST(uses_gradient(Algorithm::kMma));
  BOOST_TEST(!uses_gradient(Algorithm::kBobyqa));
  expect_config_error([] { parse_basis_kind("wavelet"); },
                      "unknown kind 'wavelet' (known: pwc, fourier)");
  expect_config_error(
      [] {
        LinearResponse(second_order(0.2, 1.0), basis(BasisKind::kPiecewiseConstant, 1, 0, 10.0),
                       "s");
      },
      "disturbance basis: K: expected at least 1 term per channel, got 0");
  expect_config_error(
      [] { LinearResponse(second_order(0.2, 1.0), basis(BasisKind::kFourier, 2, 3, 10.0), "s"); },
      "channels: expected 1 (the inputs of B in s), got 2");
  expect_config_error(
      [] { LinearResponse(second_order(0.2, 1.0), basis(BasisKind::kFourier, 1, 3, 0.0), "s"); },
      "horizon: expected a positive finite time");
  expect_config_error(
      [] {
        LinearResponse(second_order(0.2, 1.0), basis(BasisKind::kPiecewiseConstant, 1, 3, 1.0, 2),
                       "s");
      },
      "first harmonic: applies to the fourier basis only");
  const auto e = system.make_evaluator();
  expect_config_error([&] { e->evaluate(Eigen::VectorXd::Ones(3), nullptr); },
                      "disturbance coefficients: expected 4, got 3");
}

BOOST_AUTO_TEST_CASE(report_json_and_csv) {
  const LinearSystem s = second_order(0.2, 1.0);
  const DisturbanceBasis b = basis(BasisKind::kPiecewiseConstant, 1, 5, 10.0);
  const LinearResponse system(s, b, "s");
  const SearchOptions o = options(Algorithm::kBobyqa, 200, 2);
  const SearchSummary r = search_worst_case(system, o);
  ReportContext context{system.describe(),
                        b,
                        o,
                        1,
                        gain::hinf_norm(s).norm,
                        "H-infinity norm",
                        1e-9,
                        "hinfcon worst-case --linear s.toml"};
  const nlohmann::json j = nlohmann::json::parse(worst_case_json(r, context));
  BOOST_TEST(j["ratio"].get<double>() == r.ratio);
  BOOST_TEST(j["exceeded"].get<bool>() == false);
  BOOST_TEST(j["evaluations"].get<long>() == r.evaluations);
  BOOST_TEST(j["reproduce"].get<std::string>() == context.command);
  BOOST_TEST(j["history"].size() == r.history.size());
  BOOST_TEST(j["coefficients"].size() == 5u);
  BOOST_TEST(j["search"]["deterministic"].get<bool>());
  context.bound = 0.5 * r.gain();
  BOOST_TEST(bound_exceeded(r, context));
  const std::string csv = disturbance_csv(b, r.coefficients);
  BOOST_TEST(csv.rfind("t,w1\n0,", 0) == 0u);
  BOOST_TEST(std::count(csv.begin(), csv.end(), '\n') == 11);
}
