#include "hinfcon/analysis/conditions/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "detail.h"
#include "report_detail.h"
#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"

namespace hinfcon::conditions {

using detail::g6;
using detail::kTwoPi;
using detail::number;
using detail::partition_json;
using detail::vec_json;
using nlohmann::json;

namespace {

std::string point_text(const ManifoldTrace& t, const Vec& q) {
  const Vec w = wrapped(t, q);
  std::string s = "(";
  for (int k = 0; k < w.size(); ++k) s += (k ? ", " : "") + g6(w[k]);
  return s + ")";
}

json curve_point(const ManifoldTrace& t, const CurvePoint& p) {
  return {{"component", p.component}, {"s", p.s}, {"q", vec_json(wrapped(t, p.q))}};
}

std::string percent(double part, double whole) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.0f%%", whole > 0.0 ? 100.0 * part / whole : 0.0);
  return buf;
}

std::string window_text(const ManifoldTrace& t) {
  std::string s;
  for (std::size_t k = 0; k < t.windows.size(); ++k) {
    const JointWindow& w = t.windows[k];
    s += (k ? ", q" : "q") + std::to_string(k + 1) + " in [" + g6(w.lower) + ", " + g6(w.upper) +
         (w.periodic ? ") wraps" : "]");
  }
  return s;
}

using figure::quoted;

// Appends a polyline of wrapped points, broken (blank line) where it wraps around and at its end.
void polyline(std::ostringstream& s, const ManifoldTrace& t, const std::vector<Vec>& q,
              const std::vector<double>* colour) {
  Vec prev;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Vec w = wrapped(t, q[i]);
    if (i > 0 && (w - prev).cwiseAbs().maxCoeff() > 0.5 * kTwoPi) s << "\n";
    s << format_number(w[0]) << " " << format_number(w[1]);
    if (colour) s << " " << format_number((*colour)[i]);
    s << "\n";
    prev = w;
  }
  s << "\n";
}

// Which conditions hold where it matters, one line each.
std::string verdict(const ConditionsReport& r, const std::string& indent) {
  const bool on_path = r.path && r.path->on_constraint;
  std::string v = "condition 1 holds" + indent + "condition 2 " +
                  (r.c2.holds ? "holds on the whole trace" : "fails on the trace");
  if (on_path)
    v += r.path->min_margin > r.options.singular_tol
             ? (r.c2.holds ? " and" : " but") + std::string(" holds along the desired path")
             : " and fails along the desired path";
  if (r.c3.consistent)
    v += indent + "condition 3 " +
         (r.c3.holds ? std::string(r.c3.consistent->proven ? "holds (certified)" : "holds (sampled)")
                     : "fails") +
         " over the consistent set";
  else
    v += indent + "condition 3 " +
         (r.c3.holds ? "holds over the whole Phi1 box"
                     : "fails at " + std::to_string(r.c3.failing_vertices) + " of " +
                           std::to_string(r.c3.vertices.size()) + " box vertices");
  if (!r.c3.holds && on_path)
    v +=
        r.path->min_lambda > 0.0 ? ", not along the desired path" : ", also along the desired path";
  return v;
}

json windows_json(const ManifoldTrace& t) {
  json windows = json::array();
  for (std::size_t k = 0; k < t.windows.size(); ++k)
    windows.push_back({{"joint", k + 1},
                       {"lower", t.windows[k].lower},
                       {"upper", t.windows[k].upper},
                       {"periodic", t.windows[k].periodic}});
  return windows;
}

