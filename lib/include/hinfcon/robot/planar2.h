#pragma once
// The two-link planar arm of the reference scenario (scenarios/planar2-wall.md), written once as
// templates on the scalar so the same code runs on double and on ceres::Jet.
//
// Rigid-body parameters (p = 5):
//   Φ1 = [m1 lc1² + m2 l1² + I1, m2 lc2² + I2, m2 l1 lc2, m1 lc1 + m2 l1, m2 lc2]
//   M11 = Φ1₁ + Φ1₂ + 2Φ1₃ cos θ2,  M12 = Φ1₂ + Φ1₃ cos θ2,  M22 = Φ1₂,
//   C from the Christoffel symbols of M (h = −Φ1₃ sin θ2):
//     C = [h θ̇2, h (θ̇1 + θ̇2); −h θ̇1, 0],
//   G = ∂U/∂θ with U = −g·(m1 p_c1 + m2 p_c2) for a gravity vector g = (gx, gy) in the plane:
//     G1 = gx(Φ1₄ s1 + Φ1₅ s12) − gy(Φ1₄ c1 + Φ1₅ c12),  G2 = Φ1₅(gx s12 − gy c12).
//   With g = (0, −9.81) this is the G of the vertical variant.
#include <cmath>
#include <memory>

#include <Eigen/Core>

#include "hinfcon/robot/robot_model.h"

namespace hinfcon {

struct Planar2Params {
  double l1 = 1.0, l2 = 1.0;    // link lengths, m
  double lc1 = 0.5, lc2 = 0.5;  // joint to centre of mass, m
  double m1 = 1.0, m2 = 1.0;    // masses, kg
  double I1 = 1.0 / 12, I2 = 1.0 / 12;  // inertia about the centre of mass, kg m²
  double gx = 0.0, gy = 0.0;    // gravity acceleration in the plane, m/s²

  // Φ1 of the table above.
  Eigen::Matrix<double, 5, 1> phi() const;
};

// The sines and cosines of θ1, θ1 + θ2 and θ2 that the maths below use, in scalar T.
template <class T>
struct Planar2Trig {
  T s1, c1, s12, c12, s2, c2;
  static Planar2Trig of(const T* q) {
    using std::cos;
    using std::sin;
    return {sin(q[0]), cos(q[0]), sin(q[0] + q[1]), cos(q[0] + q[1]), sin(q[1]), cos(q[1])};
  }
};

// The maths, templated on the scalar T (double or ceres::Jet). Φ is a 5-vector of T or double.
// Each function is written once on Planar2Trig; the overloads on θ compute it first. Planar2Arm
// passes the trigonometry of the last θ it saw (planar2.cpp): one instant evaluates M, C, G, the
// regressor and the kinematics at one θ.
struct Planar2Maths {
  double l1, l2, gx, gy;

  template <class T, class P>
  void mass_matrix(const Planar2Trig<T>& tr, const P* phi, T* M /* row-major 2×2 */) const {
    M[0] = T(phi[0]) + T(phi[1]) + T(2.0 * phi[2]) * tr.c2;
    M[1] = T(phi[1]) + T(phi[2]) * tr.c2;
    M[2] = M[1];
    M[3] = T(phi[1]);
  }
  template <class T, class P>
  void mass_matrix(const T* q, const P* phi, T* M) const {
    mass_matrix(Planar2Trig<T>::of(q), phi, M);
  }

  template <class T, class P>
  void coriolis(const Planar2Trig<T>& tr, const T* qd, const P* phi, T* C) const {
    const T h = -T(phi[2]) * tr.s2;
    C[0] = h * qd[1];
    C[1] = h * (qd[0] + qd[1]);
    C[2] = -h * qd[0];
    C[3] = T(0.0);
  }
  template <class T, class P>
  void coriolis(const T* q, const T* qd, const P* phi, T* C) const {
    coriolis(Planar2Trig<T>::of(q), qd, phi, C);
  }

  template <class T, class P>
  void gravity(const Planar2Trig<T>& tr, const P* phi, T* G) const {
    G[0] = T(phi[3]) * (gx * tr.s1 - gy * tr.c1) + T(phi[4]) * (gx * tr.s12 - gy * tr.c12);
    G[1] = T(phi[4]) * (gx * tr.s12 - gy * tr.c12);
  }
  template <class T, class P>
  void gravity(const T* q, const P* phi, T* G) const {
    gravity(Planar2Trig<T>::of(q), phi, G);
  }

  // (8): Omega1 is 5×2, column-major, Omega1[k + 5 i] = coefficient of Φ1_k in row i.
  template <class T>
  void regressor(const Planar2Trig<T>& tr, const T* qd, const T* a, const T* b, T* W) const {
    const T g1 = gx * tr.s1 - gy * tr.c1, g12 = gx * tr.s12 - gy * tr.c12;
    // row 1
    W[0] = a[0];
    W[1] = a[0] + a[1];
    W[2] = tr.c2 * (2.0 * a[0] + a[1]) - tr.s2 * (qd[1] * b[0] + (qd[0] + qd[1]) * b[1]);
    W[3] = g1;
    W[4] = g12;
    // row 2
    W[5] = T(0.0);
    W[6] = a[0] + a[1];
    W[7] = tr.c2 * a[0] + tr.s2 * qd[0] * b[0];
    W[8] = T(0.0);
    W[9] = g12;
  }
  template <class T>
  void regressor(const T* q, const T* qd, const T* a, const T* b, T* W) const {
    regressor(Planar2Trig<T>::of(q), qd, a, b, W);
  }

  // End-effector position x = l1 c1 + l2 c12, y = l1 s1 + l2 s12.
  template <class T>
  void end_effector(const T* q, T* p) const {
    using std::cos;
    using std::sin;
    p[0] = l1 * cos(q[0]) + l2 * cos(q[0] + q[1]);
    p[1] = l1 * sin(q[0]) + l2 * sin(q[0] + q[1]);
  }
};

class Planar2Arm final : public RobotModel {
 public:
  explicit Planar2Arm(const Planar2Params& params);
  std::string name() const override { return "planar2"; }
  const Planar2Params& params() const { return params_; }
  const Planar2Maths& maths() const { return maths_; }

  // Inverse kinematics of the end-effector position on the elbow branch sign(θ2) = elbow
  // (+1 or −1). Throws ConfigError when the point is out of reach.
  Eigen::Vector2d inverse_kinematics(const Eigen::Vector2d& p, int elbow) const;

 protected:
  void DoMassMatrix(const Vec& q, Mat& M) const override;
  void DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const override;
  void DoGravity(const Vec& q, Vec& G) const override;
  void DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                   Regressor& Omega1) const override;
  void DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const override;
  void DoAccept(RobotMathsVisitor& visitor) const override;

 private:
  Planar2Params params_;
  Planar2Maths maths_;
  Eigen::Matrix<double, 5, 1> phi_;
};

}  // namespace hinfcon
