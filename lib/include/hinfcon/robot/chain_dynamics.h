#pragma once
// Kinematics and dynamics of a serial chain of revolute joints, written once as templates on the
// scalar T (double, or ceres::Jet for derivatives), with every array on the stack.
//
// Joint i (0-based) turns link i relative to link i−1 (the base for i = 0). The pose of link
// frame i in frame i−1 is X_i(θ_i) = P_i · Rot(k_i, θ_i) · Q_i with P_i, Q_i fixed and k_i the unit
// joint axis. Rodrigues' formula Rot(k, θ) = 𝟙 + sin θ K + (1 − cos θ) K², K = [k]×, gives
//   R_i(θ) = R0 + sin θ R1 + (1 − cos θ) R2,    p_i(θ) = p0 + sin θ p1 + (1 − cos θ) p2,
//   R0 = R_P R_Q,  R1 = R_P K R_Q,  R2 = R_P K² R_Q,
//   p0 = p_P + R_P p_Q,  p1 = R_P K p_Q,  p2 = R_P K² p_Q.
// The joint's motion subspace in link frame i is S_i = Ad(Q_i⁻¹) (k_i; 0), so the body velocity
// of link i is V_i = X_i⁻¹ V_{i−1} + S_i θ̇_i (spatial.h for the algebra).
//
// Dynamics in the Slotine–Li form of (8), τ = M(θ) a + C(θ, θ̇) b + G(θ), by one Newton–Euler pass
// (Echeandia & Wensing, "Numerical methods to compute the Coriolis matrix and Christoffel symbols
// for rigid-body systems", J. Comput. Nonlinear Dyn. 16(9), 2021):
//   V_i = X_i⁻¹ V_{i−1} + S_i θ̇_i,  W_i = X_i⁻¹ W_{i−1} + S_i b_i,        (V_{−1} = W_{−1} = 0)
//   A_i = X_i⁻¹ A_{i−1} + S_i a_i + V_i × S_i b_i,                        (A_{−1} = (0; −g))
//   f_i = I_i A_i + B_i(V_i) W_i,  B(V) W = ½ [V ×* (I W) − I (V × W) + W ×* (I V)],
//   f_{i−1} += X_i^* f_i,  τ_i = S_iᵀ f_i.
// Here A_i = J_i a + J̇_i b (J̇ the ground-frame derivative), and the C this defines satisfies
// C(θ, x) y = C(θ, y) x and Ṁ = C + Cᵀ. Those two properties single out the Christoffel form
//   C_ij = Σ_k ½ (∂M_ij/∂θ_k + ∂M_ik/∂θ_j − ∂M_jk/∂θ_i) θ̇_k,
// so Ṁ − 2C is skew (Property 2), and C b comes without forming C.
//
// The regressor: link i adds (J_i e_k)ᵀ f_i to τ_k, J_i e_k = X_{i←k} S_k being the body Jacobian
// column, and with V ×* = −(V ×)ᵀ,
//   (J_i e_k)ᵀ f_i = xᵀ I_i A'_i − ½ (V_i × x)ᵀ I_i W_i − ½ (W_i × x)ᵀ I_i V_i,
//   x = J_i e_k,  A'_i = A_i − ½ V_i × W_i,
// each term a form yᵀ I z = β(y, z)ᵀ φ_i linear in link i's parameters (spatial.h). So rows
// 10i..10i+9, column k of Ω1 are β(x, A'_i) − ½ β(V_i × x, W_i) − ½ β(W_i × x, V_i) for k ≤ i.
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "hinfcon/common/types.h"
#include "hinfcon/robot/spatial.h"

namespace hinfcon {

// Constant description of a chain in the form the algorithms use (see the file comment).
template <class T>
struct ChainModel {
  int n = 0;
  std::array<spatial::M3<T>, kMaxDof> R0, R1, R2;
  std::array<spatial::V3<T>, kMaxDof> p0, p1, p2;
  std::array<spatial::V6<T>, kMaxDof> S;
  std::array<spatial::V3<T>, kMaxDof> axis_point;  // a point of joint axis i, link frame i
  std::array<spatial::RigidBodyInertia<T>, kMaxDof> inertia;  // link i about its frame origin
  spatial::V3<T> gravity;  // gravitational acceleration, base frame (m/s²)
  spatial::V3<T> tool;     // end-effector point, last link frame (m)

