// The controller–contact algebraic loop (paper/NOTES.md): in continuous time τ depends on the
// measured force and the force on τ, so every instant needs a root λ of the loop equation. For
// the Section III law the loop is affine in λ and solvable while (1+α)I + κM̂ is non-singular
// (Theorem 1, condition 3). For Sections VI and VII, v contains Ω1ᵀΩ1σ with κf̃ inside Ω1, the
// loop is quadratic in λ̃ and, for a large initial error, the physical root merges with a
// spurious one (a fold): the continuous-time closed loop then has no solution, which the
// uniform boundedness of Theorems 3 and 4 takes for granted. The experiment sweeps the initial
// error y(0) − y_d(0) and records whether and when each law folds, and of which kind (sim/stop.h):
// only a fold certified by the global stage's interval enclosures fails the claim; another stop
// makes it inconclusive.
#include <cmath>

#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

Output run_force_loop(const Context& ctx) {
  using namespace reports;
  const double T = ctx.quick ? 0.5 : 1.0;
  // The reference start is 0.10 m; from 0.30 m the H-infinity loops start on their physical root
  // and fold at about 0.044 s (hinf1) and 0.049 s (hinf2), a saddle-node.
  const std::vector<double> starts = ctx.quick ? std::vector<double>{0.10, 0.20, 0.30}
                                               : std::vector<double>{0.10, 0.15, 0.20, 0.30};
  const std::vector<std::string> laws = {"adaptive", "hinf1", "hinf2"};
  std::vector<RunSpec> specs;
  for (double y0 : starts) {
    const std::string id = fmt(y0);
    std::string file_id = id;
    for (char& c : file_id)
      if (c == '.') c = 'p';
    const Variant v = make_variant(
        "planar2-wall", "planar2-wall-y0-" + file_id, "y(0) = " + id + " m",
        [T, y0](toml::table& t) {
          set_value(t, "numerics", "T", T);
          set_value(t, "start", "path_parameter", y0);
        },
        "y(0) = " + id + " m, T = " + fmt(T) + " s");
    for (const std::string& law : laws) specs.push_back(RunSpec{v, law, "deadzone"});
  }
  write_variants(specs, ctx.report_dir, "force-loop");
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);

  Output out;
  Section& s = out.section;
  s.title = "The force loop in continuous time: solvability and the fold";
  s.summary =
      "adaptive (Section III), hinf1 (VI) and hinf2 (VII) on the dead-zone plant, started on the "
      "wall at y(0) from " + fmt(starts.front()) + " m to " + fmt(starts.back()) +
      " m (y_d(0) = 0), T = " + fmt(T) + " s, in the continuous mode (the loop solved exactly at "
      "every evaluation). A run stops when the loop has no physical root (a fold), found by the "
      "global stage of the loop solve and classified as a smooth fold (a saddle-node: the slope "
      "falls to 0 like a square root) or a non-smooth one (the root runs into a dead-zone "
      "breakpoint). Verdict rule: a law's closed loop exists over the sweep when no run stops; it "
      "fails when a run stops at a fold (or has no root at the start) certified by interval "
      "enclosures; any other stop leaves it inconclusive.";
  s.table = {{"y(0) (m)", "controller", "reached t (s)", "min det dF/dlambda", "stop", "command"}};
  std::vector<std::vector<double>> rows;  // y0, then (reached t, min slope) per law
  for (std::size_t i = 0; i < starts.size(); ++i) {
    std::vector<double> row{starts[i]};
    for (std::size_t j = 0; j < laws.size(); ++j) {
      const RunResult& r = runs[i * laws.size() + j];
      const double reached = r.traj.stopped_early ? r.traj.stop_time : T;
      double slope = INFINITY;
      for (double v : r.traj.series(Signal::kLoopSlope)) slope = std::min(slope, v);
      if (r.traj.rows.empty()) slope = NAN;  // stopped before the first sample
      row.push_back(reached);
      row.push_back(slope);
      s.table.push_back({fmt(starts[i]), laws[j], fmt(reached), fmt(slope), stop_text(r.traj),
                         run_command(r.spec)});
      if (std::isfinite(slope))
        out.answers.number("min_slope." + laws[j] + "_" + fmt(starts[i]), slope, 3);
    }
    rows.push_back(row);
  }
  const std::vector<std::string> refs = {"Theorem 1, 3)", "Theorem 3", "Theorem 4"};
  for (std::size_t j = 0; j < laws.size(); ++j) {
    // the runs of law j in the order of the starts: a certified fold (or no root at the start)
    // fails the claim (existence_claim)
    std::vector<CheckedRun> group;
    for (std::size_t i = 0; i < starts.size(); ++i)
      group.push_back({"y(0) = " + fmt(starts[i]) + " m", &runs[i * laws.size() + j].traj});
    const ClaimText text{"the continuous-time closed loop of " + laws[j] +
                             " exists (the force loop has a root) for every start in the sweep",
                         refs[j], "force-loop"};
    s.claims.push_back(existence_claim(text, group));
    const Trajectory* first = nullptr;
    for (const CheckedRun& r : group)
      if (r.traj->stopped_early) {
        first = r.traj;
        break;
      }
    out.answers.text("verdict." + laws[j], verdict_text(s.claims.back().verdict));
    out.answers.number("fold_t." + laws[j], first ? first->stop_time : -1.0, 3);
    out.answers.text("stop." + laws[j], first ? name_of(first->stop.kind) : "none");
  }
  // The sampled-data and sensor modes, and Ts for (107): experiment time-modes.

  Figure f;
  f.name = "force-loop";
  f.caption = "Continuous mode, dead-zone plant, against the initial error y(0) - y_d(0) (m). "
              "Top: the time each run reached (s); a run that stops before T = " +
              fmt(T) + " s ended at a fold of the force loop. Bottom: the smallest slope "
              "det dF/dlambda of the loop at its root along the run (1/kg, the units of J M^-1 J^T; "
              "the fold is where it reaches 0; a folded run's last value is the negative slope "
              "that stopped it).";
  std::string plot_t = "plot ", plot_s = "plot ";
  const char* points[] = {"7", "5", "9"};
  for (std::size_t j = 0; j < laws.size(); ++j) {
    const std::string style = " w lp lw 1.3 pt " + std::string(points[j]) + " ps 1.3 t '" + laws[j] + "'";
    plot_t += std::string(j ? ", " : "") + "$d u 1:" + std::to_string(2 + 2 * j) + style;
    plot_s += std::string(j ? ", " : "") + "$d u 1:" + std::to_string(3 + 2 * j) + style;
  }
  f.script = data_block("d", rows) +
             "set multiplot layout 2,1\nset grid\nset key outside right top\n"
             "set xlabel 'initial error y(0) − y_d(0) (m)'\nset offsets 0.005, 0.005, 0, 0\n"
             "set ylabel 'time reached (s)'\nset yrange [-0.05*" + fmt(T) + ":1.1*" + fmt(T) +
             "]\n" + plot_t + "\nset yrange [*:*]\nset xzeroaxis lt -1\n"
             "set ylabel 'min det dF/dλ (1/kg)'\n" + plot_s + "\nunset multiplot\n";
  f.width = 900;
  f.height = 760;
  s.figures.push_back(f);
  s.scenarios = scenario_refs(specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
