// Gain plots (Remarks after (96), (107); issue 7): for hinf1 and hinf2 on the dead-zone plant, an
// exogenous sine on one channel at a time — actuator torque w_τ (N m), force-sensor error w_λ
// (N), joint-velocity measurement error w_v (rad/s) — and the incremental L² gain of the channel,
// √(max(0, (Y − Π) − Y_ref)/∫‖w‖²) against the run without it (analysis/gain/closed_loop_gain.h),
// plotted against the prescribed γ of the inequality channel it enters (torque and velocity: the
// d channel, γ3 of (96) and γ2 of (107); force: γ1, the f̃ channel of (96), and for hinf2 the d
// channel through −Jᵀw_λ), that γ swept, with the bound line gain = γ.
#include <cmath>
#include <map>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/control/exogenous.h"
#include "hinfcon/reports/claims.h"
#include "hinfcon/scenario/scenario_file.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

struct Channel {
  std::string name, spec, unit;  // "torque", "torque1:sine(1,1)", "N m"
};

// Relative tolerance of "gain ≤ γ": kInequalityTol of closed_loop_gain.h (the accounting
// states' integration error).
constexpr double kGainTol = gain::kInequalityTol;

const std::vector<Channel> kChannels = {{"torque", "torque1:sine(1,1)", "N m"},
                                        {"force", "force1:sine(1,1)", "N"},
                                        {"velocity", "velocity1:sine(0.01,1)", "rad/s"}};

// One disturbed run: the law, the channel, the swept γ, and its run and reference run.
struct Point {
  std::string law, channel;
  int gamma_index;
  double gamma;
  std::size_t run, ref;  // indices into Plan::specs
};

struct Plan {
  double T = 0.0;
  std::vector<RunSpec> specs;
  std::vector<Point> points;
};

// For each law and swept γ, the reference run and one run per channel the γ weighs.
Plan plan_runs(const Context& ctx) {
  Plan p;
  p.T = ctx.quick ? 2.0 : 5.0;
  const double T = p.T;
  const std::vector<std::string> laws = {"hinf1", "hinf2"};
  // The γ swept for each (law, channel): index into gamma_hinf1/gamma_hinf2 and its values.
  // hinf1's γ1 stays above the bound of (91), γ1² > (1 + α)/2 = 1.
  const std::vector<double> g_d = ctx.quick ? std::vector<double>{0.5, 1.0, 2.0}
                                            : std::vector<double>{0.5, 0.75, 1.0, 1.5, 2.0, 3.0};
  const std::vector<double> g_f1 = ctx.quick ? std::vector<double>{1.2, 1.5, 2.0}
                                             : std::vector<double>{1.2, 1.5, 2.0, 3.0};
  const Scenario base = load_scenario("planar2-wall");
  for (const std::string& law : laws) {
    const std::string key = law == "hinf1" ? "gamma_hinf1" : "gamma_hinf2";
    const Eigen::VectorXd& g0 = law == "hinf1" ? base.controller.gamma_hinf1
                                               : base.controller.gamma_hinf2;
    const int d_index = static_cast<int>(g0.size()) - 1;
    // (gamma index, values, channels fed)
    std::vector<std::pair<int, std::vector<double>>> sweeps = {{d_index, g_d}};
    if (law == "hinf1") sweeps.push_back({0, g_f1});
    for (const auto& [gi, values] : sweeps) {
      for (double gv : values) {
        const std::string gname = "gamma" + std::to_string(gi + 1);
        const Variant v = make_variant(
            "planar2-wall", "planar2-wall-" + law + "-" + gname + "-" + file_id(gv),
            law + " " + gname + " = " + fmt(gv),
            [T, key, gi = gi, gv](toml::table& t) {
              set_value(t, "numerics", "T", T);
              set_component(t, "controller", key, static_cast<std::size_t>(gi), gv);
            },
            law + " " + gname + " = " + fmt(gv) + ", T = " + fmt(T) + " s");
        const std::size_t ref = p.specs.size();
        p.specs.push_back(RunSpec{v, law, "deadzone"});
        for (const Channel& c : kChannels) {
          const bool fed = (c.name == "force" && law == "hinf1") ? gi == 0 : gi == d_index;
          if (!fed) continue;
          RunSpec r{v, law, "deadzone"};
          r.disturbance = parse_disturbance_spec(c.spec);
          p.points.push_back({law, c.name, gi, gv, p.specs.size(), ref});
          p.specs.push_back(r);
        }
      }
    }
  }
  return p;
}

