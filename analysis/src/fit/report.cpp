#include "hinfcon/analysis/fit/report.h"


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "detail.h"
#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"

namespace hinfcon::fit {

using nlohmann::json;

namespace {

json summary_json(const FitSummary& s, const Eigen::VectorXd* truth) {
  json parameters = json::object();
  for (std::size_t i = 0; i < s.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    json p = {{"estimate", s.estimate[k]}, {"std_error", s.std_error[k]},
              {"initial", s.initial[k]},   {"lower", s.lower[k]},  // ±inf → null
              {"upper", s.upper[k]},       {"at_bound", static_cast<bool>(s.at_bound[i])}};
    if (truth) {
      p["true"] = (*truth)[k];
      p["error_in_std_errors"] = (s.estimate[k] - (*truth)[k]) / s.std_error[k];
    }
    parameters[s.names[i]] = p;
  }
  json cov = json::array();
  for (Eigen::Index i = 0; i < s.covariance.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < s.covariance.cols(); ++j) row.push_back(s.covariance(i, j));
    cov.push_back(row);
  }
  return {{"parameters", parameters},
          {"covariance", cov},
          {"loss", loss_name(s.loss)},
          {"loss_scale", s.loss_scale},
          {"residuals",
           {{"samples", s.samples()},
            {"rms", s.stats.rms},
            {"mean", s.stats.mean},
            {"max_abs", s.stats.max_abs},
            {"robust_sigma", s.stats.robust_sigma},
            {"beyond_3_robust_sigma", s.stats.beyond_3_sigma}}},
          {"solver",
           {{"termination", s.termination},
            {"converged", s.converged},
            {"iterations", s.iterations},
            {"initial_cost", s.initial_cost},
            {"final_cost", s.final_cost},
            {"time_s", s.time_s},
            {"brief_report", s.brief_report},
            {"full_report", s.full_report}}}};
}

json header_json(const Provenance& from, const char* model) {
  json j = {{"hinfcon_version", HINFCON_VERSION},
            {"command", from.command},
            {"model", model},
            {"data", from.data},
            {"standard_errors",
             "M-estimator covariance [sum psi^2/(N-p)] / [sum psi'/N]^2 (J^T J)^-1, "
             "(J^T J)^-1 from ceres::Covariance"}};
  if (from.synth)
    j["synthetic"] = {{"samples", from.synth->samples},
                      {"noise", from.synth->noise},
                      {"outliers", from.synth->outliers},
                      {"seed", from.synth->seed}};
  return j;
}

const Eigen::VectorXd* truth_of(const Provenance& from, std::size_t i) {
  return from.truth && i < from.truth->size() ? &(*from.truth)[i] : nullptr;
}

std::string short_num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v[i]);
  return s + "]";
}

std::string fragment(const std::vector<const FitSummary*>& joints, const std::string& coords,
                     const std::vector<double>& phi2, const Provenance& from) {
  std::string s = "# Fitted by: " + from.command + "\n# Data: " + from.data + "\n";
  for (std::size_t j = 0; j < joints.size(); ++j) {
    s += "# joint " + std::to_string(j + 1) + ":";
    for (std::size_t i = 0; i < joints[j]->names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      s += " " + joints[j]->names[i] + " = " + format_number(joints[j]->estimate[k]) + " +- " +
           format_number(joints[j]->std_error[k]) + (i + 1 < joints[j]->names.size() ? "," : "");
    }
    s += "\n";
  }
  s += "# Initial estimate Phi2_hat(0) of the adaptive law (77), per joint " + coords + "\n";
  s += "[controller]\nphi2_hat0 = " + list(phi2) + "\n";
  return s;
}

using figure::quoted;

constexpr std::size_t kMaxDrawn = 4000;

std::size_t stride_for(std::size_t n) {
  return std::max<std::size_t>(1, (n + kMaxDrawn - 1) / kMaxDrawn);
}

// Runs gnuplot with `script`'s commands (each plot's inline data already appended), writing to a
// temporary file beside `path` that is renamed into place once gnuplot has exited.
class Figure {
 public:
  explicit Figure(const std::string& path)
      : path_(path), terminal_(figure::terminal_for(path, 1200, 800)) {}
  std::ostringstream& script() { return script_; }
  void write() { figure::render(path_, terminal_, script_.str()); }

 private:
  std::string path_, terminal_;
  std::ostringstream script_;
};

void points(std::ostringstream& s, const std::vector<double>& x, const std::vector<double>& y) {
  for (std::size_t k = 0; k < x.size(); k += stride_for(x.size()))
    s << format_number(x[k]) << " " << format_number(y[k]) << "\n";
  s << "e\n";
}

}  // namespace

std::string deadzone_fit_json(const std::vector<DeadzoneFit>& fits, const Provenance& from) {
  json j = header_json(from,
                       "dead-zone (47): tau = m_r (u - b_r) for u >= b_r, 0 in the band, "
                       "m_l (u - b_l) for u <= b_l");
  j["joints"] = json::array();
  for (std::size_t i = 0; i < fits.size(); ++i) {
    json f = summary_json(fits[i].summary, truth_of(from, i));
    f["joint"] = fits[i].joint;
    const Eigen::Vector4d phi = fits[i].params.phi();
    f["phi2"] = {phi[0], phi[1], phi[2], phi[3]};
    j["joints"].push_back(f);
  }
  return j.dump(2) + "\n";
}

