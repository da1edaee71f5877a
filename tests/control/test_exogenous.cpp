#define BOOST_TEST_MODULE exogenous
// The fourier disturbance term (control/exogenous.h) evaluated by the angle-addition recurrence
// (exogenous.cpp: fourier_value) against the direct formula Σ c_k φ_k(t − t0), φ_k the
// orthonormal basis of L²(0, P) — once as written here from the definition, once as the worst-case
// search's own basis (worstcase::DisturbanceBasis::evaluate, an independent implementation) —
// over first harmonics 0, 1, 7 and 1000, up to 400 terms, at times spread over the period and
// its ends.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "hinfcon/analysis/worstcase/disturbance_basis.h"
#include "hinfcon/common/types.h"
#include "hinfcon/control/exogenous.h"

using namespace hinfcon;

namespace {

// The definition (exogenous.h), one cos or sin per term.
double direct(const std::vector<double>& a, double t) {
  if (t < a[0] || t > a[1]) return 0.0;
  const double P = a[1] - a[0], s = t - a[0];
  const int h0 = static_cast<int>(a[2]), K = static_cast<int>(a.size()) - 3;
  double w = 0.0;
  for (int k = 0; k < K; ++k) {
    const int slot = h0 == 0 ? k : k + 2 * h0 - 1;
    const int h = (slot + 1) / 2;
    if (slot == 0) {
      w += a[3 + k] / std::sqrt(P);
    } else {
      const double ph = 2.0 * kPi * h * s / P;
      w += a[3 + k] * std::sqrt(2.0 / P) * (slot % 2 == 1 ? std::cos(ph) : std::sin(ph));
    }
  }
  return w;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_fourier_recurrence_equals_the_direct_formula) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double eps = std::numeric_limits<double>::epsilon();
  int checked = 0;
  for (int h0 : {0, 1, 7, 1000})
    for (int K : {1, 2, 5, 40, 400}) {
      DisturbanceTerm term;
      term.kind = SignalKind::kFourier;
      const double t0 = 0.5, P = 20.0;
      term.args = {t0, t0 + P, static_cast<double>(h0)};
      double sum_abs = 0.0;
      for (int k = 0; k < K; ++k) {
        term.args.push_back(normal(rng));
        sum_abs += std::abs(term.args.back());
      }
      term.validate("test");
      worstcase::DisturbanceBasis basis;
      basis.kind = worstcase::BasisKind::kFourier;
      basis.channels = 1;
      basis.terms = K;
      basis.horizon = P;
      basis.first_harmonic = h0;
      const Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(term.args.data() + 3, K);
      // Tolerance: both sides evaluate cos and sin at arguments rounded to a few ulps of the
      // largest phase 2π h_max (the direct formula's own rounding, ε per unit of phase), and the
      // recurrence adds about 2ε per harmonic between reseeds (64, exogenous.cpp); each term is
      // at most |c_k| √(2/P).
      const int h_max = (K + (h0 == 0 ? 0 : 2 * h0 - 1)) / 2 + 1;
      const double tol = (2.0 * 64 + 8.0 + 4.0 * 2.0 * kPi * h_max) * eps * sum_abs *
                         std::sqrt(2.0 / P);
      for (int i = 0; i <= 200; ++i) {
        const double t = t0 + P * i / 200.0 + (i % 7) * 1e-3 * (i < 200 ? 1.0 : 0.0);
        const double want = direct(term.args, t), got = term.value(t, t0);
        BOOST_TEST(std::abs(got - want) <= tol, "h0 " << h0 << ", K " << K << ", t " << t
                                                      << ": " << got << " vs " << want);
        Eigen::VectorXd w(1);
        basis.evaluate(c, t - t0, w);
        BOOST_TEST(std::abs(got - w[0]) <= tol, "basis: h0 " << h0 << ", K " << K);
        ++checked;
      }
      // outside [t0, t0 + P] the term is 0
      BOOST_TEST(term.value(t0 - 1e-9, t0) == 0.0);
      BOOST_TEST(term.value(t0 + P + 1e-9, t0) == 0.0);
    }
  BOOST_TEST(checked == 4 * 5 * 201);
}
