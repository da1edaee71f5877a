#include "hinfcon/analysis/worstcase/report.h"


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"

namespace hinfcon::worstcase {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxDrawn = 4000;  // history points drawn; the JSON keeps all

using figure::quoted;

void row(std::string& out, double t, const Eigen::VectorXd& w) {
  out += format_number(t);
  for (Eigen::Index i = 0; i < w.size(); ++i) out += "," + format_number(w[i]);
  out += "\n";
}

}  // namespace

bool bound_exceeded(const SearchSummary& s, const ReportContext& context) {
  return context.bound && s.gain() > *context.bound * (1.0 + context.exceed_tol);
}

std::string disturbance_csv(const DisturbanceBasis& basis, const Eigen::VectorXd& c) {
  basis.validate();
  check_size("disturbance coefficients", basis.size(), c.size());
  std::string out = "t";
  for (int ch = 0; ch < basis.channels; ++ch) out += ",w" + std::to_string(ch + 1);
  out += "\n";
  Eigen::VectorXd w(basis.channels);
  if (basis.kind == BasisKind::kPiecewiseConstant) {
    const double dt = basis.interval();
    for (int k = 0; k < basis.terms; ++k) {
      basis.evaluate(c, (k + 0.5) * dt, w);
      row(out, k * dt, w);
      row(out, k == basis.terms - 1 ? basis.horizon : (k + 1) * dt, w);
    }
    return out;
  }
  int h_max = 0, type = 0;
  basis.fourier_term(basis.terms - 1, h_max, type);
  const long points = std::clamp<long>(20L * h_max + 1, 1001, 200001);
  for (long i = 0; i < points; ++i) {
    const double t = basis.horizon * static_cast<double>(i) / static_cast<double>(points - 1);
    basis.evaluate(c, t, w);
    row(out, t, w);
  }
  return out;
}

std::string worst_case_json(const SearchSummary& s, const ReportContext& context) {
  const SearchOptions& o = context.options;
  json search = {
      {"algorithm", algorithm_name(o.algorithm)},
      {"starts", o.starts},
      {"threads", context.threads},
      {"seed", o.seed},
      {"budget_evaluations", o.budget_evaluations ? json(*o.budget_evaluations) : json()},
      {"budget_seconds", o.budget_seconds ? json(*o.budget_seconds) : json()},
      {"energy", o.energy},
      {"ftol_rel", o.ftol_rel},
      {"xtol_rel", o.xtol_rel},
      {"normalisation", "on the sphere: c = sqrt(E) y/|y|, y in [-1, 1]^N"},
      {"deterministic", !o.budget_seconds.has_value()}};
  if (o.algorithm == Algorithm::kMlsl)
    search["local_algorithm"] = algorithm_name(o.local_algorithm);
  json starts = json::array();
  for (const StartSummary& st : s.starts)
    starts.push_back({{"seed", st.seed},
                      {"ran", st.ran},
                      {"evaluations", st.evaluations},
                      {"ratio", st.ratio},
                      {"gain", std::sqrt(st.ratio)},
                      {"termination", st.termination},
                      {"time_limited", st.time_limited},
                      {"time_s", st.time_s}});
  json history = json::array();
  for (const HistoryPoint& h : s.history)
    history.push_back(
        {{"evaluation", h.evaluation}, {"ratio", h.ratio}, {"gain", std::sqrt(h.ratio)}});
  json coefficients = json::array();
  for (Eigen::Index i = 0; i < s.coefficients.size(); ++i)
    coefficients.push_back(s.coefficients[i]);
  const DisturbanceBasis& b = context.basis;
  json j = {{"hinfcon_version", HINFCON_VERSION},
            {"system", context.system},
            {"basis",
             {{"kind", basis_kind_name(b.kind)},
              {"channels", b.channels},
              {"K", b.terms},
              {"horizon", b.horizon},
              {"first_harmonic", b.first_harmonic},
              {"layout", "c[ch*K + k]; orthonormal on [0, T], so integral |w|^2 = |c|^2"}}},
            {"search", search},
            {"ratio", s.ratio},
            {"gain", s.gain()},
            {"output_energy", s.response.output_energy},
            {"terminal_storage", s.response.terminal_storage},
            {"bound", context.bound ? json(*context.bound) : json()},
            {"bound_name", context.bound_name},
            {"gain_over_bound", context.bound ? json(s.gain() / *context.bound) : json()},
            {"exceeded", bound_exceeded(s, context)},
            {"exceed_tol", context.exceed_tol},
            {"reproduce", context.command},
            {"evaluations", s.evaluations},
            {"time_s", s.time_s},
            {"time_limited", s.time_limited},
            {"best_start", s.best_start},
            {"coefficients", coefficients},
            {"starts", starts},
            {"history", history}};
  return j.dump(2) + "\n";
}

void write_history_figure(const std::string& path, const SearchSummary& s,
                          const ReportContext& context) {
  const std::string terminal = figure::terminal_for(path, 1000, 650);
  std::ostringstream script;
  script << "set xlabel 'evaluation'\n"
         << "set ylabel 'best L2 gain  sqrt(output energy / disturbance energy)'\n"
         << "set title "
         << quoted("worst-case search (" + std::string(algorithm_name(s.algorithm)) +
                   "): " + context.system)
         << " noenhanced\n"
         << "set key bottom right\nset grid\n";
  std::ostringstream data;
  const std::size_t stride =
      std::max<std::size_t>(1, (s.history.size() + kMaxDrawn - 1) / kMaxDrawn);
  for (std::size_t k = 0; k < s.history.size(); k += stride)
    data << s.history[k].evaluation << " " << format_number(std::sqrt(s.history[k].ratio)) << "\n";
  data << s.evaluations << " " << format_number(s.gain()) << "\ne\n";
  script << "plot '-' using 1:2 with steps lw 2 title 'best gain found'";
  if (context.bound)
    script << ", " << format_number(*context.bound) << " with lines dt 2 lw 2 title "
           << quoted(context.bound_name.empty() ? "bound" : context.bound_name) << " noenhanced";
  script << "\n" << data.str();
  figure::render(path, terminal, script.str());
}

}  // namespace hinfcon::worstcase
