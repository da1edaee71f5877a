#include "hinfcon/robot/planar2.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/robot/maths_visitor.h"

namespace hinfcon {

Eigen::Matrix<double, 5, 1> Planar2Params::phi() const {
  Eigen::Matrix<double, 5, 1> p;
  p << m1 * lc1 * lc1 + m2 * l1 * l1 + I1, m2 * lc2 * lc2 + I2, m2 * l1 * lc2, m1 * lc1 + m2 * l1,
      m2 * lc2;
  return p;
}

namespace {
ParamVec to_param_vec(const Eigen::Matrix<double, 5, 1>& p) {
  ParamVec v(5);
  v = p;
  return v;
}

// The trigonometry of the last θ seen on this thread (it depends on θ alone, not on the arm).
// Keyed on the bits of θ, so a hit returns exactly what Planar2Trig::of would compute.
const Planar2Trig<double>& trig_of(const Vec& q) {
  thread_local struct {
    bool valid = false;
    std::uint64_t key[2] = {0, 0};
    Planar2Trig<double> trig;
  } last;
  std::uint64_t key[2];
  std::memcpy(&key[0], &q[0], sizeof(double));
  std::memcpy(&key[1], &q[1], sizeof(double));
  if (!last.valid || key[0] != last.key[0] || key[1] != last.key[1]) {
    last.trig = Planar2Trig<double>::of(q.data());
    last.key[0] = key[0];
    last.key[1] = key[1];
    last.valid = true;
  }
  return last.trig;
}
}  // namespace

Planar2Arm::Planar2Arm(const Planar2Params& params)
    : RobotModel(2, 2, to_param_vec(params.phi()),
                 {"m1*lc1^2+m2*l1^2+I1", "m2*lc2^2+I2", "m2*l1*lc2", "m1*lc1+m2*l1", "m2*lc2"}),
      params_(params),
      maths_{params.l1, params.l2, params.gx, params.gy},
      phi_(params.phi()) {}

void Planar2Arm::DoMassMatrix(const Vec& q, Mat& M) const {
  double m[4];
  maths_.mass_matrix(trig_of(q), phi_.data(), m);
  M << m[0], m[1], m[2], m[3];
}

void Planar2Arm::DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const {
  double c[4];
  maths_.coriolis(trig_of(q), qd.data(), phi_.data(), c);
  C << c[0], c[1], c[2], c[3];
}

void Planar2Arm::DoGravity(const Vec& q, Vec& G) const {
  maths_.gravity(trig_of(q), phi_.data(), G.data());
}

void Planar2Arm::DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                             Regressor& W) const {
  maths_.regressor(trig_of(q), qd.data(), a.data(), b.data(), W.data());
}

void Planar2Arm::DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const {
  const double l1 = params_.l1, l2 = params_.l2;
  const Planar2Trig<double>& tr = trig_of(q);
  const double s1 = tr.s1, c1 = tr.c1, s12 = tr.s12, c12 = tr.c12;
  const double w1 = qd[0], w12 = qd[0] + qd[1];
  out.p << l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0;
  out.Jp(0, 0) = -l1 * s1 - l2 * s12;
  out.Jp(0, 1) = -l2 * s12;
  out.Jp(1, 0) = l1 * c1 + l2 * c12;
  out.Jp(1, 1) = l2 * c12;
  out.Jp_dot(0, 0) = -l1 * c1 * w1 - l2 * c12 * w12;
  out.Jp_dot(0, 1) = -l2 * c12 * w12;
  out.Jp_dot(1, 0) = -l1 * s1 * w1 - l2 * s12 * w12;
  out.Jp_dot(1, 1) = -l2 * s12 * w12;
}

void Planar2Arm::DoAccept(RobotMathsVisitor& visitor) const { visitor.visit(maths_, parameters()); }

Eigen::Vector2d Planar2Arm::inverse_kinematics(const Eigen::Vector2d& p, int elbow) const {
  const double l1 = params_.l1, l2 = params_.l2;
  const double r2 = p.squaredNorm();
  const double c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (!(c2 >= -1.0 && c2 <= 1.0))
    throw ConfigError("planar2: point (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                      ") is out of reach of links " + std::to_string(l1) + " and " +
                      std::to_string(l2));
  const double q2 = (elbow >= 0 ? 1.0 : -1.0) * std::acos(c2);
  const double q1 = std::atan2(p.y(), p.x()) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
  return {q1, q2};
}

}  // namespace hinfcon
