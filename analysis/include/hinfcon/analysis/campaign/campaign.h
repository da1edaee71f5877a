#pragma once
// A campaign (issue 19): a base scenario, fixed edits to it ([base]) and axes over named scenario
// keys, sampled on a grid, a Latin hypercube, a Sobol or a Halton design; each point is run for
// every listed controller. Read from TOML (experiments/campaigns/*.toml shows every field):
//
//   [campaign]  name, scenario (built-in name or path relative to the file), controllers,
//               actuator, design = "grid" | "lhs" | "sobol" | "halton", samples, seed, skip
//   [base.*]    tables merged into the scenario before the axes are applied
//   [[axis]]    key ("start.path_parameter", "actuator.deadzone.b_r[2]",
//               "disturbance.terms[1].amplitude": indices 1-based), label (with units),
//               lo, hi, n (grid), scale = "linear" | "log", or values = [...] (grid)
//   [map]       x, y (axis keys), metrics (point_result.h names)
//   [boundary]  axis (a grid axis), iterations: bisection of the existence boundary
//
// Every field is checked; an error names the file, the line and the field.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/analysis/campaign/point_result.h"

namespace hinfcon::campaign {

enum class Design { kGrid, kLatinHypercube, kSobol, kHalton };
const char* name_of(Design d);

// One step of a key path: a table key, and for an array entry its 1-based index (0: none).
struct KeyStep {
  std::string name;
  int index = 0;
};
// "a.b[2].c" → {a}, {b, 2}, {c}; ConfigError for an empty step or a bad index.
std::vector<KeyStep> parse_key(const std::string& key);

struct Axis {
  std::string key, label;
  std::vector<KeyStep> path;
  double lo = 0.0, hi = 0.0;
  bool log = false;
  std::vector<double> values;  // the grid's values (given, or n from lo to hi)

  // The value at u ∈ [0, 1]: lo + u (hi − lo), or lo (hi/lo)^u on a log axis.
  double at(double u) const;
  // The midpoint of [a, b] on the axis's scale (geometric on a log axis).
  double middle(double a, double b) const;
};

struct MapSpec {
  std::string x, y;             // axis keys
  std::vector<Metric> metrics;  // one map each, beside the outcome map
};

struct BoundarySpec {
  std::string axis;  // the axis bisected between neighbouring grid values of differing existence
  int iterations = 5;
};

struct CampaignSpec {
  std::string name, source, scenario;
  std::string base_text;  // the scenario's TOML with [base] merged in
  std::vector<std::string> controllers;
  std::string actuator = "deadzone";
  Design design = Design::kGrid;
  int samples = 0;  // lhs, sobol, halton
  std::uint64_t seed = 1;
  long skip = 0;
  std::vector<Axis> axes;
  std::optional<MapSpec> map;
  std::optional<BoundarySpec> boundary;

  int axis_index(const std::string& key) const;  // -1 when no axis has that key
};

CampaignSpec load_campaign(const std::string& path);
// `dir` resolves a relative scenario path.
CampaignSpec parse_campaign(const std::string& text, const std::string& source,
                            const std::string& dir);

// The points of the design, each one value per axis, in point order (grid: the first axis
// slowest).
std::vector<std::vector<double>> campaign_points(const CampaignSpec& spec);

// The scenario TOML of a point: base_text with every axis key set to its value. ConfigError
// naming the key when it does not exist in the base scenario or is not a number.
std::string point_scenario_text(const CampaignSpec& spec, const std::vector<double>& x);

// The journal key of a run: the hash of the hinfcon version, law, actuator and scenario text.
std::string job_key(const std::string& controller, const std::string& actuator,
                    const std::string& scenario_text);

}  // namespace hinfcon::campaign
