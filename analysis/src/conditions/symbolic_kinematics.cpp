#include "symbolic_kinematics.h"

#include <cmath>

namespace hinfcon::conditions::detail {

namespace {

using M3 = std::array<std::array<GiNaC::ex, 3>, 3>;
using V3 = std::array<GiNaC::ex, 3>;

// A constant as an exact 0, 1 or −1 where it is one (to round-off), otherwise as a float.
GiNaC::ex constant(double v) {
  if (std::abs(v) < 1e-15) return 0;
  if (v == 1.0) return 1;
  if (v == -1.0) return -1;
  return GiNaC::numeric(v);
}

M3 matrix(const Eigen::Matrix3d& A) {
  M3 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = constant(A(i, j));
  return out;
}

V3 vector(const Eigen::Vector3d& a) { return {constant(a[0]), constant(a[1]), constant(a[2])}; }

}  // namespace

std::array<GiNaC::ex, 3> tool_point(const ChainModel<double>& m, const std::vector<GiNaC::ex>& q) {
  M3 R;  // P.R, base frame ← link frame
  V3 p;  // P.p
  for (int i = 0; i < m.n; ++i) {
    const GiNaC::ex s = GiNaC::sin(q[i]), vc = 1 - GiNaC::cos(q[i]);
    const M3 R0 = matrix(m.R0[i]), R1 = matrix(m.R1[i]), R2 = matrix(m.R2[i]);
    const V3 p0 = vector(m.p0[i]), p1 = vector(m.p1[i]), p2 = vector(m.p2[i]);
    M3 Xr;
    V3 Xp;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) Xr[a][b] = R0[a][b] + s * R1[a][b] + vc * R2[a][b];
      Xp[a] = p0[a] + s * p1[a] + vc * p2[a];
    }
    if (i == 0) {
      R = Xr;
      p = Xp;
      continue;
    }
    M3 Rn;
    V3 pn;
    for (int a = 0; a < 3; ++a) {  // compose: (R, p) ∘ (Xr, Xp) = (R Xr, p + R Xp)
      pn[a] = p[a];
      for (int b = 0; b < 3; ++b) {
        Rn[a][b] = 0;
        for (int c = 0; c < 3; ++c) Rn[a][b] += R[a][c] * Xr[c][b];
        pn[a] += R[a][b] * Xp[b];
      }
    }
    R = Rn;
    p = pn;
  }
  const V3 tool = vector(m.tool);
  V3 out = p;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) out[a] += R[a][b] * tool[b];
  return out;
}

}  // namespace hinfcon::conditions::detail