// The traced components, every point with its conditions as one row.
json manifold_json(const ConditionsReport& r) {
  const ManifoldTrace& t = r.trace;
  json components = json::array();
  for (std::size_t ci = 0; ci < t.components.size(); ++ci) {
    const TraceComponent& comp = t.components[ci];
    json rows = json::array();
    for (std::size_t i = 0; i < comp.points.size(); ++i) {
      const PointConditions& p = r.points[ci][i];
      const Vec w = wrapped(t, comp.points[i].q);
      rows.push_back({comp.points[i].s, w[0], w[1], p.c2.det_J2, p.c2.margin, number(p.c2.norm_X),
                      number(p.c1), p.best, p.best_margin, p.lambda, p.vertex});
    }
    components.push_back({{"closed", comp.closed},
                          {"truncated", comp.truncated},
                          {"start", comp.start_end},
                          {"end", comp.finish_end},
                          {"length", comp.points.back().s},
                          {"columns",
                           {"s", "q1", "q2", "det_J2", "margin", "norm_J2inv_J1", "norm_pinv_L",
                            "best_partition", "best_margin", "lambda_min", "vertex"}},
                          {"points", rows}});
  }
  json branch_points = json::array();
  for (const CurvePoint& b : t.branch_points) branch_points.push_back(curve_point(t, b));
  return {{"seeds", t.seeds},
          {"length", t.length()},
          {"branch_points", branch_points},
          {"components", components}};
}

json condition2_json(const ConditionsReport& r) {
  const ManifoldTrace& t = r.trace;
  const Condition2Result& c2 = r.c2;
  json singular = json::array(), branches = json::array(), switches = json::array(),
       partitions = json::array();
  for (const CurvePoint& p : c2.singular_points) singular.push_back(curve_point(t, p));
  for (const Branch& b : c2.branches)
    branches.push_back({{"component", b.component},
                        {"s", {b.s_begin, b.s_end}},
                        {"theta1", {b.theta1_lower, b.theta1_upper}},
                        {"ends", {b.begin_kind, b.end_kind}}});
  for (std::size_t k = 0; k < c2.partitions.size(); ++k) {
    json p = partition_json(c2.partitions[k]);
    p["best_length"] = c2.best_length[k];
    partitions.push_back(p);
  }
  for (const PartitionSwitch& s : c2.switches)
    switches.push_back({{"at", curve_point(t, s.at)}, {"from", s.from}, {"to", s.to}});
  return {{"holds", c2.holds},
          {"margin", "sigma_min(J2), = |det J2| for m = 1"},
          {"min_abs_det_J2", c2.min_abs_det_J2},
          {"min_margin", c2.min_margin},
          {"min_margin_at", curve_point(t, c2.at_min)},
          {"max_norm_J2inv_J1", number(c2.max_norm_X)},
          {"max_norm_at", curve_point(t, c2.at_max)},
          {"unbounded", c2.unbounded},
          {"singular_length", c2.singular_length},
          {"singular_points", singular},
          {"branches", branches},
          {"partitions", partitions},
          {"switches", switches},
          {"min_best_margin", c2.min_best_margin},
          {"min_best_margin_at", curve_point(t, c2.at_min_best)}};
}

json condition3_json(const ConditionsReport& r) {
  const ManifoldTrace& t = r.trace;
  const Condition3Result& c3 = r.c3;
  json vertices = json::array();
  for (const VertexResult& v : c3.vertices) {
    json corner = json::array();
    for (bool u : v.vertex.upper) corner.push_back(u ? "upper" : "lower");
    vertices.push_back({{"corner", corner},
                        {"phi1", vec_json(v.vertex.phi)},
                        {"min_lambda", v.min_lambda},
                        {"at", curve_point(t, v.at)}});
  }
  if (c3.consistent)
    return {{"set", name_of(Condition3Set::kConsistent)},
            {"consistent", detail::consistent_json(*c3.consistent)},
            {"holds", c3.holds},
            {"min_lambda", c3.min_lambda},
            {"at", curve_point(t, c3.at)},
            {"failing_length", c3.failing_length},
            {"at_true_phi1", c3.at_true ? json(*c3.at_true) : json(nullptr)},
            {"at_phi1_hat0", c3.at_hat0 ? json(*c3.at_hat0) : json(nullptr)}};
  return {{"set", name_of(Condition3Set::kBox)},
          {"check", "every box vertex (lambda_min is concave in Phi1^: the exact minimum)"},
          {"holds", c3.holds},
          {"min_lambda", c3.min_lambda},
          {"vertex", c3.vertex},
          {"at", curve_point(t, c3.at)},
          {"failing_vertices", c3.failing_vertices},
          {"failing_length", c3.failing_length},
          {"at_true_phi1", c3.at_true ? json(*c3.at_true) : json(nullptr)},
          {"at_phi1_hat0", c3.at_hat0 ? json(*c3.at_hat0) : json(nullptr)},
          {"box_holds_true_phi1", c3.box_holds_true ? json(*c3.box_holds_true) : json(nullptr)},
          {"vertices", vertices}};
}