// The largest gain/γ of a group of points and where it is attained.
struct Verdict {
  double worst = 0.0;
  std::string where;
  bool any = false;
};

// What the points measured: the table rows and answers on the way, the verdicts per group
// ("hinf1" and "hinf2": torque and force; "velocity"), the curves law/channel → (γ, gain) and
// the points whose run or reference run stopped.
struct Judged {
  std::map<std::string, Verdict> verdicts;
  std::map<std::string, std::vector<std::vector<double>>> curves;
  std::string stopped;
};

Judged judge_points(const Plan& plan, const std::vector<RunResult>& runs, Output& out) {
  Section& s = out.section;
  Judged j;
  for (const Point& p : plan.points) {
    const RunResult& r = runs[p.run];
    const RunResult& ref = runs[p.ref];
    if (r.traj.stopped_early || ref.traj.stopped_early) {
      j.stopped += (j.stopped.empty() ? "" : "; ") + p.law + "/" + p.channel + " gamma " +
                   fmt(p.gamma);
      continue;
    }
    const gain::ClosedLoopGain g =
        gain::evaluate_gain(r.traj, *design_of(r.spec), r.spec.disturbance, &ref.traj);
    double inc = NAN;
    for (const auto& e : g.exogenous)
      if (e.name == p.channel && e.incremental_gain) inc = *e.incremental_gain;
    const double ratio = inc / p.gamma;
    s.table.push_back({p.law, p.channel, fmt(p.gamma), fmt(inc), fmt(ratio), fmt(g.scale),
                       "hinfcon gain --scenario " + r.spec.variant.file + " --controller " + p.law +
                           " --actuator deadzone --disturbance '" + r.spec.disturbance.spec() +
                           "'"});
    out.answers.number("gain." + p.law + "_" + p.channel + "_" + fmt(p.gamma), inc, 3);
    j.curves[p.law + "/" + p.channel].push_back({p.gamma, inc});
    // the paper prescribes γ for hinf1's f̃ and d channels and hinf2's d channel; hinf2's force
    // channel (through −Jᵀw, control/exogenous.h) and the velocity channel have none
    const std::string group = p.channel == "velocity"                       ? "velocity"
                              : (p.channel == "force" && p.law == "hinf2") ? "hinf2-force"
                                                                           : p.law;
    Verdict& v = j.verdicts[group];
    if (!v.any || ratio > v.worst) {
      v.worst = ratio;
      v.where = p.law + "/" + p.channel + " at gamma " + fmt(p.gamma) + " (gain " + fmt(inc) + ")";
    }
    v.any = true;
    if (!std::isfinite(inc)) v.worst = INFINITY;
  }
  return j;
}

// One claim per group of the paper's channels: no measured lower bound of the gain above its γ.
// A sine measures one input, so its incremental gain is a lower bound on the channel's L² gain:
// it can refute "gain <= gamma", never prove it (the worst-case experiment searches). Channels
// without a γ in the paper are "not applicable", with their largest ratio in the measured text.
void add_claims(Judged& j, Output& out) {
  Section& s = out.section;
  const std::string stopped = j.stopped.empty() ? "" : "; stopped (left out): " + j.stopped;
  for (const std::string& group : {std::string("hinf1"), std::string("hinf2")}) {
    const Verdict& v = j.verdicts[group];
    const ClaimText text{"no measured lower bound (1 Hz sine) of the L2 gain of the " +
                             std::string(group == "hinf1" ? "torque and force channels"
                                                          : "torque channel") +
                             " exceeds the prescribed gamma (" + group + ")",
                         group == "hinf1" ? "Remark after (96)" : "Remark after (107)",
                         "gain-plots"};
    s.claims.push_back(bound_claim(
        text, "largest incremental gain/gamma (" + (v.any ? v.where : std::string("no point")) + ")" + stopped,
        v.any ? v.worst : NAN, Bound::kAtMost, 1.0 + kGainTol, "",
        "a sine's gain is a lower bound on the L2 gain: below gamma it is consistent with the "
        "Remark, above it refutes it (1e-7: the accounting's integration error)"));
    out.answers.text("verdict." + group, verdict_text(s.claims.back().verdict));
  }
  const struct {
    const char* group;
    const char* claim;
    const char* why;
  } unprescribed[] = {
      {"hinf2-force", "L2 gain of the force-measurement channel (hinf2)",
       "(107) has no force channel: the paper prescribes no gamma for it (hinfcon counts it in "
       "the d channel through -J'w)"},
      {"velocity", "L2 gain of the velocity-measurement channel (hinf1, hinf2)",
       "the paper has no velocity channel and no gamma for it (its units, rad/s, are not those of "
       "the d channel, N m)"}};
  for (const auto& u : unprescribed) {
    const Verdict& v = j.verdicts[u.group];
    Claim c = not_applicable({u.claim, "control/exogenous.h", "gain-plots"}, u.why);
    if (v.any) c.measured = "largest gain/(d channel's gamma) " + fmt(v.worst) + ", " + v.where;
    s.claims.push_back(c);
    out.answers.text("verdict." + std::string(u.group), verdict_text(c.verdict));
  }
}

