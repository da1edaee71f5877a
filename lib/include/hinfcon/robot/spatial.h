#pragma once
// Spatial (6-D) vector algebra in body coordinates, after Featherstone, "Rigid Body Dynamics
// Algorithms" (2008), ch. 2, templated on the scalar (double or ceres::Jet).
//
// A motion vector V = (ω; v) holds the angular velocity and the velocity of the body point at the
// origin of the frame it is expressed in; a force vector F = (n; f) holds the moment about that
// origin and the resultant. Their pairing Fᵀ V is power.
//   V × W  = (ω × ω_W;  ω × v_W + v × ω_W)              (motion cross product)
//   V ×* F = (ω × n + v × f;  ω × f)                     (force cross product, = −(V×)ᵀ F)
// A rigid body's inertia about the frame origin is given by the ten parameters
//   φ = [m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz],   h = m c,
// where c is the centre of mass and I = I_c + m (cᵀc 𝟙 − c cᵀ) the inertia tensor about the origin
// (I_xy is the tensor entry, −∫xy dm); its momentum for motion V is
//   I V = (I ω + h × v;  m v − h × ω),
// and the kinetic-energy form xᵀ I y of two motion vectors is linear in φ: xᵀ I y = β(x, y)ᵀ φ
// (inertia_bilinear).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hinfcon::spatial {

template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <class T>
using V6 = Eigen::Matrix<T, 6, 1>;
template <class T>
using V10 = Eigen::Matrix<T, 10, 1>;

// Frame b seen from frame a: x_a = R x_b + p.
template <class T>
struct Pose {
  M3<T> R;
  V3<T> p;
};

// a_T_b · b_T_c = a_T_c.
template <class T>
Pose<T> compose(const Pose<T>& ab, const Pose<T>& bc) {
  return {ab.R * bc.R, ab.p + ab.R * bc.p};
}

// Motion vector of frame a (coordinates a) re-expressed in frame b, X = a_T_b:
//   ω_b = Rᵀ ω,  v_b = Rᵀ (v + ω × p).
template <class T>
V6<T> motion_to_child(const Pose<T>& X, const V6<T>& V) {
  const V3<T> w = V.template head<3>();
  V6<T> out;
  out.template head<3>() = X.R.transpose() * w;
  out.template tail<3>() = X.R.transpose() * (V.template tail<3>() + w.cross(X.p));
  return out;
}

// Force vector in frame b re-expressed in frame a, X = a_T_b (the dual of motion_to_child):
//   f_a = R f,  n_a = R n + p × R f.
template <class T>
V6<T> force_to_parent(const Pose<T>& X, const V6<T>& F) {
  const V3<T> f = X.R * F.template tail<3>();
  V6<T> out;
  out.template head<3>() = X.R * F.template head<3>() + X.p.cross(f);
  out.template tail<3>() = f;
  return out;
}

template <class T>
V6<T> cross_motion(const V6<T>& V, const V6<T>& W) {
  const V3<T> w = V.template head<3>(), v = V.template tail<3>();
  V6<T> out;
  out.template head<3>() = w.cross(W.template head<3>());
  out.template tail<3>() = w.cross(W.template tail<3>()) + v.cross(W.template head<3>());
  return out;
}

template <class T>
V6<T> cross_force(const V6<T>& V, const V6<T>& F) {
  const V3<T> w = V.template head<3>(), v = V.template tail<3>();
  V6<T> out;
  out.template head<3>() = w.cross(F.template head<3>()) + v.cross(F.template tail<3>());
  out.template tail<3>() = w.cross(F.template tail<3>());
  return out;
}

// [x]× with [x]× y = x × y.
template <class T>
M3<T> skew(const V3<T>& x) {
  M3<T> S;
  S << T(0.0), -x[2], x[1], x[2], T(0.0), -x[0], -x[1], x[0], T(0.0);
  return S;
}

// The inertia of a rigid body about a frame origin, in that frame's coordinates.
template <class T>
struct RigidBodyInertia {
  T m;
  V3<T> h;  // m c
  M3<T> I;  // about the origin

  static RigidBodyInertia from_parameters(const V10<T>& phi) {
    RigidBodyInertia r;
    r.m = phi[0];
    r.h = phi.template segment<3>(1);
    r.I << phi[4], phi[5], phi[6], phi[5], phi[7], phi[8], phi[6], phi[8], phi[9];
    return r;
  }
  V10<T> parameters() const {
    V10<T> phi;
    phi << m, h[0], h[1], h[2], I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
    return phi;
  }
  // I V = (I ω + h × v;  m v − h × ω).
  V6<T> operator*(const V6<T>& V) const {
    const V3<T> w = V.template head<3>(), v = V.template tail<3>();
    V6<T> out;
    out.template head<3>() = I * w + h.cross(v);
    out.template tail<3>() = m * v - h.cross(w);
    return out;
  }
  RigidBodyInertia operator+(const RigidBodyInertia& o) const {
    return {m + o.m, h + o.h, I + o.I};
  }
  // The same body about the origin of frame a, X = a_T_b (generalised parallel-axis theorem):
  //   h_a = R h + m p,  I_a = R I Rᵀ − m [p]×² − [p]×[R h]× − [R h]×[p]×.
  RigidBodyInertia to_parent(const Pose<T>& X) const {
    const V3<T> Rh = X.R * h;
    const M3<T> P = skew<T>(X.p), H = skew<T>(Rh);
    return {m, Rh + m * X.p, X.R * I * X.R.transpose() - m * (P * P) - P * H - H * P};
  }
};

// β(x, y) with xᵀ I(φ) y = β(x, y)ᵀ φ for x = (ω_x; v_x), y = (ω_y; v_y):
//   xᵀ I y = m v_x·v_y + h·(v_y × ω_x + v_x × ω_y) + ω_xᵀ I ω_y.
template <class T>
V10<T> inertia_bilinear(const V6<T>& x, const V6<T>& y) {
  const V3<T> wx = x.template head<3>(), vx = x.template tail<3>();
  const V3<T> wy = y.template head<3>(), vy = y.template tail<3>();
  V10<T> b;
  b[0] = vx.dot(vy);
  b.template segment<3>(1) = vy.cross(wx) + vx.cross(wy);
  b[4] = wx[0] * wy[0];
  b[5] = wx[0] * wy[1] + wx[1] * wy[0];
  b[6] = wx[0] * wy[2] + wx[2] * wy[0];
  b[7] = wx[1] * wy[1];
  b[8] = wx[1] * wy[2] + wx[2] * wy[1];
  b[9] = wx[2] * wy[2];
  return b;
}

}  // namespace hinfcon::spatial