// The desired path's conditions, or null without a path.
json path_json(const ConditionsReport& r) {
  if (!r.path) return nullptr;
  const PathResult& p = *r.path;
  return {{"T", p.T},
          {"samples", p.samples},
          {"on_constraint", p.on_constraint},
          {"max_abs_psi", p.max_abs_psi},
          {"condition2_min_margin", p.min_margin},
          {"condition2_t", p.t_min_margin},
          {"condition2_q", vec_json(p.q_min_margin)},
          {"max_norm_J2inv_J1", number(p.max_norm_X)},
          {"max_norm_t", p.t_max_norm_X},
          {"condition3_min_lambda", p.min_lambda},
          {"condition3_t", p.t_min_lambda},
          {"condition3_vertex", p.vertex},
          {"condition3_consistent", p.consistent ? detail::consistent_json(*p.consistent) : json(nullptr)},
          {"good", p.good}};
}

// The summary's first lines: scenario, constraint, partition, region and the traced manifold.
void summary_header(std::ostringstream& s, const ConditionsReport& r,
                    const ConditionsProvenance& from) {
  const ManifoldTrace& t = r.trace;
  int closed = 0;
  for (const TraceComponent& comp : t.components) closed += comp.closed;
  s << "hinfcon check conditions: Theorem 1 on " << from.scenario << " (" << from.scenario_hash
    << ")\n"
    << "constraint   " << from.constraint << " [" << from.constraint_source << "]\n"
    << "partition    " << partition_text(r.options.partition) << "; alpha = " << g6(r.options.alpha)
    << ", kappa = " << g6(r.options.kappa) << "\n"
    << "region       " << window_text(t) << "\n"
    << "manifold     " << t.components.size() << " component(s), " << closed << " closed; length "
    << g6(t.length()) << " rad, " << t.size() << " points; " << t.branch_points.size()
    << " bifurcation point(s)";
  for (const CurvePoint& b : t.branch_points) s << " " << point_text(t, b.q);
  s << "\n\n";
}

// Condition 2's singular points, singular length and branches θ²(θ¹).
void summary_singularities(std::ostringstream& s, const ConditionsReport& r,
                           const std::string& indent) {
  const ManifoldTrace& t = r.trace;
  const Condition2Result& c2 = r.c2;
  if (!c2.singular_points.empty()) {
    s << indent << c2.singular_points.size() << " singular point(s) det J2 = 0 at q =";
    std::size_t shown = 0;
    for (const CurvePoint& p : c2.singular_points)
      if (shown++ < 3) s << " " << point_text(t, p.q);
    if (c2.singular_points.size() > 3) s << " ...";
  }
  if (c2.singular_length > 0.0)
    s << indent << "J2 singular along " << g6(c2.singular_length) << " rad of the trace";
  s << indent << c2.branches.size() << " branch(es) theta2(theta1), q"
    << r.options.partition.independent[0] + 1 << " in";
  std::size_t shown = 0;
  for (const Branch& b : c2.branches)
    if (shown++ < 2)
      s << (shown > 1 ? ", [" : " [") << g6(b.theta1_lower) << ", " << g6(b.theta1_upper) << "] ("
        << b.begin_kind << "-" << b.end_kind << ")";
  if (c2.branches.size() > 2) s << ", ...";
}

