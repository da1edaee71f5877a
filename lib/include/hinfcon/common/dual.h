#pragma once
// Forward-mode dual numbers a + Σ v_k ε_k over any scalar S (double, an interval, or another
// Dual), so that the storage V0 (40), the constraint's J and J̇ and the whole HJI left-hand side
// are differentiated exactly on doubles and enclosed with their derivatives on intervals. ceres::Jet
// is not used here because it needs <cmath> functions of its scalar with double-only overloads.
// Eigen::NumTraits<Dual> below lets the section laws' templates run on Eigen matrices of Duals.
#include <array>
#include <cmath>

#include <Eigen/Core>

namespace hinfcon {

template <class S, int N>
struct Dual {
  S a{};
  std::array<S, N> v{};

  Dual() = default;
  Dual(double c) : a(S(c)) { v.fill(S(0.0)); }  // NOLINT: constants lift implicitly
  Dual(const S& c, int k) : a(c) {
    v.fill(S(0.0));
    v[k] = S(1.0);
  }
  template <class U = S, class = std::enable_if_t<!std::is_same<U, double>::value>>
  Dual(const S& c) : a(c) {  // NOLINT
    v.fill(S(0.0));
  }
};

template <class S, int N>
Dual<S, N> operator+(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a + y.a;
  for (int k = 0; k < N; ++k) r.v[k] = x.v[k] + y.v[k];
  return r;
}
template <class S, int N>
Dual<S, N> operator-(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a - y.a;
  for (int k = 0; k < N; ++k) r.v[k] = x.v[k] - y.v[k];
  return r;
}
template <class S, int N>
Dual<S, N> operator-(const Dual<S, N>& x) {
  Dual<S, N> r;
  r.a = -x.a;
  for (int k = 0; k < N; ++k) r.v[k] = -x.v[k];
  return r;
}
template <class S, int N>
Dual<S, N> operator*(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a * y.a;
  for (int k = 0; k < N; ++k) r.v[k] = x.v[k] * y.a + x.a * y.v[k];
  return r;
}
template <class S, int N>
Dual<S, N> operator/(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a / y.a;
  for (int k = 0; k < N; ++k) r.v[k] = (x.v[k] - r.a * y.v[k]) / y.a;
  return r;
}
// Mixed with double.
template <class S, int N>
Dual<S, N> operator+(const Dual<S, N>& x, double c) { return x + Dual<S, N>(c); }
template <class S, int N>
Dual<S, N> operator+(double c, const Dual<S, N>& x) { return Dual<S, N>(c) + x; }
template <class S, int N>
Dual<S, N> operator-(const Dual<S, N>& x, double c) { return x - Dual<S, N>(c); }
template <class S, int N>
Dual<S, N> operator-(double c, const Dual<S, N>& x) { return Dual<S, N>(c) - x; }
template <class S, int N>
Dual<S, N> operator*(const Dual<S, N>& x, double c) {
  Dual<S, N> r;
  r.a = x.a * c;
  for (int k = 0; k < N; ++k) r.v[k] = x.v[k] * c;
  return r;
}
template <class S, int N>
Dual<S, N> operator*(double c, const Dual<S, N>& x) { return x * c; }
template <class S, int N>
Dual<S, N> operator/(const Dual<S, N>& x, double c) { return x * (1.0 / c); }
template <class S, int N>
Dual<S, N> operator/(double c, const Dual<S, N>& x) { return Dual<S, N>(c) / x; }
template <class S, int N>
Dual<S, N>& operator+=(Dual<S, N>& x, const Dual<S, N>& y) { return x = x + y; }
template <class S, int N>
Dual<S, N>& operator-=(Dual<S, N>& x, const Dual<S, N>& y) { return x = x - y; }
template <class S, int N>
Dual<S, N>& operator*=(Dual<S, N>& x, const Dual<S, N>& y) { return x = x * y; }

template <class S, int N>
Dual<S, N> sin(const Dual<S, N>& x) {
  using std::cos;
  using std::sin;
  Dual<S, N> r;
  r.a = sin(x.a);
  const S c = cos(x.a);
  for (int k = 0; k < N; ++k) r.v[k] = c * x.v[k];
  return r;
}
template <class S, int N>
Dual<S, N> cos(const Dual<S, N>& x) {
  using std::cos;
  using std::sin;
  Dual<S, N> r;
  r.a = cos(x.a);
  const S s = -sin(x.a);
  for (int k = 0; k < N; ++k) r.v[k] = s * x.v[k];
  return r;
}
template <class S, int N>
Dual<S, N> sqrt(const Dual<S, N>& x) {
  using std::sqrt;
  Dual<S, N> r;
  r.a = sqrt(x.a);
  const S h = S(0.5) / r.a;
  for (int k = 0; k < N; ++k) r.v[k] = h * x.v[k];
  return r;
}

}  // namespace hinfcon

namespace Eigen {

template <class S, int N>
struct NumTraits<hinfcon::Dual<S, N>> : NumTraits<double> {
  using Real = hinfcon::Dual<S, N>;
  using NonInteger = hinfcon::Dual<S, N>;
  using Nested = hinfcon::Dual<S, N>;
  using Literal = hinfcon::Dual<S, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (N + 1) * NumTraits<S>::ReadCost,
    AddCost = (N + 1) * NumTraits<S>::AddCost,
    MulCost = (2 * N + 1) * NumTraits<S>::MulCost + N * NumTraits<S>::AddCost
  };
};

}  // namespace Eigen