Figure gain_plots_figure(double T, const std::map<std::string, std::vector<std::vector<double>>>& curves) {
  Figure f;
  f.name = "gain-plots";
  f.caption =
      "Incremental L2 gain of each exogenous channel (J^(1/2) per unit of (int |w|^2 dt)^(1/2); "
      "w in N m for torque, N for force, rad/s for velocity) against the prescribed gamma of the "
      "inequality channel it enters (same units), T = " + fmt(T) + " s, on log axes. Below the "
      "dashed bound line gain = gamma the channel meets its gamma; the velocity channel has no "
      "gamma in the paper and is drawn against the d channel's.";
  std::string script = "set grid\nset key outside right top\nset logscale xy\n"
                       "set xlabel 'prescribed gamma (J^{1/2} per unit of ||w||_2)'\n"
                       "set ylabel 'incremental gain (same units)'\n";
  std::string plot = "plot [0.4:4] x w l dt 2 lc rgb 'black' t 'bound: gain = gamma'";
  int k = 0;
  const char* pts[] = {"7", "5", "9", "11", "13", "4"};
  for (const auto& [name, rows] : curves) {
    const std::string blk = "c" + std::to_string(k);
    script += data_block(blk, rows);
    plot += ", $" + blk + " u 1:2 w lp lw 1.3 pt " + pts[k % 6] + " t '" + name + "' noenhanced";
    ++k;
  }
  f.script = script + plot + "\n";
  f.width = 900;
  f.height = 560;
  return f;
}

}  // namespace

Output run_gain_plots(const Context& ctx) {
  Plan plan = plan_runs(ctx);  // write_variants records where each scenario file went
  write_variants(plan.specs, ctx.report_dir, "gain-plots");
  const std::vector<RunResult> runs = run_all(plan.specs, ctx.threads);

  Output out;
  Section& s = out.section;
  s.title = "Gain plots: empirical incremental L2 gain of each channel against the prescribed gamma";
  s.summary =
      "hinf1 and hinf2 on the dead-zone plant, planar2-wall, T = " + fmt(plan.T) + " s. One "
      "exogenous sine at a time (1 Hz): torque1 1 N m, force1 1 N, velocity1 0.01 rad/s. Its "
      "incremental gain g = sqrt(max(0, (Y - Pi) - Y_ref)/int|w|^2), Y the output energy of the "
      "integrated inequality and Y_ref that of the same run without the input (hinfcon gain), is "
      "plotted against the prescribed gamma of the inequality channel the input enters (torque, "
      "velocity: the d channel, gamma3 of (96) and gamma2 of (107); force: gamma1 of (96), and "
      "the d channel of (107) through -J'w), that gamma swept. A sine measures one input: its "
      "gain is a lower bound on the channel's L2 gain, so it can refute the Remark's gain <= "
      "gamma but not prove it (the worst-case experiment searches). Verdict rule (the channels "
      "the paper prescribes a gamma for: hinf1 torque and force, hinf2 torque): no measured "
      "g above gamma (1 + 1e-7). hinf2's force channel and the velocity channel have no gamma "
      "in the paper: not applicable (their gains are drawn against the d channel's gamma). The "
      "common scale c of every disturbed run (<= 1: the integrated inequality holds with the "
      "exogenous energy counted) is in the table.";
  s.table = {{"controller", "channel", "prescribed gamma", "incremental gain", "gain/gamma",
              "c of the run", "command"}};
  Judged judged = judge_points(plan, runs, out);
  add_claims(judged, out);
  s.figures.push_back(gain_plots_figure(plan.T, judged.curves));
  s.scenarios = scenario_refs(plan.specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
