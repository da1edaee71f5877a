#include "hinfcon/robot/robot_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"
#include "hinfcon/robot/maths_visitor.h"

namespace hinfcon {

RobotModel::RobotModel(int dof, int task_dim, ParamVec parameters, std::vector<std::string> names)
    : dof_(dof), task_dim_(task_dim), parameters_(std::move(parameters)),
      parameter_names_(std::move(names)) {
  if (dof < 2 || dof > kMaxDof)
    throw ConfigError("robot: number of joints must be in [2, " + std::to_string(kMaxDof) +
                      "], got " + std::to_string(dof));
  check_size("robot: parameter names", parameters_.size(), parameter_names_.size());
}

void RobotModel::mass_matrix(const Vec& q, Mat& M) const {
  check_size("mass_matrix: joint vector", dof_, q.size());
  M.resize(dof_, dof_);
  DoMassMatrix(q, M);
}

void RobotModel::coriolis(const Vec& q, const Vec& qd, Mat& C) const {
  check_size("coriolis: joint vector", dof_, q.size());
  check_size("coriolis: joint velocity", dof_, qd.size());
  C.resize(dof_, dof_);
  DoCoriolis(q, qd, C);
}

void RobotModel::gravity(const Vec& q, Vec& G) const {
  check_size("gravity: joint vector", dof_, q.size());
  G.resize(dof_);
  DoGravity(q, G);
}

void RobotModel::regressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                           Regressor& Omega1) const {
  check_size("regressor: joint vector", dof_, q.size());
  check_size("regressor: joint velocity", dof_, qd.size());
  check_size("regressor: a", dof_, a.size());
  check_size("regressor: b", dof_, b.size());
  Omega1.resize(num_params(), dof_);
  DoRegressor(q, qd, a, b, Omega1);
}

void RobotModel::mass_matrix_for(const ParamVec& phi, const Vec& q, Mat& M) const {
  check_size("mass_matrix_for: parameter vector", num_params(), phi.size());
  const Vec zero = Vec::Zero(dof_);
  Regressor W;
  regressor(q, zero, zero, zero, W);
  const Vec g = W.transpose() * phi;
  M.resize(dof_, dof_);
  Vec e = zero;
  for (int j = 0; j < dof_; ++j) {
    e.setZero();
    e[j] = 1.0;
    regressor(q, zero, e, zero, W);
    M.col(j) = W.transpose() * phi - g;
  }
}

void RobotModel::kinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const {
  check_size("kinematics: joint vector", dof_, q.size());
  check_size("kinematics: joint velocity", dof_, qd.size());
  out.Jp.setZero(3, dof_);
  out.Jp_dot.setZero(3, dof_);
  out.p.setZero();
  DoKinematics(q, qd, out);
}

void RobotModel::DoAccept(RobotMathsVisitor& visitor) const { visitor.unsupported(*this); }

void check_mass_matrix(const RobotModel& robot, const Vec& q, const std::string& where) {
  Mat M;
  robot.mass_matrix(q, M);
  const Eigen::VectorXd l =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(M), Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  const double lmin = l[0], lmax = l[l.size() - 1];
  if (std::isfinite(lmin) && lmin > kMassMatrixRelativeFloor * std::max(lmax, 0.0) && lmin > 0.0)
    return;
  throw ConfigError(where + ": M(theta) of robot " + robot.name() +
                    " is not positive definite at theta = " + format_vector(q) +
                    ": smallest eigenvalue " + format_approx(lmin) + " kg m^2 (largest " +
                    format_approx(lmax) + " kg m^2)");
}

}  // namespace hinfcon