std::string backlash_fit_json(const BacklashFit& fit, const Provenance& from) {
  json j = header_json(from,
                       "backlash (51): play operator, tau = clamp(tau_prev, m (u - b_r), "
                       "m (u - b_l)) along the recorded u");
  json f = summary_json(fit.summary, truth_of(from, 0));
  const Eigen::Vector3d phi = fit.params.phi();
  f["phi2"] = {phi[0], phi[1], phi[2]};
  j["joints"] = json::array({f});
  return j.dump(2) + "\n";
}

std::string deadzone_toml_fragment(const std::vector<DeadzoneFit>& fits, const Provenance& from) {
  std::vector<const FitSummary*> joints;
  std::vector<double> phi2;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    if (fits[i].joint != static_cast<int>(i) + 1)
      throw ConfigError("scenario fragment: Phi2_hat(0) needs joints 1.." +
                        std::to_string(fits.size()) + " without gaps, got joint " +
                        std::to_string(fits[i].joint) + " in place " + std::to_string(i + 1));
    joints.push_back(&fits[i].summary);
    const Eigen::Vector4d phi = fits[i].params.phi();
    phi2.insert(phi2.end(), phi.data(), phi.data() + 4);
  }
  return fragment(joints, "[m_r, -m_r b_r, m_l, -m_l b_l] (56)", phi2, from);
}

std::string backlash_toml_fragment(const BacklashFit& fit, const Provenance& from) {
  const Eigen::Vector3d phi = fit.params.phi();
  return fragment({&fit.summary}, "[m, -m b_r, -m b_l] (61)", {phi[0], phi[1], phi[2]}, from);
}

void write_deadzone_figure(const std::vector<DeadzoneSamples>& data,
                           const std::vector<DeadzoneFit>& fits, const std::string& path) {
  check_size("dead-zone figure: fits for the data's joints", static_cast<long>(data.size()),
             static_cast<long>(fits.size()));
  Figure fig(path);
  std::ostringstream& s = fig.script();
  s << "set multiplot layout 2," << data.size()
    << " title 'Dead-zone identification (47): data, fit and residuals'\n"
    << "set grid\nset key top left\n";
  for (std::size_t j = 0; j < data.size(); ++j) {
    const DeadzoneParams& p = fits[j].params;
    const auto [lo, hi] = std::minmax_element(data[j].u.begin(), data[j].u.end());
    const std::string title = "joint " + std::to_string(data[j].joint) +
                              ": m_r = " + short_num(p.m_r) + ", b_r = " + short_num(p.b_r) +
                              ", m_l = " + short_num(p.m_l) + ", b_l = " + short_num(p.b_l);
    s << "set title " << quoted(title) << "\nset xlabel 'command u (N m)'\n"
      << "set ylabel 'torque {/Symbol t} (N m)'\n"
      << "plot '-' with points pt 7 ps 0.3 lc rgb '#7f7f7f' title 'data', "
         "'-' with lines lw 2 lc rgb '#d62728' title 'fit DZ(u)'\n";
    points(s, data[j].u, data[j].tau);
    // The fit: exact at its two breakpoints, so the kinks are drawn sharp.
    std::vector<double> grid{*lo, p.b_l, p.b_r, *hi};
    for (int k = 0; k <= 200; ++k) grid.push_back(*lo + (*hi - *lo) * k / 200.0);
    std::sort(grid.begin(), grid.end());
    for (double u : grid)
      if (u >= *lo && u <= *hi) s << format_number(u) << " " << format_number(deadzone(p, u)) << "\n";
    s << "e\n";
  }
  for (std::size_t j = 0; j < data.size(); ++j) {
    const Eigen::VectorXd& r = fits[j].summary.residuals;
    s << "set title 'joint " << data[j].joint << ": residuals (rms "
      << short_num(fits[j].summary.stats.rms)
      << " N m)'\nset xlabel 'command u (N m)'\nset ylabel 'residual {/Symbol t} - DZ(u) (N m)'\n"
      << "plot '-' with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'residual', 0 with lines "
         "lc rgb 'black' notitle\n";
    points(s, data[j].u, std::vector<double>(r.data(), r.data() + r.size()));
  }
  s << "unset multiplot\n";
  fig.write();
}

void write_backlash_figure(const BacklashSeries& data, const BacklashFit& fit,
                           const std::string& path) {
  Figure fig(path);
  std::ostringstream& s = fig.script();
  const BacklashParams& p = fit.params;
  const std::string title = "Backlash identification (51): m = " + short_num(p.m) +
                            ", b_r = " + short_num(p.b_r) + ", b_l = " + short_num(p.b_l);
  s << "set multiplot layout 2,1 title " << quoted(title) << "\nset grid\nset key top left\n"
    << "set title 'hysteresis loop: data and the play operator simulated along the recorded u'\n"
    << "set xlabel 'command u (N m)'\nset ylabel 'torque {/Symbol t} (N m)'\n"
    << "plot '-' with points pt 7 ps 0.3 lc rgb '#7f7f7f' title 'data', "
       "'-' with lines lw 2 lc rgb '#d62728' title 'fit BL(u)'\n";
  points(s, data.u, data.tau);
  points(s, data.u, fit.tau_fit);
  const Eigen::VectorXd& r = fit.summary.residuals;
  s << "set title 'residuals (rms " << short_num(fit.summary.stats.rms) << " N m)'\n"
    << "set xlabel 'time t (s)'\nset ylabel 'residual {/Symbol t} - BL(u) (N m)'\n"
    << "plot '-' with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'residual', 0 with lines "
       "lc rgb 'black' notitle\n";
  points(s, data.t, std::vector<double>(r.data(), r.data() + r.size()));
  s << "unset multiplot\n";
  fig.write();
}

}  // namespace hinfcon::fit
