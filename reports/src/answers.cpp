#include "hinfcon/reports/answers.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "hinfcon/common/error.h"

namespace hinfcon::reports {

namespace {

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string number_text(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

void check_key(const std::string& key) {
  if (key.empty() || key.find_first_of(" \t=;#\n") != std::string::npos)
    throw ConfigError("answer key \"" + key + "\": expected a non-empty name without spaces, "
                      "'=', ';' or '#'");
}

std::string describe(const Answer& a) {
  switch (a.kind) {
    case Answer::Kind::kDigits:
      return number_text(a.value, a.digits + 2) + " (" + std::to_string(a.digits) + " digits)";
    case Answer::Kind::kOrder:
      return number_text(a.value, 3) + " (order of magnitude)";
    case Answer::Kind::kBelow:
      return number_text(a.value, 3) + " (magnitude below " + number_text(a.bound, 3) + ")";
    case Answer::Kind::kText:
      return "\"" + a.text + "\"";
  }
  return "";
}

}  // namespace

void AnswerFile::add(Answer a) {
  check_key(a.key);
  for (const Answer& e : entries_)
    if (e.key == a.key) throw ConfigError("answer key \"" + a.key + "\" given twice");
  entries_.push_back(std::move(a));
}

void AnswerFile::number(const std::string& key, double value, int digits) {
  if (digits < 1 || digits > 15)
    throw ConfigError("answer " + key + ": digits must be 1 to 15, got " + std::to_string(digits));
  Answer a;
  a.key = key;
  a.kind = Answer::Kind::kDigits;
  a.value = value;
  a.digits = digits;
  add(a);
}

void AnswerFile::order(const std::string& key, double value) {
  Answer a;
  a.key = key;
  a.kind = Answer::Kind::kOrder;
  a.value = value;
  add(a);
}

void AnswerFile::below(const std::string& key, double value, double bound) {
  if (!(bound > 0.0))
    throw ConfigError("answer " + key + ": the bound must be positive, got " +
                      number_text(bound, 3));
  Answer a;
  a.key = key;
  a.kind = Answer::Kind::kBelow;
  a.value = value;
  a.bound = bound;
  add(a);
}

void AnswerFile::text(const std::string& key, const std::string& value) {
  if (value.find_first_of("\n;#") != std::string::npos || trimmed(value) != value)
    throw ConfigError("answer " + key + ": text must be one line without ';', '#' or surrounding "
                      "blanks");
  Answer a;
  a.key = key;
  a.kind = Answer::Kind::kText;
  a.text = value;
  add(a);
}

std::string AnswerFile::to_text(const std::string& header) const {
  std::ostringstream os;
  std::istringstream hs(header);
  for (std::string line; std::getline(hs, line);) os << "# " << line << "\n";
  for (const Answer& a : entries_) {
    os << a.key << " = ";
    switch (a.kind) {
      case Answer::Kind::kDigits:
        os << number_text(a.value, a.digits + 2) << " ; digits " << a.digits;
        break;
      case Answer::Kind::kOrder:
        os << number_text(a.value, 3) << " ; order";
        break;
      case Answer::Kind::kBelow:
        os << number_text(a.value, 3) << " ; below " << format_number(a.bound);  // round-trips
        break;
      case Answer::Kind::kText:
        os << a.text;
        break;
    }
    os << "\n";
  }
  return os.str();
}

AnswerFile AnswerFile::parse(const std::string& text, const std::string& source) {
  AnswerFile f;
  std::istringstream is(text);
  int line_no = 0;
  for (std::string raw; std::getline(is, raw);) {
    ++line_no;
    const std::string line = trimmed(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw ConfigError(where + "expected 'key = value', got " + line);
    Answer a;
    a.key = trimmed(line.substr(0, eq));
    std::string rest = line.substr(eq + 1), rule;
    const auto semi = rest.find(';');
    if (semi != std::string::npos) {
      rule = trimmed(rest.substr(semi + 1));
      rest = rest.substr(0, semi);
    }
    const std::string value = trimmed(rest);
    try {
      if (rule.empty()) {
        f.text(a.key, value);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0')
        throw ConfigError("expected a number before ';', got \"" + value + "\"");
      if (rule == "order") {
        f.order(a.key, v);
      } else if (rule.rfind("below", 0) == 0) {
        const std::string b = trimmed(rule.substr(5));
        char* bend = nullptr;
        const double bound = std::strtod(b.c_str(), &bend);
        if (b.empty() || *bend != '\0')
          throw ConfigError("expected 'below BOUND', got \"" + rule + "\"");
        f.below(a.key, v, bound);
      } else if (rule.rfind("digits", 0) == 0) {
        const std::string d = trimmed(rule.substr(6));
        char* dend = nullptr;
        const long digits = std::strtol(d.c_str(), &dend, 10);
        if (d.empty() || *dend != '\0')
          throw ConfigError("expected 'digits N', got \"" + rule + "\"");
        f.number(a.key, v, static_cast<int>(digits));
      } else {
        throw ConfigError("expected 'digits N', 'order' or 'below BOUND' after ';', got \"" +
                          rule + "\"");
      }
    } catch (const ConfigError& e) {
      throw ConfigError(where + e.what());
    }
  }
  return f;
}

bool agrees(const Answer& expected, const Answer& got) {
  if (expected.kind == Answer::Kind::kText || got.kind == Answer::Kind::kText)
    return expected.kind == got.kind && expected.text == got.text;
  if (expected.kind != got.kind) return false;  // the rule is part of the answer
  const double a = expected.value, b = got.value;
  if (expected.kind == Answer::Kind::kBelow) return std::abs(b) <= expected.bound;  // NaN: false
  if (!std::isfinite(a) || !std::isfinite(b)) return a == b;
  if (expected.kind == Answer::Kind::kOrder) {
    constexpr double kTiny = 1e-300;
    if (std::abs(a) < kTiny && std::abs(b) < kTiny) return true;
    if ((a < 0) != (b < 0) || std::abs(a) < kTiny || std::abs(b) < kTiny) return false;
    return std::abs(std::log10(a / b)) <= 1.0;
  }
  const double scale = std::max(std::abs(a), std::abs(b));
  if (scale == 0.0) return true;
  const double e = std::floor(std::log10(scale));
  return std::abs(a - b) <= std::pow(10.0, e - expected.digits + 1) * (1.0 + 1e-12);
}

std::vector<std::string> compare_answers(const AnswerFile& expected, const AnswerFile& got) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const Answer& e : expected.entries()) {
    seen.insert(e.key);
    const Answer* g = nullptr;
    for (const Answer& x : got.entries())
      if (x.key == e.key) g = &x;
    if (!g) {
      out.push_back(e.key + ": expected " + describe(e) + ", missing");
    } else if (!agrees(e, *g)) {
      out.push_back(e.key + ": expected " + describe(e) + ", got " + describe(*g));
    }
  }
  for (const Answer& g : got.entries())
    if (!seen.count(g.key)) out.push_back(g.key + ": not in the expected file, got " + describe(g));
  return out;
}

}  // namespace hinfcon::reports
