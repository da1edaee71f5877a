#include "hinfcon/reports/residual.h"

#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon::reports {

namespace {

// Σ_k row[c0 + k] row[c1 + k] over n components.
double dot(const std::vector<double>& row, int c0, int c1, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += row[c0 + k] * row[c1 + k];
  return s;
}

// The storage of the residual inequality at one sample: V2 (recorded for Section V; V3 plus the
// Φ̃1 term for the H∞ laws).
double storage(const Trajectory& tr, const std::vector<double>& row, const ResidualForm& f) {
  double S = row[tr.column(Signal::kStorage)];
  if (f.law == ResidualForm::Law::kHinf) {
    const int p = tr.columns.size(Signal::kPhi1Error), c = tr.column(Signal::kPhi1Error);
    Eigen::VectorXd e(p);
    for (int k = 0; k < p; ++k) e[k] = row[c + k];
    S += 0.5 * e.dot(f.Gamma1_inverse * e);
  }
  return S;
}

// ℓ(σ, μ) at one sample (residual.h).
double region_form(const Trajectory& tr, const std::vector<double>& row, const ResidualForm& f) {
  const int n = tr.columns.size(Signal::kSigma);
  const int cs = tr.column(Signal::kSigma), cm = tr.column(Signal::kMu);
  const double mu2 = dot(row, cm, cm, tr.columns.size(Signal::kMu));
  const double s2 = dot(row, cs, cs, n);
  if (f.law == ResidualForm::Law::kSectionV)
    return (1.0 + f.alpha) * mu2 + 0.5 * f.lambda_K * s2;  // (79)
  const double sv = dot(row, cs, tr.column(Signal::kV), n);
  return -sv - s2 / (4.0 * f.gamma_d * f.gamma_d) + (1.0 + f.alpha) * mu2;  // (94)
}

}  // namespace

TailBalance tail_balance(const Trajectory& tr, const ResidualForm& f, double t0,
                         const std::string& label) {
  for (Signal s : {Signal::kSigma, Signal::kMu, Signal::kStorage, Signal::kIntD2})
    if (!tr.has(s))
      throw ConfigError("residual region: the run has no column " +
                        std::string(signal_info(s).name));
  if (f.law == ResidualForm::Law::kHinf && (!tr.has(Signal::kV) || !tr.has(Signal::kPhi1Error)))
    throw ConfigError("residual region: an H-infinity run needs the columns v and phi1_err");
  std::size_t first = 0;
  while (first < tr.rows.size() && tr.rows[first][0] < t0) ++first;
  if (tr.rows.size() < first + 2)
    throw ConfigError("residual region: fewer than two samples after t = " + fmt(t0) + " s");
  TailBalance b;
  b.label = label;
  b.t0 = tr.rows[first][0];
  b.t1 = tr.rows.back()[0];
  double prev = region_form(tr, tr.rows[first], f);
  for (std::size_t k = first + 1; k < tr.rows.size(); ++k) {
    const double cur = region_form(tr, tr.rows[k], f);
    b.lhs += 0.5 * (prev + cur) * (tr.rows[k][0] - tr.rows[k - 1][0]);
    prev = cur;
  }
  const int cd = tr.column(Signal::kIntD2);
  const double d2 = tr.rows.back()[cd] - tr.rows[first][cd];
  b.dterm = f.law == ResidualForm::Law::kSectionV ? d2 / (2.0 * f.lambda_K)
                                                  : f.gamma_d * f.gamma_d * d2;
  b.release = storage(tr, tr.rows[first], f) - storage(tr, tr.rows.back(), f);
  return b;
}

}  // namespace hinfcon::reports
