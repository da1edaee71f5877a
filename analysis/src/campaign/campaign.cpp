#include "hinfcon/analysis/campaign/campaign.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hinfcon/analysis/campaign/sampling.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/common/toml_reader.h"
#include "hinfcon/scenario/scenario_file.h"

namespace hinfcon::campaign {

namespace {

constexpr const char* kDesignNames[] = {"grid", "lhs", "sobol", "halton"};

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(what + " " + path + ": cannot be read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Merges `from` into `into`: tables recursively, anything else replaced.
void merge_tables(toml::table& into, const toml::table& from) {
  for (const auto& [k, v] : from) {
    toml::node* have = into.get(k.str());
    if (have && have->is_table() && v.is_table())
      merge_tables(*have->as_table(), *v.as_table());
    else
      into.insert_or_assign(k.str(), v);
  }
}

std::string to_text(const toml::table& t) {
  std::ostringstream os;
  os << t << "\n";
  return os.str();
}

// The base scenario's TOML with [base] merged in.
std::string base_scenario_text(const TomlTable& c, const toml::table* base, const std::string& dir) {
  const std::string name = c.string("scenario");
  std::string text;
  std::string source = "builtin:" + name;
  bool builtin = false;
  for (const std::string& b : builtin_scenario_names()) builtin = builtin || b == name;
  if (builtin) {
    text = builtin_scenario_text(name);
  } else {
    std::filesystem::path p(name);
    if (p.is_relative()) p = std::filesystem::path(dir) / p;
    source = p.string();
    text = read_text(source, "campaign.scenario");
  }
  if (!base) return text;
  toml::table t = TomlReader(source).parse(text);
  merge_tables(t, *base);
  return to_text(t);
}

std::vector<std::string> string_list(const TomlTable& t, const char* key) {
  const toml::array& a = t.reader().array(t.need(key), t.field(key));
  std::vector<std::string> out;
  for (const toml::node& n : a) {
    const auto s = n.value<std::string>();
    if (!s) t.fail(key, "expected an array of strings, got " + std::string(toml_type_name(n)));
    out.push_back(*s);
  }
  if (out.empty()) t.fail(key, "expected at least one entry");
  return out;
}

Axis read_axis(const TomlTable& t) {
  t.allow({"key", "label", "lo", "hi", "n", "scale", "values"});
  Axis a;
  a.key = t.string("key");
  try {
    a.path = parse_key(a.key);
  } catch (const ConfigError& e) {
    t.fail("key", e.what());
  }
  a.label = t.find("label") ? t.string("label") : a.key;
  if (t.find("scale")) {
    const std::string s = t.string("scale");
    if (s != "linear" && s != "log") t.fail("scale", "expected linear or log, got " + s);
    a.log = s == "log";
  }
  if (t.find("values")) {
    if (t.find("lo") || t.find("hi") || t.find("n"))
      t.fail("values", "give either values or lo, hi (and n), not both");
    const toml::array& v = t.reader().array(t.need("values"), t.field("values"));
    for (const toml::node& n : v) a.values.push_back(t.reader().number(n, t.field("values")));
    if (a.values.empty()) t.fail("values", "expected at least one value");
    a.lo = *std::min_element(a.values.begin(), a.values.end());
    a.hi = *std::max_element(a.values.begin(), a.values.end());
    return a;
  }
  a.lo = t.number("lo");
  a.hi = t.number("hi");
  if (!(a.lo < a.hi))
    t.fail("hi", "expected lo < hi, got [" + format_number(a.lo) + ", " + format_number(a.hi) + "]");
  if (a.log && !(a.lo > 0.0)) t.fail("lo", "a log axis needs lo > 0, got " + format_number(a.lo));
  if (t.find("n")) {
    const long n = t.integer("n");
    if (n < 2 || n > 100000) t.fail("n", "expected 2..100000 grid values, got " + std::to_string(n));
    for (long k = 0; k < n; ++k) a.values.push_back(a.at(static_cast<double>(k) / (n - 1)));
  }
  return a;
}

void read_design(const TomlTable& c, CampaignSpec& s) {
  const std::string d = c.find("design") ? c.string("design") : "grid";
  int k = 0;
  while (k < 4 && d != kDesignNames[k]) ++k;
  if (k == 4) c.fail("design", "expected grid, lhs, sobol or halton, got " + d);
  s.design = static_cast<Design>(k);
  if (s.design != Design::kGrid) {
    const long n = c.integer("samples");
    if (n < 1 || n > 10000000) c.fail("samples", "expected 1..10^7 samples, got " + std::to_string(n));
    s.samples = static_cast<int>(n);
  } else if (c.find("samples")) {
    c.fail("samples", "a grid has the points of its axes' values; samples is for lhs, sobol, halton");
  }
  if (c.find("seed")) {
    const long seed = c.integer("seed");
    if (seed < 0) c.fail("seed", "expected a seed >= 0, got " + std::to_string(seed));
    s.seed = static_cast<std::uint64_t>(seed);
  }
  if (c.find("skip")) s.skip = c.integer("skip");
}

void read_axes(const TomlTable& top, CampaignSpec& s) {
  const toml::node* axes = top.find("axis");
  if (!axes || !axes->is_array_of_tables())
    top.fail_table("expected one or more [[axis]] tables");
  int k = 0;
  for (const toml::node& n : *axes->as_array()) {
    const TomlTable t(top.reader(), *n.as_table(), "axis[" + std::to_string(++k) + "]");
    Axis a = read_axis(t);
    if (s.axis_index(a.key) >= 0) t.fail("key", "axis " + a.key + " given twice");
    if (s.design == Design::kGrid && a.values.empty())
      t.fail("n", "a grid axis needs n or values");
    if (s.design != Design::kGrid && !a.values.empty())
      t.fail("values", "a sampled axis takes lo and hi only");
    s.axes.push_back(std::move(a));
  }
}

void read_map_and_boundary(const TomlTable& top, CampaignSpec& s) {
  if (const auto m = top.optional_table("map")) {
    m->allow({"x", "y", "metrics"});
    MapSpec map{m->string("x"), m->string("y"), {}};
    if (s.axis_index(map.x) < 0) m->fail("x", "no axis has the key " + map.x);
    if (s.axis_index(map.y) < 0) m->fail("y", "no axis has the key " + map.y);
    if (map.x == map.y) m->fail("y", "the map needs two different axes");
    if (m->find("metrics"))
      for (const std::string& name : string_list(*m, "metrics")) {
        const auto metric = metric_named(name);
        if (!metric) m->fail("metrics", "unknown metric " + name + " (known: " + table_header_fields() + ")");
        map.metrics.push_back(*metric);
      }
    s.map = map;
  }
  if (const auto b = top.optional_table("boundary")) {
    b->allow({"axis", "iterations"});
    BoundarySpec bs{b->string("axis"), 5};
    if (s.axis_index(bs.axis) < 0) b->fail("axis", "no axis has the key " + bs.axis);
    if (s.design != Design::kGrid) b->fail("axis", "bisection needs design = \"grid\"");
    if (b->find("iterations")) {
      const long it = b->integer("iterations");
      if (it < 1 || it > 40) b->fail("iterations", "expected 1..40, got " + std::to_string(it));
      bs.iterations = static_cast<int>(it);
    }
    s.boundary = bs;
  }
}

}  // namespace

const char* name_of(Design d) { return kDesignNames[static_cast<int>(d)]; }

std::vector<KeyStep> parse_key(const std::string& key) {
  std::vector<KeyStep> path;
  std::size_t i = 0;
  while (i <= key.size()) {
    const std::size_t end = std::min(key.find('.', i), key.size());
    std::string step = key.substr(i, end - i);
    KeyStep k;
    const std::size_t br = step.find('[');
    if (br != std::string::npos) {
      if (step.back() != ']') throw ConfigError("key " + key + ": expected name[index]");
      const std::string idx = step.substr(br + 1, step.size() - br - 2);
      k.index = std::atoi(idx.c_str());
      if (k.index < 1 || idx.find_first_not_of("0123456789") != std::string::npos)
        throw ConfigError("key " + key + ": indices are 1-based integers, got [" + idx + "]");
      step = step.substr(0, br);
    }
    if (step.empty()) throw ConfigError("key " + key + ": empty step");
    k.name = step;
    path.push_back(k);
    i = end + 1;
  }
  return path;
}

double Axis::at(double u) const { return log ? lo * std::pow(hi / lo, u) : lo + u * (hi - lo); }

double Axis::middle(double a, double b) const { return log ? std::sqrt(a * b) : 0.5 * (a + b); }

int CampaignSpec::axis_index(const std::string& key) const {
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (axes[k].key == key) return static_cast<int>(k);
  return -1;
}

CampaignSpec load_campaign(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_campaign(read_text(path, "campaign"), path, dir.empty() ? "." : dir);
}

CampaignSpec parse_campaign(const std::string& text, const std::string& source,
                            const std::string& dir) {
  const TomlReader r(source);
  const toml::table root = r.parse(text);
  const TomlTable top(r, root, "");
  top.allow({"campaign", "base", "axis", "map", "boundary"});
  const TomlTable c = top.table("campaign");
  c.allow({"name", "scenario", "controllers", "actuator", "design", "samples", "seed", "skip"});
  CampaignSpec s;
  s.source = source;
  s.name = c.string("name");
  s.scenario = c.string("scenario");
  s.controllers = string_list(c, "controllers");
  for (const std::string& law : s.controllers) parse_kind<ControllerKind>(law, source + ": campaign.controllers");
  if (c.find("actuator")) s.actuator = c.string("actuator");
  parse_kind<ActuatorKind>(s.actuator, source + ": campaign.actuator");
  read_design(c, s);
  const toml::node* base = root.get("base");
  if (base && !base->is_table()) top.fail("base", "expected a table of scenario sections");
  s.base_text = base_scenario_text(c, base ? base->as_table() : nullptr, dir);
  read_axes(top, s);
  read_map_and_boundary(top, s);
  // Every key must exist in the base scenario, and the lower corner must read as a scenario.
  std::vector<double> corner;
  for (const Axis& a : s.axes) corner.push_back(a.lo);
  parse_scenario(point_scenario_text(s, corner), source + " (lower corner)", "campaign");
  return s;
}

std::vector<std::vector<double>> campaign_points(const CampaignSpec& s) {
  const int dim = static_cast<int>(s.axes.size());
  std::vector<std::vector<double>> pts;
  if (s.design == Design::kGrid) {
    std::vector<std::size_t> idx(dim, 0);
    for (;;) {
      std::vector<double> x(dim);
      for (int d = 0; d < dim; ++d) x[d] = s.axes[d].values[idx[d]];
      pts.push_back(std::move(x));
      int d = dim - 1;  // the last axis fastest
      while (d >= 0 && ++idx[d] == s.axes[d].values.size()) idx[d--] = 0;
      if (d < 0) return pts;
    }
  }
  const UnitPoints u = s.design == Design::kLatinHypercube ? latin_hypercube(s.samples, dim, s.seed)
                       : s.design == Design::kSobol        ? sobol(s.samples, dim, s.skip)
                                                           : halton(s.samples, dim, s.skip);
  for (const auto& p : u) {
    std::vector<double> x(dim);
    for (int d = 0; d < dim; ++d) x[d] = s.axes[d].at(p[d]);
    pts.push_back(std::move(x));
  }
  return pts;
}

namespace {

// Whether the key's slot holds an integer (then v must be integral); ConfigError when the slot is
// missing or not a number.
bool integer_slot(const toml::node* slot, const std::string& key, double v) {
  if (!slot) throw ConfigError("campaign axis " + key + ": no such key in the base scenario (add it under [base])");
  if (slot->is_integer()) {
    if (v != std::floor(v)) throw ConfigError("campaign axis " + key + ": an integer key, got " + format_number(v));
    return true;
  }
  if (!slot->is_floating_point())
    throw ConfigError("campaign axis " + key + ": expected a number in the base scenario, got " +
                      toml_type_name(*slot));
  return false;
}

void set_key(toml::table& root, const Axis& a, double v) {
  toml::table* t = &root;
  for (std::size_t k = 0; k < a.path.size(); ++k) {
    const KeyStep& s = a.path[k];
    const bool last = k + 1 == a.path.size();
    toml::node* n = t->get(s.name);
    if (s.index > 0) {
      toml::array* arr = n ? n->as_array() : nullptr;
      if (!arr || s.index > static_cast<int>(arr->size()))
        throw ConfigError("campaign axis " + a.key + ": " + s.name + " has no entry " + std::to_string(s.index));
      n = arr->get(static_cast<std::size_t>(s.index - 1));
      if (last) {
        const auto at = arr->begin() + (s.index - 1);
        if (integer_slot(n, a.key, v))
          arr->replace(at, static_cast<int64_t>(v));
        else
          arr->replace(at, v);
        return;
      }
    } else if (last) {
      if (integer_slot(n, a.key, v))
        t->insert_or_assign(s.name, static_cast<int64_t>(v));
      else
        t->insert_or_assign(s.name, v);
      return;
    }
    t = n ? n->as_table() : nullptr;
    if (!t) throw ConfigError("campaign axis " + a.key + ": " + s.name + " is not a table in the base scenario");
  }
}

}  // namespace

std::string point_scenario_text(const CampaignSpec& s, const std::vector<double>& x) {
  toml::table t = TomlReader("campaign " + s.name + " base").parse(s.base_text);
  for (std::size_t k = 0; k < s.axes.size(); ++k) set_key(t, s.axes[k], x[k]);
  return to_text(t);
}

std::string job_key(const std::string& controller, const std::string& actuator,
                    const std::string& scenario_text) {
  return fnv1a_hex(std::string(HINFCON_VERSION) + "\n" + controller + "\n" + actuator + "\n" +
                   scenario_text);
}

}  // namespace hinfcon::campaign