void summary_condition2(std::ostringstream& s, const ConditionsReport& r,
                        const std::string& indent) {
  const ManifoldTrace& t = r.trace;
  const Condition2Result& c2 = r.c2;
  s << "condition 2  " << (c2.holds ? "holds" : "FAILS")
    << " on the traced manifold: min |det J2| = " << g6(c2.min_abs_det_J2)
    << ", max ||J2^-1 J1|| = "
    << (c2.unbounded ? "unbounded" + indent + "(" + g6(c2.max_norm_X) + " at the nearest sample)"
                     : g6(c2.max_norm_X));
  summary_singularities(s, r, indent);
  s << indent << "best partition:";
  const char* sep = " ";
  for (std::size_t k = 0; k < c2.partitions.size(); ++k)
    if (c2.best_length[k] > 0.0) {
      s << sep << "theta1 = [q" << c2.partitions[k].independent[0] + 1 << "] on "
        << percent(c2.best_length[k], t.length());
      sep = ", ";
    }
  s << "; " << c2.switches.size() << " switch(es)" << indent << "min margin with switching "
    << g6(c2.min_best_margin)
    << (c2.min_best_margin > r.options.singular_tol ? " (the manifold is regular)"
                                                    : " (J = 0 there: not a manifold)")
    << "\n";
}

void summary_condition3(std::ostringstream& s, const ConditionsReport& r,
                        const std::string& indent) {
  const ManifoldTrace& t = r.trace;
  const Condition3Result& c3 = r.c3;
  if (c3.consistent) {
    s << detail::consistent_summary(*c3.consistent, r.options, "trace points", indent);
    if (c3.at_true) s << indent << "min over the trace at the true Phi1 " << g6(*c3.at_true);
    s << "\n";
    return;
  }
  s << "condition 3  " << (c3.holds ? "holds" : "FAILS")
    << " over the Phi1 box: min lambda_min((1+alpha)I + kappa M^) = " << g6(c3.min_lambda)
    << " at q = " << point_text(t, c3.at.q) << "," << indent << "vertex "
    << vertex_text(c3.vertices[c3.vertex].vertex) << " of the Phi1 box;" << indent
    << c3.failing_vertices << " of " << c3.vertices.size() << " vertices fail somewhere, on "
    << percent(c3.failing_length, t.length()) << " of the trace";
  if (c3.at_true || c3.at_hat0) {
    s << indent << "min over the trace";
    if (c3.at_true) s << " at the true Phi1 " << g6(*c3.at_true);
    if (c3.at_true && c3.at_hat0) s << ",";
    if (c3.at_hat0) s << " at Phi1_hat(0) " << g6(*c3.at_hat0);
  }
  if (c3.box_holds_true && !*c3.box_holds_true)
    s << indent << "note: the box does not hold the true Phi1";
  s << "\n";
}

void summary_path(std::ostringstream& s, const ConditionsReport& r, const std::string& indent) {
  if (!r.path) return;
  const PathResult& p = *r.path;
  s << "desired path theta_d(t), t in [0, " << g6(p.T) << "] s: ";
  if (!p.on_constraint) {
    s << "NOT on this constraint (max |Psi(theta_d)| = " << g6(p.max_abs_psi) << ")\n";
  } else {
    s << (p.good ? "stays in the good region" : "LEAVES the good region") << indent
      << "condition-2 margin min " << g6(p.min_margin) << " at t = " << g6(p.t_min_margin)
      << " s, max ||J2^-1 J1|| " << g6(p.max_norm_X) << indent << "condition-3 margin min "
      << g6(p.min_lambda) << " at t = " << g6(p.t_min_lambda) << " s, "
      << (p.consistent ? "over the consistent set (" + consistent_check_text(*p.consistent) + ")"
                       : "vertex " + vertex_text(r.c3.vertices[p.vertex].vertex))
      << "\n";
  }
}

}  // namespace

std::string conditions_json(const ConditionsReport& r, const ConditionsProvenance& from) {
  json j = detail::report_head(from, r.options);
  j["settings"]["windows"] = windows_json(r.trace);
  j["manifold"] = manifold_json(r);
  j["condition1"] = {{"holds", r.c1.holds},
                     {"reason", r.c1.reason},
                     {"max_norm_pinv_L", r.c1.max_norm},
                     {"points_evaluated", r.c1.evaluated}};
  j["condition2"] = condition2_json(r);
  j["condition3"] = condition3_json(r);
  j["desired_path"] = path_json(r);
  return j.dump(2) + "\n";
}