  template <class U>
  ChainModel<U> cast() const {
    ChainModel<U> c;
    c.n = n;
    for (int i = 0; i < kMaxDof; ++i) {
      c.R0[i] = R0[i].template cast<U>();
      c.R1[i] = R1[i].template cast<U>();
      c.R2[i] = R2[i].template cast<U>();
      c.p0[i] = p0[i].template cast<U>();
      c.p1[i] = p1[i].template cast<U>();
      c.p2[i] = p2[i].template cast<U>();
      c.S[i] = S[i].template cast<U>();
      c.axis_point[i] = axis_point[i].template cast<U>();
      c.inertia[i] = {U(inertia[i].m), inertia[i].h.template cast<U>(),
                      inertia[i].I.template cast<U>()};
    }
    c.gravity = gravity.template cast<U>();
    c.tool = tool.template cast<U>();
    return c;
  }
};

template <class T>
using PoseArray = std::array<spatial::Pose<T>, kMaxDof>;
template <class T>
using MotionArray = std::array<spatial::V6<T>, kMaxDof>;
template <class T>
using JacobianP = Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxDof>;

// X_i(θ_i) for every joint.
template <class T>
void chain_joint_poses(const ChainModel<T>& m, const T* q, PoseArray<T>& X) {
  using std::cos;
  using std::sin;
  for (int i = 0; i < m.n; ++i) {
    const T s = sin(q[i]), vc = T(1.0) - cos(q[i]);
    X[i].R = m.R0[i] + s * m.R1[i] + vc * m.R2[i];
    X[i].p = m.p0[i] + s * m.p1[i] + vc * m.p2[i];
  }
}

// Pose of link frame `link` in the base frame: X_0 X_1 ⋯ X_link.
template <class T>
spatial::Pose<T> chain_link_pose(const ChainModel<T>& m, const PoseArray<T>& X, int link) {
  spatial::Pose<T> P = X[0];
  for (int i = 1; i <= link && i < m.n; ++i) P = spatial::compose(P, X[i]);
  return P;
}

// Body velocities V_i = J_i θ̇ of every link, in link coordinates.
template <class T>
void chain_velocities(const ChainModel<T>& m, const PoseArray<T>& X, const T* qd,
                      MotionArray<T>& V) {
  spatial::V6<T> v = spatial::V6<T>::Constant(T(0.0));
  for (int i = 0; i < m.n; ++i) {
    v = spatial::motion_to_child(X[i], v) + m.S[i] * qd[i];
    V[i] = v;
  }
}

namespace detail {
// B(V) W = ½ [V ×* (I W) − I (V × W) + W ×* (I V)].
template <class T>
spatial::V6<T> christoffel_b(const spatial::RigidBodyInertia<T>& I, const spatial::V6<T>& V,
                             const spatial::V6<T>& W) {
  return T(0.5) *
         (spatial::cross_force(V, spatial::V6<T>(I * W)) - I * spatial::cross_motion(V, W) +
          spatial::cross_force(W, spatial::V6<T>(I * V)));
}
}  // namespace detail

// τ = M(θ) a + C(θ, θ̇) b + G(θ) (G omitted when with_gravity is false), by the Newton–Euler pass of
// the file comment. @note See Eq. (8).
template <class T>
void chain_slotine_li(const ChainModel<T>& m, const PoseArray<T>& X, const T* qd, const T* a,
                      const T* b, bool with_gravity, T* tau) {
  using spatial::V6;
  MotionArray<T> f;
  V6<T> V = V6<T>::Constant(T(0.0)), W = V, A = V;
  if (with_gravity) A.template tail<3>() = -m.gravity;
  for (int i = 0; i < m.n; ++i) {
    const V6<T> Sb = m.S[i] * b[i];
    V = spatial::motion_to_child(X[i], V) + m.S[i] * qd[i];
    W = spatial::motion_to_child(X[i], W) + Sb;
    A = spatial::motion_to_child(X[i], A) + m.S[i] * a[i] + spatial::cross_motion(V, Sb);
    f[i] = m.inertia[i] * A + detail::christoffel_b(m.inertia[i], V, W);
  }
  for (int i = m.n - 1; i >= 0; --i) {
    tau[i] = m.S[i].dot(f[i]);
    if (i > 0) f[i - 1] += spatial::force_to_parent(X[i], f[i]);
  }
}

// G(θ): the Newton–Euler pass with θ̇ = a = b = 0.
template <class T>
void chain_gravity(const ChainModel<T>& m, const PoseArray<T>& X, T* G) {
  using spatial::V6;
  MotionArray<T> f;
  V6<T> A = V6<T>::Constant(T(0.0));
  A.template tail<3>() = -m.gravity;
  for (int i = 0; i < m.n; ++i) {
    A = spatial::motion_to_child(X[i], A);
    f[i] = m.inertia[i] * A;
  }
  for (int i = m.n - 1; i >= 0; --i) {
    G[i] = m.S[i].dot(f[i]);
    if (i > 0) f[i - 1] += spatial::force_to_parent(X[i], f[i]);
  }
}

// M(θ) by the composite-rigid-body algorithm (Featherstone 2008, Table 6.2):
//   I^c_i = I_i + X_{i+1}^* I^c_{i+1} X_{i+1}⁻¹,  M_ij = S_jᵀ X_{j←i}^* I^c_i S_i  (j ≤ i).
template <class T>
void chain_mass_matrix(const ChainModel<T>& m, const PoseArray<T>& X, MatN<T>& M) {
  std::array<spatial::RigidBodyInertia<T>, kMaxDof> Ic;
  Ic[m.n - 1] = m.inertia[m.n - 1];
  for (int i = m.n - 1; i > 0; --i) Ic[i - 1] = m.inertia[i - 1] + Ic[i].to_parent(X[i]);
  for (int i = 0; i < m.n; ++i) {
    spatial::V6<T> F = Ic[i] * m.S[i];
    M(i, i) = m.S[i].dot(F);
    for (int j = i; j > 0; --j) {
      F = spatial::force_to_parent(X[j], F);
      M(i, j - 1) = m.S[j - 1].dot(F);
      M(j - 1, i) = M(i, j - 1);
    }
  }
}

// C(θ, θ̇) column by column: column j is the Newton–Euler pass with a = 0, b = e_j, no gravity.
template <class T>
void chain_coriolis(const ChainModel<T>& m, const PoseArray<T>& X, const T* qd, MatN<T>& C) {
  using spatial::V6;
  MotionArray<T> V, f;
  chain_velocities(m, X, qd, V);
  for (int j = 0; j < m.n; ++j) {
    V6<T> W = m.S[j];
    V6<T> A = spatial::cross_motion(V[j], W);
    for (int i = 0; i < j; ++i) f[i].setConstant(T(0.0));
    for (int i = j; i < m.n; ++i) {
      if (i > j) {
        W = spatial::motion_to_child(X[i], W);
        A = spatial::motion_to_child(X[i], A);
      }
      f[i] = m.inertia[i] * A + detail::christoffel_b(m.inertia[i], V[i], W);
    }
    for (int i = m.n - 1; i >= 0; --i) {
      C(i, j) = m.S[i].dot(f[i]);
      if (i > 0) f[i - 1] += spatial::force_to_parent(X[i], f[i]);
    }
  }
}

// (8): Ω1 (10n × n) with Ω1ᵀ Φ1 = M a + C(θ, θ̇) b + G; rows 10i..10i+9 belong to link i's
// parameters [m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz] (spatial.h).
template <class T>
void chain_regressor(const ChainModel<T>& m, const PoseArray<T>& X, const T* qd, const T* a,
                     const T* b, MatPN<T>& Omega1) {
  using spatial::V6;
  MotionArray<T> J;  // columns of the body Jacobian of the current link
  V6<T> V = V6<T>::Constant(T(0.0)), W = V, A = V;
  A.template tail<3>() = -m.gravity;
  for (int i = 0; i < m.n; ++i) {
    const V6<T> Sb = m.S[i] * b[i];
    V = spatial::motion_to_child(X[i], V) + m.S[i] * qd[i];
    W = spatial::motion_to_child(X[i], W) + Sb;
    A = spatial::motion_to_child(X[i], A) + m.S[i] * a[i] + spatial::cross_motion(V, Sb);
    for (int k = 0; k < i; ++k) J[k] = spatial::motion_to_child(X[i], J[k]);
    J[i] = m.S[i];
    const V6<T> Ap = A - T(0.5) * spatial::cross_motion(V, W);
    for (int k = 0; k <= i; ++k)
      Omega1.template block<10, 1>(10 * i, k) =
          spatial::inertia_bilinear(J[k], Ap) -
          T(0.5) * (spatial::inertia_bilinear(spatial::cross_motion(V, J[k]), W) +
                    spatial::inertia_bilinear(spatial::cross_motion(W, J[k]), V));
    for (int k = i + 1; k < m.n; ++k) Omega1.template block<10, 1>(10 * i, k).setConstant(T(0.0));
  }
}

// End-effector point p = X_0 ⋯ X_{n−1} tool in the base frame and its Jacobian, column i being
// z_i × (p − o_i) for the joint axis direction z_i through the point o_i (base frame).
template <class T>
void chain_tool_kinematics(const ChainModel<T>& m, const PoseArray<T>& X, spatial::V3<T>& p,
                           JacobianP<T>& Jp) {
  std::array<spatial::V3<T>, kMaxDof> z, o;
  spatial::Pose<T> P = X[0];
  for (int i = 0; i < m.n; ++i) {
    if (i > 0) P = spatial::compose(P, X[i]);
    z[i] = P.R * m.S[i].template head<3>();
    o[i] = P.p + P.R * m.axis_point[i];
  }
  p = P.p + P.R * m.tool;
  for (int i = 0; i < m.n; ++i) Jp.col(i) = z[i].cross(p - o[i]);
}

}  // namespace hinfcon
