// The report's campaign section (issue 19, item 5): where the continuous-time closed loop of
// hinf1 and hinf2 exists over the initial position y(0) on the wall × a constant torque
// disturbance on joint 2, with the fold boundary along y(0) located by bisection — the campaign
// of experiments/campaigns/planar2-wall-existence.toml (smaller in quick mode), run through the
// campaign library (analysis/campaign) on the report's threads. Descriptive: the map is a finding
// about where the loop exists; the verdicts on existence are those of force-loop and worst-case.
#include <cmath>
#include <map>

#include "campaign/evaluate_point.h"
#include "hinfcon/analysis/campaign/outputs.h"
#include "hinfcon/analysis/campaign/run.h"
#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

std::string campaign_text(bool quick) {
  return std::string(
             "[campaign]\nname = \"report-existence\"\nscenario = \"planar2-wall\"\n"
             "controllers = [\"hinf1\", \"hinf2\"]\nactuator = \"deadzone\"\ndesign = \"grid\"\n"
             "[base.numerics]\nT = 2.0\n[base.disturbance]\n"
             "terms = [{ channel = \"torque\", component = 2, kind = \"const\", amplitude = 0.0 }]\n"
             "[[axis]]\nkey = \"start.path_parameter\"\nlabel = \"y(0) (m)\"\nlo = 0.05\nhi = 0.35\n"
             "n = ") +
         (quick ? "4" : "7") +
         "\n[[axis]]\nkey = \"disturbance.terms[1].amplitude\"\n"
         "label = \"constant torque disturbance on joint 2 (N m)\"\nvalues = " +
         (quick ? "[-2.0, 0.0, 2.0]" : "[-4.0, -2.0, 0.0, 2.0, 4.0]") +
         "\n[boundary]\naxis = \"start.path_parameter\"\niterations = " + (quick ? "3" : "4") +
         "\n";
}

// Outcome map: one point per run, a symbol per outcome, both laws side by side, with the
// bisected boundary points.
Figure campaign_figure(const campaign::CampaignSpec& spec, const campaign::CampaignResult& r) {
  std::string script = "set multiplot layout 1,2\nset grid\nset key below font ',9'\n"
                       "set xlabel 'start y(0) on the wall (m)'\n"
                       "set ylabel 'constant torque on joint 2 (N m)'\nset offsets 0.02, 0.02, 0.5, 0.5\n";
  for (std::size_t c = 0; c < spec.controllers.size(); ++c) {
    // one style per outcome, the same in both panels
    std::map<int, std::vector<std::vector<double>>> by;
    for (const campaign::Row& row : r.rows)
      if (row.controller == static_cast<int>(c))
        by[static_cast<int>(row.result.outcome)].push_back({row.x[0], row.x[1]});
    std::vector<std::vector<double>> edge;
    for (const campaign::Bracket& b : r.brackets)
      if (b.controller == static_cast<int>(c)) edge.push_back({0.5 * (b.exists_at + b.breaks_at), b.x[1]});
    std::string plot = "set title '" + spec.controllers[c] + "'\nplot ";
    int k = 0;
    for (const auto& [o, pts] : by) {
      const std::string blk = "o" + std::to_string(c) + "_" + std::to_string(o);
      script += data_block(blk, pts);
      plot += std::string(k++ ? ", " : "") + "$" + blk + " u 1:2 w p pt " +
              std::to_string(5 + 2 * o) + " lc " + std::to_string(o + 1) + " ps 1.6 t '" +
              campaign::name_of(static_cast<campaign::Outcome>(o)) + "'";
    }
    if (!edge.empty()) {
      const std::string blk = "e" + std::to_string(c);
      script += data_block(blk, edge);
      plot += ", $" + blk + " u 1:2 w p pt 3 ps 2 lc rgb 'black' t 'boundary (bisected)'";
    }
    script += plot + "\n";
  }
  Figure f;
  f.name = "campaign-existence";
  f.caption = "Where the continuous-time closed loop exists (dead-zone plant, T = 2 s): one symbol "
              "per run by its outcome, against the start y(0) on the wall (m) and a constant "
              "torque disturbance on joint 2 (N m); black crosses: the existence boundary along "
              "y(0), bisected between neighbouring grid values.";
  f.script = script + "unset multiplot\n";
  f.width = 1100;
  f.height = 520;
  return f;
}

}  // namespace

Output run_campaign_existence(const Context& ctx) {
  const campaign::CampaignSpec spec =
      campaign::parse_campaign(campaign_text(ctx.quick), "builtin:report-existence", ".");
  campaign::Journal journal(ctx.report_dir + "/campaign-journal.txt");
  campaign::ThreadExecutor exec(ctx.threads, evaluate_point);
  const campaign::CampaignResult r = campaign::run_campaign(spec, exec, journal);
  campaign::write_outputs(spec, r, ctx.report_dir + "/scenarios/campaign-existence");
  std::remove((ctx.report_dir + "/campaign-journal.txt").c_str());

  Output out;
  Section& s = out.section;
  s.title = "Campaign: where the closed loop of hinf1 and hinf2 exists";
  s.summary =
      "The campaign of experiments/campaigns/planar2-wall-existence.toml (" +
      std::string(ctx.quick ? "a 4 x 3 grid in quick mode" : "a 7 x 5 grid") +
      "): hinf1 and hinf2 on the dead-zone plant, T = 2 s, over y(0) on the wall and a constant "
      "torque disturbance on joint 2, each run's outcome (ran, fold, no solution at start, ...), "
      "and the existence boundary along y(0) bisected between neighbouring grid values. A "
      "description, not a verdict (the existence claims are in force-loop and worst-case). The "
      "table, boundary and summary are in scenarios/campaign-existence/ (hinfcon campaign's "
      "outputs).";
  s.table = {{"law", "at torque (N m)", "exists at y(0) (m)", "breaks down at y(0) (m)",
              "outcome there", "status"}};
  std::map<std::string, int> seen;  // a torque can have several boundaries along y(0)
  for (const campaign::Bracket& b : r.brackets) {
    const std::string& law = spec.controllers[static_cast<std::size_t>(b.controller)];
    s.table.push_back({law, fmt(b.x[1]), fmt(b.exists_at), fmt(b.breaks_at),
                       campaign::name_of(b.breaking.outcome), b.status});
    const std::string key = "boundary." + law + "_" + file_id(b.x[1]);
    const int k = ++seen[key];
    out.answers.number(key + (k > 1 ? "_" + std::to_string(k) : ""),
                       0.5 * (b.exists_at + b.breaks_at), 2);
  }
  std::map<std::string, int> counts;
  for (const campaign::Row& row : r.rows)
    ++counts[spec.controllers[static_cast<std::size_t>(row.controller)] + "." +
             campaign::name_of(row.result.outcome)];
  for (const auto& [k, n] : counts) {
    std::string key = "count." + k;
    for (char& ch : key)
      if (ch == ' ' || ch == '-') ch = '_';
    out.answers.number(key, n, 3);
  }
  s.figures.push_back(campaign_figure(spec, r));
  return out;
}

}  // namespace hinfcon::cli::reproduce
