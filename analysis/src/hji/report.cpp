#include "hinfcon/analysis/hji/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hinfcon/analysis/figure.h"

namespace hinfcon::hji {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

nlohmann::json state_json(const Layout& layout, const Eigen::VectorXd& s) {
  nlohmann::json j = nlohmann::json::object();
  const auto names = layout.names();
  for (Eigen::Index i = 0; i < s.size() && i < static_cast<Eigen::Index>(names.size()); ++i)
    j[names[i]] = s[i];
  return j;
}

nlohmann::json worst_json(const Layout& L, const Worst& w) {
  nlohmann::json j;
  j["max"] = w.value;
  j["at"] = w.state.size() ? state_json(L, w.state) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json samples_json(const Layout& L, const SampleSummary& s) {
  nlohmann::json j;
  j["count"] = s.count;
  j["hji"] = worst_json(L, s.hji);
  j["closed"] = worst_json(L, s.closed);
  j["optimality_residual"] = worst_json(L, s.optimality);
  j["q_min_eigenvalue"] = -s.q_neg.value;
  j["q_min_eigenvalue_at"] = s.q_neg.state.size() ? state_json(L, s.q_neg.state) : nullptr;
  j["R_inverse_min_eigenvalue"] = -s.R_neg.value;
  return j;
}

}  // namespace

std::string describe_state(const Layout& layout, const Eigen::VectorXd& s) {
  const auto names = layout.names();
  std::string out;
  for (int i = 0; i < layout.phi1_hat(0) && i < s.size(); ++i)
    out += (out.empty() ? "" : ", ") + names[i] + "=" + fmt(s[i]);
  return out;
}

std::string describe_state(const Eigen::VectorXd& s) { return describe_state(Layout{}, s); }

namespace {

// Why the evidence of `r` proves nothing; empty when it is sound.
std::vector<std::string> invalid_reasons(const HjiReport& r) {
  std::vector<std::string> out;
  const Layout& L = r.box.layout;
  const long run_count = r.run ? r.run->summary.count : 0;
  if (run_count + r.samples.count == 0 && !r.certified)
    out.push_back("no state was checked (no run, no samples, no certificate)");
  auto non_finite = [&](const SampleSummary& s, const std::string& where) {
    if (s.non_finite > 0)
      out.push_back(where + ": " + std::to_string(s.non_finite) + " of " +
                    std::to_string(s.count) +
                    " states gave a residual that is not finite, the first at " +
                    describe_state(L, s.first_non_finite));
  };
  if (r.run) non_finite(r.run->summary, "run");
  non_finite(r.samples, "samples");
  if (r.certified && r.certified->proved_boxes > 0 && std::isnan(r.certified->max_upper))
    out.push_back("certified: the upper bound over the proved boxes is not a number");
  return out;
}

}  // namespace

void decide(HjiReport& r) {
  r.failures.clear();
  r.invalid = invalid_reasons(r);
  const Layout& L = r.box.layout;
  const auto describe_state = [&L](const Eigen::VectorXd& s) { return hji::describe_state(L, s); };
  auto check = [&](const SampleSummary& s, const std::string& where) {
    if (s.count == 0) return;
    if (s.hji.value > r.tol)
      r.failures.push_back(where + ": HJI (" + std::string(r.section == 6 ? "85" : "100") +
                           ") left-hand side " + fmt(s.hji.value) + " > 0 at " +
                           describe_state(s.hji.state));
    if (s.closed.value > r.tol)
      r.failures.push_back(where + ": dissipation with the implemented v " + fmt(s.closed.value) +
                           " > 0 at " + describe_state(s.closed.state));
    if (s.optimality.value > 1e-8)
      r.failures.push_back(where + ": v differs from -1/2 R^-1 (L_g2 V)^T by " +
                           fmt(s.optimality.value) + " at " + describe_state(s.optimality.state));
    if (s.q_neg.value >= 0.0) {
      std::string dir;
      for (Eigen::Index i = 0; i < s.q_direction.size(); ++i)
        dir += (i ? ", " : "") + fmt(s.q_direction[i]);
      r.failures.push_back(where + ": q(x) is not positive definite (min eigenvalue " +
                           fmt(-s.q_neg.value) + ", q < 0 along x = [sigma; mu] = [" + dir +
                           "]) at " + describe_state(s.q_neg.state));
    }
    if (s.R_neg.value >= 0.0)
      r.failures.push_back(where + ": R is not positive definite (min eigenvalue of R^-1 " +
                           fmt(-s.R_neg.value) + ") at " + describe_state(s.R_neg.state));
  };
  if (r.c91.applies && !r.c91.holds)
    r.failures.push_back("(91): gamma1^2 = " + fmt(r.c91.gamma1_sq) + " does not exceed (1 + alpha)/2 = " +
                         fmt(r.c91.bound));
  if (r.run) check(r.run->summary, "run");
  check(r.samples, "samples");
  if (r.certified && r.certified->counterexample)
    r.failures.push_back("certified: counterexample, HJI " + fmt(r.certified->cex_hji) +
                         ", closed " + fmt(r.certified->cex_closed) + " at " +
                         describe_state(r.certified->cex_state));
  if (!r.invalid.empty())
    r.verdict = "invalid";
  else if (!r.failures.empty())
    r.verdict = "fail";
  else if (r.certified && r.certified->termination != "proved")
    r.verdict = "inconclusive";
  else
    r.verdict = "pass";
}

std::string hji_json(const HjiReport& r) {
  nlohmann::json j;
  j["command"] = r.command;
  j["scenario"] = {{"name", r.scenario}, {"source", r.scenario_source}, {"hash", r.scenario_hash}};
  j["controller"] = r.controller;
  j["law"] = r.law;
  j["section"] = r.section;
  j["hji_equation"] = r.section == 6 ? "(85)" : "(100)";
  j["tolerance_W"] = r.tol;
  nlohmann::json box;
  const Layout& L = r.box.layout;
  const auto names = L.names();
  const auto units = L.units();
  for (int i = 0; i < L.size(); ++i)
    box[names[i]] = {{"lower", r.box.lower[i]}, {"upper", r.box.upper[i]}, {"unit", units[i]}};
  j["box"] = box;
  j["condition_91"] = {{"applies", r.c91.applies}, {"holds", r.c91.holds},
                       {"gamma1_sq", r.c91.gamma1_sq}, {"bound", r.c91.bound}};
  if (r.run) {
    nlohmann::json run = samples_json(L, r.run->summary);
    run["horizon_s"] = r.run_horizon;
    run["v_mismatch_vs_controller"] = r.run->summary.v_mismatch;
    run["stopped_early"] = r.run->stopped_early;
    run["stop_message"] = r.run->stop_message;
    j["run"] = run;
  }
  j["samples"] = samples_json(L, r.samples);
  j["samples"]["sequence"] =
      "Halton (first " + std::to_string(L.size()) + " primes, index 1..N)";
  if (r.certified) {
    const CertifySummary& c = *r.certified;
    nlohmann::json cj;
    cj["termination"] = c.termination;
    cj["boxes"] = c.boxes;
    cj["proved_boxes"] = c.proved_boxes;
    cj["unresolved_boxes"] = c.unresolved_boxes;
    cj["proved_volume_fraction"] = c.proved_fraction;
    // true: every proved box has an upper bound ≤ 0, the margin was not needed.
    cj["proved_strictly"] = c.proved_boxes > 0 && c.max_upper <= 0.0;
    cj["max_upper_bound_on_proved_boxes"] =
        std::isfinite(c.max_upper) ? nlohmann::json(c.max_upper) : nlohmann::json(nullptr);
    cj["counterexample"] = c.counterexample;
    if (c.counterexample)
      cj["counterexample_at"] = {{"state", state_json(L, c.cex_state)}, {"hji", c.cex_hji},
                                 {"closed", c.cex_closed}};
    cj["R_pd_not_proved_boxes"] = c.R_pd_failed;
    cj["q_pd_not_proved_boxes"] = c.q_pd_failed;
    cj["seconds"] = c.seconds;
    cj["tolerance_W"] = r.certify_options.tol;
    cj["relative_tolerance"] = r.certify_options.rel_tol;
    cj["budget"] = {{"boxes", r.certify_options.max_boxes},
                    {"seconds", r.certify_options.max_seconds}};
    cj["method"] =
        "Boost.Interval, mean-value form over (theta1, theta_dot1, sigma, mu, lambda_err, "
        "theta_dot_r1, theta_ddot_r1) intersected with the natural extension; theta2 by a "
        "Krawczyk enclosure; the reference over the t-interval by a widened 17-point hull";
    j["certified"] = cj;
  }
  j["slice"] = {{"x", names[r.slice.ix]}, {"y", names[r.slice.iy]}, {"nx", r.slice.nx},
                {"ny", r.slice.ny}, {"x_range", {r.slice.x0, r.slice.x1}},
                {"y_range", {r.slice.y0, r.slice.y1}}};
  j["verdict"] = r.verdict;
  j["failures"] = r.failures;
  j["invalid"] = r.invalid;
  return j.dump(2) + "\n";
}

std::string hji_summary(const HjiReport& r) {
  std::ostringstream o;
  const Layout& L = r.box.layout;
  const auto describe_state = [&L](const Eigen::VectorXd& s) { return hji::describe_state(L, s); };
  o << "HJI " << (r.section == 6 ? "(85)" : "(100)") << " for " << r.controller << " on "
    << r.scenario << " (law " << r.law << ", tolerance " << fmt(r.tol) << " W)\n";
  if (r.c91.applies)
    o << "  (91): gamma1^2 = " << fmt(r.c91.gamma1_sq) << (r.c91.holds ? " > " : " <= ")
      << fmt(r.c91.bound) << (r.c91.holds ? "  ok\n" : "  VIOLATED\n");
  auto line = [&](const char* what, const SampleSummary& s) {
    o << "  " << what << ": " << s.count << " states, max HJI " << fmt(s.hji.value)
      << ", max with v " << fmt(s.closed.value) << " at " << describe_state(s.closed.state)
      << "; min eig q " << fmt(-s.q_neg.value) << ", min eig R^-1 " << fmt(-s.R_neg.value)
      << "\n";
  };
  if (r.run) {
    line("run", r.run->summary);
    o << "    v vs the controller's recorded v: max difference " << fmt(r.run->summary.v_mismatch)
      << (r.run->stopped_early ? "; run stopped early: " + r.run->stop_message : "") << "\n";
  }
  line("samples", r.samples);
  if (r.certified) {
    const CertifySummary& c = *r.certified;
    o << "  certified: " << c.termination << ", proved fraction " << fmt(c.proved_fraction)
      << " of the box volume (" << c.proved_boxes << " of " << c.boxes << " boxes, "
      << fmt(c.seconds) << " s), max upper bound " << fmt(c.max_upper)
      << (c.proved_boxes > 0 && c.max_upper <= 0.0
              ? " (<= 0 strictly, no margin used)\n"
              : " (proved means <= " + fmt(r.certify_options.tol) + " W + " +
                    fmt(r.certify_options.rel_tol) + " x the terms' magnitude)\n");
  }
  o << "  verdict: " << r.verdict << "\n";
  for (const auto& f : r.invalid) o << "    invalid: " << f << "\n";
  for (const auto& f : r.failures) o << "    " << f << "\n";
  return o.str();
}

void write_slice_figure(const HjiReport& r, const std::string& path) {
  const auto names = r.box.layout.names();
  const auto units = r.box.layout.units();
  const Slice& s = r.slice;
  std::ostringstream g;
  g << "set title " << figure::quoted("HJI residual with the implemented v, " + r.controller +
                                      " on " + r.scenario + " (other coordinates at the box centre)")
    << "\n";
  g << "set xlabel " << figure::quoted(names[s.ix] + " [" + units[s.ix] + "]") << "\n";
  g << "set ylabel " << figure::quoted(names[s.iy] + " [" + units[s.iy] + "]") << "\n";
  g << "set cblabel " << figure::quoted("dV/dt + L_fV + sup_w (...) + L_{g2}V v + v^TRv + q [W]")
    << "\n";
  g << "set xrange [" << s.x0 << ":" << s.x1 << "]\nset yrange [" << s.y0 << ":" << s.y1 << "]\n";
  g << "set palette defined (0 'blue', 1 'white', 2 'red')\n";
  double lo = 0.0, hi = 0.0;
  for (double v : s.value) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const double m = std::max({std::fabs(lo), std::fabs(hi), 1e-300});
  g << "set cbrange [" << -m << ":" << m << "]\n";
  g << "plot '-' using 1:2:3 with image notitle\n";
  for (int j = 0; j < s.ny; ++j) {
    for (int i = 0; i < s.nx; ++i) {
      const double x = s.x0 + (s.x1 - s.x0) * i / (s.nx - 1);
      const double y = s.y0 + (s.y1 - s.y0) * j / (s.ny - 1);
      char b[96];
      std::snprintf(b, sizeof b, "%.9g %.9g %.9g\n", x, y, s.value[static_cast<size_t>(j) * s.nx + i]);
      g << b;
    }
    g << "\n";
  }
  g << "e\n";
  figure::render(path, figure::terminal_for(path, 900, 700), g.str());
}

}  // namespace hinfcon::hji