std::string conditions_summary(const ConditionsReport& r, const ConditionsProvenance& from) {
  const std::string indent = "\n             ";
  std::ostringstream s;
  summary_header(s, r, from);
  s << "condition 1  " << (r.c1.holds ? "holds" : "FAILS")
    << ": L^T L = I + X^T X >= I for L = [I; X] (15), so ||(L^T L)^-1 L^T|| <= 1;" << indent
    << "max along the trace " << g6(r.c1.max_norm) << " (" << r.c1.evaluated << " points)\n";
  summary_condition2(s, r, indent);
  summary_condition3(s, r, indent);
  summary_path(s, r, indent);
  s << "\nverdict      " << verdict(r, indent) << "\n";
  return s.str();
}

std::string conditions_figure_script(const ConditionsReport& r, const ConditionsProvenance& from) {
  const ManifoldTrace& t = r.trace;
  std::ostringstream s;
  double top = 0.0;
  for (const auto& pts : r.points)
    for (const PointConditions& p : pts) top = std::max(top, p.c2.margin);
  s << "set title " << quoted("Theorem 1, condition 2 on " + from.scenario) << ".\"\\n\"."
    << quoted(from.constraint) << " noenhanced font ',10'\n"
    << "set xlabel 'q1 (rad)'\nset ylabel 'q2 (rad)'\n"
    << "set cblabel 'condition-2 margin {/Symbol s}_{min}(J_2) = |det J_2| (units of {/Symbol Y} "
       "per rad)'\n"
    << "set xrange [" << format_number(t.windows[0].lower) << ":" << format_number(t.windows[0].upper)
    << "]\nset yrange [" << format_number(t.windows[1].lower) << ":"
    << format_number(t.windows[1].upper) << "]\n"
    << "set cbrange [0:" << format_number(top > 0.0 ? top : 1.0) << "]\n"
    << "set palette defined (0 '#b2182b', 0.25 '#ef8a62', 0.5 '#fddbc7', 0.75 '#67a9cf', "
       "1 '#2166ac')\n"
    << "set grid\nset key outside bottom center horizontal\nset size ratio -1\n";
  std::vector<std::string> plots;
  plots.push_back("'-' using 1:2:3 with lines lw 3 lc palette title 'manifold {/Symbol Y} = 0'");
  if (!r.c2.singular_points.empty())
    plots.push_back("'-' with points pt 7 ps 1.6 lc rgb 'black' title 'singular: det J_2 = 0'");
  if (!t.branch_points.empty())
    plots.push_back("'-' with points pt 6 ps 3 lw 2 lc rgb '#7b3294' title 'bifurcation: J = 0'");
  if (r.path && r.path->on_constraint)
    plots.push_back("'-' with lines lw 6 lc rgb '#1a1a1a' title 'desired path {/Symbol q}_d(t)'");
  s << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) s << (k ? ", \\\n     " : "") << plots[k];
  s << "\n";
  for (std::size_t ci = 0; ci < t.components.size(); ++ci) {
    std::vector<Vec> q;
    std::vector<double> margin;
    for (std::size_t i = 0; i < t.components[ci].points.size(); ++i) {
      q.push_back(t.components[ci].points[i].q);
      margin.push_back(r.points[ci][i].c2.margin);
    }
    polyline(s, t, q, &margin);
  }
  s << "e\n";
  if (!r.c2.singular_points.empty()) {
    for (const CurvePoint& p : r.c2.singular_points) {
      const Vec w = wrapped(t, p.q);
      s << format_number(w[0]) << " " << format_number(w[1]) << "\n";
    }
    s << "e\n";
  }
  if (!t.branch_points.empty()) {
    for (const CurvePoint& p : t.branch_points) {
      const Vec w = wrapped(t, p.q);
      s << format_number(w[0]) << " " << format_number(w[1]) << "\n";
    }
    s << "e\n";
  }
  if (r.path && r.path->on_constraint) {
    polyline(s, t, r.path->theta, nullptr);
    s << "e\n";
  }
  return s.str();
}

void write_conditions_figure(const ConditionsReport& r, const ConditionsProvenance& from,
                             const std::string& path) {
  figure::render(path, figure::terminal_for(path, 1000, 800), conditions_figure_script(r, from));
}

}  // namespace hinfcon::conditions
