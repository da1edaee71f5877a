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
// which is linear in φ: I V = Y_I(V) φ (inertia_regressor).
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
template <class T>
using M6x10 = Eigen::Matrix<T, 6, 10>;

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

// Y_I(V) with I(φ) V = Y_I(V) φ for the parameter order of φ above.
template <class T>
M6x10<T> inertia_regressor(const V6<T>& V) {
  const T& wx = V[0];
  const T& wy = V[1];
  const T& wz = V[2];
  const T zero(0.0);
  M6x10<T> Y;
  Y.setConstant(zero);
  Y.template block<3, 3>(0, 1) = -skew<T>(V.template tail<3>());
  Y.template block<3, 3>(3, 1) = skew<T>(V.template head<3>());
  Y.template block<3, 1>(3, 0) = V.template tail<3>();
  // I ω with I = [Ixx Ixy Ixz; Ixy Iyy Iyz; Ixz Iyz Izz].
  Y(0, 4) = wx;
  Y(0, 5) = wy;
  Y(0, 6) = wz;
  Y(1, 5) = wx;
  Y(1, 7) = wy;
  Y(1, 8) = wz;
  Y(2, 6) = wx;
  Y(2, 8) = wy;
  Y(2, 9) = wz;
  return Y;
}

}  // namespace hinfcon::spatial
