#include "hinfcon/analysis/fit/data.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon::fit {


namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) fields.push_back(trim(f));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// The numeric columns `wanted` of CSV text (those in `optional` may be absent: then empty), and
// the line number of every row, for messages.
struct Columns {
  std::map<std::string, std::vector<double>> values;
  std::vector<int> line;
};

Columns read_columns(const std::string& text, const std::string& source,
                     const std::vector<std::string>& required,
                     const std::vector<std::string>& optional) {
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::vector<std::string> header;
  std::vector<int> index;  // position in a row of every wanted column, −1 when absent
  std::vector<std::string> wanted = required;
  wanted.insert(wanted.end(), optional.begin(), optional.end());
  Columns out;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = split(line);
    const std::string where = source + ":" + std::to_string(line_no);
    if (header.empty()) {
      header = fields;
      std::string listed;
      for (const std::string& h : header) listed += (listed.empty() ? "" : ", ") + h;
      for (const std::string& name : wanted) {
        const auto it = std::find(header.begin(), header.end(), name);
        const bool is_required =
            std::find(required.begin(), required.end(), name) != required.end();
        if (it == header.end() && is_required)
          throw ConfigError(source + ": missing column '" + name + "' (the header has: " + listed +
                            ")");
        if (it != header.end() && std::find(it + 1, header.end(), name) != header.end())
          throw ConfigError(where + ": column '" + name + "' appears twice in the header");
        index.push_back(it == header.end() ? -1 : static_cast<int>(it - header.begin()));
      }
      continue;
    }
    if (fields.size() != header.size())
      throw ConfigError(where + ": expected " + std::to_string(header.size()) + " fields (" +
                        std::to_string(header.size()) + " columns in the header), got " +
                        std::to_string(fields.size()));
    for (std::size_t c = 0; c < wanted.size(); ++c) {
      if (index[c] < 0) continue;
      const std::string& field = fields[static_cast<std::size_t>(index[c])];
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size())
        throw ConfigError(where + ": column '" + wanted[c] + "': cannot read '" + field +
                          "' as a number");
      if (!std::isfinite(v))
        throw ConfigError(where + ": column '" + wanted[c] + "' is not finite (" + field + ")");
      out.values[wanted[c]].push_back(v);
    }
    out.line.push_back(line_no);
  }
  if (header.empty()) throw ConfigError(source + ": empty file (no header row)");
  if (out.line.empty()) throw ConfigError(source + ": no samples after the header row");
  return out;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read " + path + ": no such file or not readable");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::vector<DeadzoneSamples> parse_deadzone_csv(const std::string& text,
                                                const std::string& source) {
  Columns c = read_columns(text, source, {"u", "tau"}, {"joint"});
  const std::vector<double>& joint = c.values["joint"];
  std::map<int, DeadzoneSamples> by_joint;
  for (std::size_t k = 0; k < c.line.size(); ++k) {
    int j = 1;
    if (!joint.empty()) {
      if (!(joint[k] >= 1.0) || joint[k] != std::floor(joint[k]) || joint[k] > 1e6)
        throw ConfigError(source + ":" + std::to_string(c.line[k]) +
                          ": column 'joint' must be a joint number 1, 2, ..., got " +
                          format_number(joint[k]));
      j = static_cast<int>(joint[k]);
    }
    DeadzoneSamples& d = by_joint[j];
    d.joint = j;
    d.u.push_back(c.values["u"][k]);
    d.tau.push_back(c.values["tau"][k]);
  }
  std::vector<DeadzoneSamples> out;
  for (auto& [j, d] : by_joint) out.push_back(std::move(d));
  return out;
}

BacklashSeries parse_backlash_csv(const std::string& text, const std::string& source) {
  Columns c = read_columns(text, source, {"t", "u", "tau"}, {});
  BacklashSeries s{c.values["t"], c.values["u"], c.values["tau"]};
  for (std::size_t k = 1; k < s.t.size(); ++k)
    if (!(s.t[k] > s.t[k - 1]))
      throw ConfigError(source + ":" + std::to_string(c.line[k]) +
                        ": time stamps must increase strictly, got t = " + format_number(s.t[k]) +
                        " after t = " + format_number(s.t[k - 1]) + " (line " +
                        std::to_string(c.line[k - 1]) + ")");
  return s;
}

std::vector<DeadzoneSamples> read_deadzone_csv(const std::string& path) {
  return parse_deadzone_csv(file_text(path), path);
}

BacklashSeries read_backlash_csv(const std::string& path) {
  return parse_backlash_csv(file_text(path), path);
}

std::string deadzone_csv(const std::vector<DeadzoneSamples>& joints) {
  std::string s = "joint,u,tau\n";
  for (const DeadzoneSamples& d : joints)
    for (std::size_t k = 0; k < d.u.size(); ++k)
      s += std::to_string(d.joint) + "," + format_number(d.u[k]) + "," + format_number(d.tau[k]) + "\n";
  return s;
}

std::string backlash_csv(const BacklashSeries& series) {
  std::string s = "t,u,tau\n";
  for (std::size_t k = 0; k < series.t.size(); ++k)
    s += format_number(series.t[k]) + "," + format_number(series.u[k]) + "," + format_number(series.tau[k]) + "\n";
  return s;
}

void SynthOptions::validate() const {
  if (samples < 1) throw ConfigError("samples: must be at least 1, got " + std::to_string(samples));
  if (!(noise >= 0.0) || !std::isfinite(noise))
    throw ConfigError("noise: the standard deviation must be finite and ≥ 0, got " + format_number(noise));
  if (!(outliers >= 0.0 && outliers < 0.5))
    throw ConfigError("outliers: the fraction must lie in [0, 0.5), got " + format_number(outliers));
}

void detail::add_gross_outliers(std::vector<double>& tau, double fraction, std::mt19937_64& rng) {
  if (tau.empty()) return;
  const auto [lo, hi] = std::minmax_element(tau.begin(), tau.end());
  const double range = *hi - *lo;
  std::vector<std::size_t> index(tau.size());
  for (std::size_t k = 0; k < index.size(); ++k) index[k] = k;
  std::shuffle(index.begin(), index.end(), rng);
  std::uniform_real_distribution<double> gross(0.2, 1.0);
  const auto count =
      static_cast<std::size_t>(std::lround(fraction * static_cast<double>(tau.size())));
  for (std::size_t k = 0; k < count; ++k) tau[index[k]] += gross(rng) * range;
}

}  // namespace hinfcon::fit
