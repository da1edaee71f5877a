#include "hinfcon/robot/base_parameters.h"

#include <Eigen/QR>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

const RobotModel& checked(const std::shared_ptr<const RobotModel>& robot) {
  if (!robot) throw ConfigError("base parameters: no robot model given");
  return *robot;
}

// "Izz2 + 0.5*m3 - mcx3", dropping coefficients at round-off level.
std::string combination_name(const std::vector<std::string>& names, int kept,
                             const std::vector<int>& dependent, const Eigen::RowVectorXd& coeff) {
  std::string s = names[kept];
  const double scale = std::max(1.0, coeff.cwiseAbs().maxCoeff());
  for (int j = 0; j < coeff.size(); ++j) {
    const double c = coeff[j];
    if (std::abs(c) <= 1e-10 * scale) continue;
    char buf[64];
    if (std::abs(std::abs(c) - 1.0) <= 1e-12)
      std::snprintf(buf, sizeof buf, " %c ", c < 0 ? '-' : '+');
    else
      std::snprintf(buf, sizeof buf, " %c %.6g*", c < 0 ? '-' : '+', std::abs(c));
    s += buf + names[dependent[j]];
  }
  return s;
}

ParamVec to_param_vec(const Eigen::VectorXd& v) {
  ParamVec p(v.size());
  p = v;
  return p;
}

}  // namespace

bool BaseParameterOptions::IsValid(const RobotModel& robot, std::string* why) const {
  const int p = robot.num_params(), n = robot.dof();
  const int needed = (p + n - 1) / n;
  if (num_states < needed) {
    *why = "base parameters: num_states must be at least ceil(p / n) = " + std::to_string(needed) +
           ", got " + std::to_string(num_states);
    return false;
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    *why =
        "base parameters: rank_tolerance must be in (0, 1), got " + std::to_string(rank_tolerance);
    return false;
  }
  return true;
}

std::string BaseParameters::summary() const {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "%d of %d parameters are identifiable; pivot gap %.3g (kept) / %.3g (dropped)",
                rank, static_cast<int>(base_from_full.cols()), smallest_kept_pivot,
                largest_dropped_pivot);
  return buf;
}

BaseParameters compute_base_parameters(const RobotModel& robot,
                                       const BaseParameterOptions& options) {
  std::string why;
  if (!options.IsValid(robot, &why)) throw ConfigError(why);
  const int n = robot.dof(), p = robot.num_params();
  std::mt19937_64 gen(options.seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi), unit(-1.0, 1.0);
  Eigen::MatrixXd W(options.num_states * n, p);
  Vec q(n), qd(n), a(n), b(n);
  Regressor Omega1;
  for (int s = 0; s < options.num_states; ++s) {
    for (int i = 0; i < n; ++i) {
      q[i] = angle(gen);
      qd[i] = unit(gen);
      a[i] = unit(gen);
      b[i] = unit(gen);
    }
    robot.regressor(q, qd, a, b, Omega1);
    W.middleRows(s * n, n) = Omega1.transpose();
  }

  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  qr.setThreshold(options.rank_tolerance);
  BaseParameters out;
  const int r = static_cast<int>(qr.rank());
  out.rank = r;
  const auto& perm = qr.colsPermutation().indices();
  for (int k = 0; k < p; ++k) (k < r ? out.independent : out.dependent).push_back(perm[k]);
  const Eigen::MatrixXd R = qr.matrixR().topRows(p).triangularView<Eigen::Upper>();
  const double r00 = std::max(std::abs(R(0, 0)), std::numeric_limits<double>::min());
  out.smallest_kept_pivot = r > 0 ? std::abs(R(r - 1, r - 1)) / r00 : 0.0;
  out.largest_dropped_pivot = r < p ? std::abs(R(r, r)) / r00 : 0.0;
  out.beta = R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(R.block(0, r, r, p - r));

  out.base_from_full = Eigen::MatrixXd::Zero(r, p);
  out.full_from_base = Eigen::MatrixXd::Zero(p, r);
  for (int k = 0; k < r; ++k) {
    out.base_from_full(k, out.independent[k]) = 1.0;
    out.full_from_base(out.independent[k], k) = 1.0;
    for (int j = 0; j < p - r; ++j) out.base_from_full(k, out.dependent[j]) = out.beta(k, j);
    out.names.push_back(combination_name(robot.parameter_names(), out.independent[k], out.dependent,
                                         out.beta.row(k)));
  }
  return out;
}

BaseParameterModel::BaseParameterModel(std::shared_ptr<const RobotModel> full,
                                       const BaseParameterOptions& options)
    : BaseParameterModel(full, compute_base_parameters(checked(full), options)) {}

BaseParameterModel::BaseParameterModel(std::shared_ptr<const RobotModel> full, BaseParameters base)
    : RobotModel(full->dof(), full->task_dim(),
                 to_param_vec(base.base_from_full * full->parameters()), base.names),
      full_(std::move(full)),
      base_(std::move(base)) {}

void BaseParameterModel::DoMassMatrix(const Vec& q, Mat& M) const { full_->mass_matrix(q, M); }

void BaseParameterModel::DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const {
  full_->coriolis(q, qd, C);
}

void BaseParameterModel::DoGravity(const Vec& q, Vec& G) const { full_->gravity(q, G); }

void BaseParameterModel::DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                                     Regressor& Omega1) const {
  Regressor full;
  full_->regressor(q, qd, a, b, full);
  for (int k = 0; k < base_.rank; ++k) Omega1.row(k) = full.row(base_.independent[k]);
}

void BaseParameterModel::DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const {
  full_->kinematics(q, qd, out);
}

}  // namespace hinfcon
