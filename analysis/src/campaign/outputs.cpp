#include "hinfcon/analysis/campaign/outputs.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"

namespace hinfcon::campaign {

namespace {

// Outcome colours of the maps (one per outcome, in Outcome order).
constexpr const char* kOutcomeColours[kNumOutcomes] = {
    "#2e7d32", "#c62828", "#ef6c00", "#ad1457", "#6a1b9a", "#455a64", "#000000", "#795548", "#9e9e9e"};

std::string num(double x) { return std::isfinite(x) ? format_number(x) : ""; }

std::string gp(double x) {
  if (!std::isfinite(x)) return "NaN";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

}  // namespace

std::string table_csv(const CampaignSpec& spec, const CampaignResult& r) {
  std::string s = "point,controller";
  for (const Axis& a : spec.axes) s += "," + a.key;
  s += ",scenario_hash," + table_header_fields() + "\n";
  for (const Row& row : r.rows) {
    s += std::to_string(row.point + 1) + "," + spec.controllers[row.controller];
    for (double x : row.x) s += "," + format_number(x);
    s += "," + row.hash + "," + table_fields(row.result) + "\n";
  }
  return s;
}

std::string boundary_csv(const CampaignSpec& spec, const CampaignResult& r) {
  const int a = spec.axis_index(spec.boundary->axis);
  std::string s = "controller";
  for (std::size_t d = 0; d < spec.axes.size(); ++d)
    if (static_cast<int>(d) != a) s += "," + spec.axes[d].key;
  s += ",exists_at,breaks_at,breaking_outcome,breaking_certified,breaking_stop_time,runs,status\n";
  for (const Bracket& b : r.brackets) {
    s += spec.controllers[b.controller];
    for (std::size_t d = 0; d < spec.axes.size(); ++d)
      if (static_cast<int>(d) != a) s += "," + format_number(b.x[d]);
    s += "," + format_number(b.exists_at) + "," + format_number(b.breaks_at) + "," +
         name_of(b.breaking.outcome) + "," + (b.breaking.certified ? "1" : "0") + "," +
         num(b.breaking.metric(Metric::kStopTime)) + "," + std::to_string(b.runs.size()) + "," +
         b.status + "\n";
  }
  return s;
}

std::string summary_text(const CampaignSpec& spec, const CampaignResult& r) {
  std::string s = "campaign " + spec.name + " (" + spec.source + "): " +
                  std::to_string(r.rows.size() / spec.controllers.size()) + " points (" +
                  name_of(spec.design) + ") x " + std::to_string(spec.controllers.size()) +
                  " controllers, actuator " + spec.actuator + "\n";
  for (std::size_t c = 0; c < spec.controllers.size(); ++c) {
    std::map<int, int> counts;
    int certified = 0;
    for (const Row& row : r.rows)
      if (row.controller == static_cast<int>(c)) {
        ++counts[static_cast<int>(row.result.outcome)];
        certified += breaks_down(row.result.outcome) && row.result.certified;
      }
    s += spec.controllers[c] + ":";
    for (const auto& [o, n] : counts) s += " " + std::string(name_of(static_cast<Outcome>(o))) + " " + std::to_string(n) + ";";
    s += " certified breakdowns " + std::to_string(certified) + "\n";
  }
  std::set<std::string> notes;
  for (const Row& row : r.rows)
    if (row.result.outcome == Outcome::kInvalid && notes.size() < 3) notes.insert(row.result.note);
  for (const std::string& n : notes) s += "invalid point: " + n + "\n";
  if (!spec.boundary) return s;
  s += "existence boundary along " + spec.boundary->axis + " (bisection, " +
       std::to_string(spec.boundary->iterations) + " iterations): " + std::to_string(r.brackets.size()) +
       " brackets\n";
  const int a = spec.axis_index(spec.boundary->axis);
  for (const Bracket& b : r.brackets) {
    s += "  " + spec.controllers[b.controller];
    for (std::size_t d = 0; d < spec.axes.size(); ++d)
      if (static_cast<int>(d) != a) s += ", " + spec.axes[d].key + " = " + format_number(b.x[d]);
    s += ": exists at " + format_number(b.exists_at) + ", " + name_of(b.breaking.outcome) + " at " +
         format_number(b.breaks_at);
    if (std::isfinite(b.breaking.metric(Metric::kStopTime)))
      s += " (t = " + format_approx(b.breaking.metric(Metric::kStopTime)) + " s)";
    s += b.status == "bisected" ? "\n" : "; " + b.status + "\n";
  }
  return s;
}

namespace {

std::string axis_setup(const Axis& a, const char* which) {
  std::string s = std::string("set ") + which + "label " + figure::quoted(a.label) + " noenhanced\n";
  if (a.log) s += std::string("set logscale ") + which + "\n";
  return s;
}

std::string header(const Axis& ax, const Axis& ay, const std::string& title) {
  return "set title " + figure::quoted(title) + " noenhanced\n" + axis_setup(ax, "x") +
         axis_setup(ay, "y") +
         "set grid\nset key below horizontal\n"
         "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n"
         "set format y '%g'\nset format x '%g'\n";
}

// The boundary brackets of law c as error bars along the boundary axis (empty when no bracket
// lies in this map's plane).
std::string boundary_block(const CampaignSpec& spec, const CampaignResult& r, int c, int ix, int iy,
                           std::string& plot) {
  if (!spec.boundary) return "";
  const int a = spec.axis_index(spec.boundary->axis);
  if (a != ix && a != iy) return "";
  std::string d = "$boundary << EOD\n";
  int n = 0;
  for (const Bracket& b : r.brackets) {
    if (b.controller != c) continue;
    std::vector<double> lo = b.x, hi = b.x, mid = b.x;
    lo[a] = std::min(b.exists_at, b.breaks_at);
    hi[a] = std::max(b.exists_at, b.breaks_at);
    mid[a] = 0.5 * (lo[a] + hi[a]);
    d += gp(mid[ix]) + " " + gp(mid[iy]) + " " + gp(lo[ix]) + " " + gp(hi[ix]) + " " + gp(lo[iy]) +
         " " + gp(hi[iy]) + "\n";
    ++n;
  }
  if (n == 0) return "";
  plot += ", $boundary using 1:2:3:4:5:6 with xyerrorbars lc rgb 'black' lw 2 pt 7 ps 0.6 title 'existence boundary (bisection)'";
  return d + "EOD\n";
}

void draw_outcome_map(const CampaignSpec& spec, const CampaignResult& r, int c, int ix, int iy,
                      const std::string& path) {
  const Axis &ax = spec.axes[ix], &ay = spec.axes[iy];
  std::string data, plot;
  for (int o = 0; o < kNumOutcomes; ++o) {
    std::string block;
    for (const Row& row : r.rows)
      if (row.controller == c && static_cast<int>(row.result.outcome) == o)
        block += gp(row.x[ix]) + " " + gp(row.x[iy]) + "\n";
    if (block.empty()) continue;
    data += "$o" + std::to_string(o) + " << EOD\n" + block + "EOD\n";
    plot += std::string(plot.empty() ? "plot " : ", ") + "$o" + std::to_string(o) +
            " using 1:2 with points pt 5 ps 1.6 lc rgb '" + kOutcomeColours[o] + "' title '" +
            name_of(static_cast<Outcome>(o)) + "'";
  }
  if (plot.empty()) return;
  data += boundary_block(spec, r, c, ix, iy, plot);
  const std::string title = spec.name + ": outcome, " + spec.controllers[c] + " / " + spec.actuator;
  figure::render(path, figure::terminal_for(path, 900, 600), header(ax, ay, title) + data + plot + "\n");
}

void draw_metric_map(const CampaignSpec& spec, const CampaignResult& r, int c, int ix, int iy,
                     Metric m, const std::string& path) {
  const Axis &ax = spec.axes[ix], &ay = spec.axes[iy];
  std::string block;
  double lo = INFINITY, hi = -INFINITY;
  for (const Row& row : r.rows) {
    const double v = row.result.metric(m);
    if (row.controller != c || !std::isfinite(v)) continue;
    block += gp(row.x[ix]) + " " + gp(row.x[iy]) + " " + gp(v) + "\n";
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  std::string plot = "plot $m using 1:2:3 with points pt 5 ps 1.6 lc palette title " +
                     figure::quoted(std::string(name_of(m)) + " (" + unit_of(m) + ")") + " noenhanced";
  std::string data = "$m << EOD\n" + (block.empty() ? "NaN NaN NaN\n" : block) + "EOD\n";
  data += boundary_block(spec, r, c, ix, iy, plot);
  std::string cb = "set cblabel " + figure::quoted(std::string(name_of(m)) + " (" + unit_of(m) + ")") + " noenhanced\n";
  if (lo > 0.0 && hi > 100.0 * lo) cb += "set logscale cb\nset format cb '%.0e'\n";
  const std::string title = spec.name + ": " + name_of(m) + ", " + spec.controllers[c] + " / " +
                            spec.actuator + " (points that have it)";
  figure::render(path, figure::terminal_for(path, 900, 600),
                 header(ax, ay, title) + cb + "set palette rgbformulae 33,13,10\n" + data + plot + "\n");
}

}  // namespace

std::vector<std::string> draw_maps(const CampaignSpec& spec, const CampaignResult& r,
                                   const std::string& dir) {
  std::vector<std::string> files;
  if (!spec.map) return files;
  ensure_directory(dir + "/maps");
  const int ix = spec.axis_index(spec.map->x), iy = spec.axis_index(spec.map->y);
  for (int c = 0; c < static_cast<int>(spec.controllers.size()); ++c) {
    for (const char* ext : {".svg", ".png"}) {
      const std::string f = "maps/" + spec.controllers[c] + "-outcome" + ext;
      draw_outcome_map(spec, r, c, ix, iy, dir + "/" + f);
      files.push_back(f);
      for (Metric m : spec.map->metrics) {
        const std::string g = "maps/" + spec.controllers[c] + "-" + name_of(m) + ext;
        draw_metric_map(spec, r, c, ix, iy, m, dir + "/" + g);
        files.push_back(g);
      }
    }
  }
  return files;
}

void write_outputs(const CampaignSpec& spec, const CampaignResult& r, const std::string& dir) {
  ensure_directory(dir);
  write_file_atomic(dir + "/table.csv", table_csv(spec, r));
  if (spec.boundary) write_file_atomic(dir + "/boundary.csv", boundary_csv(spec, r));
  write_file_atomic(dir + "/summary.txt", summary_text(spec, r));
  draw_maps(spec, r, dir);
}

}  // namespace hinfcon::campaign
