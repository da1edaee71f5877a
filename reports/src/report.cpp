#include "hinfcon/reports/report.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"

namespace hinfcon::reports {

namespace {

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("report: cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Markdown table cells: no newline, '|' escaped.
std::string md_cell(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|')
      o += "\\|";
    else if (c == '\n')
      o += ' ';
    else
      o += c;
  }
  return o;
}

const char* const kKindsLegend =
    "Kinds: a paper claim is what a theorem or equation of the paper states, tested on runs; an "
    "assumption is a hypothesis of a theorem checked on a scenario's design (a failure is a "
    "design finding, not a failure of the paper); an implementation check holds by construction "
    "(an identity, completed squares) and can fail only through a bug in hinfcon.";

std::string verdict_class(Verdict v) {
  switch (v) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kFails:
      return "fails";
    case Verdict::kNotApplicable:
      return "na";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "na";
}

const char* kStyle = R"css(
body { font-family: Helvetica, Arial, sans-serif; max-width: 1100px; margin: 2em auto;
       padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.6em; vertical-align: top; text-align: left; }
th { background: #eee; }
td.holds { background: #d9f2d9; font-weight: bold; }
td.fails { background: #f7d4d4; font-weight: bold; }
td.na { background: #eeeeee; font-weight: bold; }
td.inconclusive { background: #f7ecc9; font-weight: bold; }
code, pre { font-family: Menlo, Consolas, monospace; font-size: 0.9em; background: #f4f4f4; }
pre { padding: 0.5em; overflow-x: auto; }
figure { margin: 1em 0; } figcaption { font-size: 0.92em; color: #444; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
.small { font-size: 0.85em; color: #555; }
)css";

void render_figures(const Report& r, const std::string& dir) {
  std::vector<std::pair<std::string, const Figure*>> jobs;
  std::set<std::string> names;
  for (const Section& s : r.sections)
    for (const Figure& f : s.figures) {
      if (!names.insert(f.name).second)
        throw ConfigError("report: figure name \"" + f.name + "\" used twice");
      for (const char* ext : {".svg", ".png"})
        jobs.emplace_back(dir + "/figures/" + f.name + ext, &f);
    }
  ensure_directory(dir + "/figures");
  std::mutex mutex;
  std::size_t next = 0;
  std::exception_ptr error;
  auto worker = [&]() {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= jobs.size() || error) return;
        k = next++;
      }
      try {
        const auto& [path, f] = jobs[k];
        figure::render(path, figure::terminal_for(path, f->width, f->height), f->script);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const unsigned n = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < n; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

std::string markdown(const Report& r) {
  std::ostringstream os;
  os << "# " << r.title << "\n\n";
  for (const std::string& l : r.preamble) os << l << "  \n";
  os << "\n## Claims\n\n";
  os << counts_text(count_claims(r)) << "\n\n" << kKindsLegend << "\n\n";
  os << "| claim | kind | paper | experiment | measured | verdict |\n|---|---|---|---|---|---|\n";
  for (const Section& s : r.sections)
    for (const Claim& c : s.claims)
      os << "| " << md_cell(c.claim) << " | " << kind_text(c.kind) << " | "
         << md_cell(c.reference) << " | [" << c.experiment << "](#" << c.experiment << ") | "
         << md_cell(c.measured) << " | **" << verdict_label(c.verdict, c.kind)
         << "**: " << md_cell(c.reason) << " |\n";
  for (const Section& s : r.sections) {
    os << "\n<a id=\"" << s.name << "\"></a>\n\n## " << s.title << " (`" << s.name << "`)\n\n";
    os << s.summary << "\n\n";
    for (const Figure& f : s.figures)
      os << "![" << md_cell(f.caption) << "](figures/" << f.name << ".png)\n\n*" << f.caption
         << "*\n\n";
    if (!s.table.empty()) {
      for (std::size_t i = 0; i < s.table.size(); ++i) {
        os << "|";
        for (const std::string& c : s.table[i]) os << " " << md_cell(c) << " |";
        os << "\n";
        if (i == 0) {
          os << "|";
          for (std::size_t k = 0; k < s.table[0].size(); ++k) os << "---|";
          os << "\n";
        }
      }
      os << "\n";
    }
    os << "Regenerate: `" << s.command << "`  \n";
    os << "Scenarios:";
    for (const ScenarioRef& sc : s.scenarios)
      os << (&sc == &s.scenarios.front() ? " " : "; ") << sc.label << " (" << sc.name << ") `"
         << sc.hash << "`";
    os << "  \nElapsed: " << seconds(s.elapsed_s) << "\n";
  }
  return os.str();
}

std::string html(const Report& r, const std::string& dir) {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
     << html_escaped(r.title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
  os << "<h1>" << html_escaped(r.title) << "</h1>\n<p class=\"small\">";
  for (const std::string& l : r.preamble) os << html_escaped(l) << "<br>\n";
  os << "</p>\n<h2 id=\"claims\">Claims</h2>\n<p>" << html_escaped(counts_text(count_claims(r)))
     << "</p>\n<p class=\"small\">" << html_escaped(kKindsLegend) << "</p>\n"
     << "<table>\n<tr><th>claim</th><th>kind</th><th>paper</th>"
        "<th>experiment</th><th>measured</th><th>verdict</th></tr>\n";
  for (const Section& s : r.sections)
    for (const Claim& c : s.claims)
      os << "<tr><td>" << html_escaped(c.claim) << "</td><td>" << kind_text(c.kind)
         << "</td><td>" << html_escaped(c.reference)
         << "</td><td><a href=\"#" << html_escaped(c.experiment) << "\">"
         << html_escaped(c.experiment) << "</a></td><td>" << html_escaped(c.measured)
         << "</td><td class=\"" << verdict_class(c.verdict) << "\">"
         << html_escaped(verdict_label(c.verdict, c.kind)) << "<br><span class=\"small\">"
         << html_escaped(c.reason) << "</span></td></tr>\n";
  os << "</table>\n";
  int k = 0;
  for (const Section& s : r.sections) {
    os << "<h2 id=\"" << html_escaped(s.name) << "\">" << html_escaped(s.title) << " (<code>"
       << html_escaped(s.name) << "</code>)</h2>\n<p>" << html_escaped(s.summary) << "</p>\n";
    for (const Figure& f : s.figures) {
      const std::string svg = read_file(dir + "/figures/" + f.name + ".svg");
      os << "<figure data-figure=\"figures/" << html_escaped(f.name) << ".svg\">\n"
         << inline_svg(svg, "f" + std::to_string(++k) + "-") << "\n<figcaption>"
         << html_escaped(f.caption) << "</figcaption>\n</figure>\n";
    }
    if (!s.table.empty()) {
      os << "<table>\n";
      for (std::size_t i = 0; i < s.table.size(); ++i) {
        os << "<tr>";
        for (const std::string& c : s.table[i])
          os << (i == 0 ? "<th>" : "<td>") << html_escaped(c) << (i == 0 ? "</th>" : "</td>");
        os << "</tr>\n";
      }
      os << "</table>\n";
    }
    os << "<p>Regenerate:</p>\n<pre>" << html_escaped(s.command) << "</pre>\n<p>Scenarios: ";
    for (const ScenarioRef& sc : s.scenarios)
      os << (&sc == &s.scenarios.front() ? "" : "; ") << html_escaped(sc.label) << " ("
         << html_escaped(sc.name) << ") <code>" << html_escaped(sc.hash) << "</code>";
    os << "<br><span class=\"small\">elapsed " << seconds(s.elapsed_s) << "</span></p>\n";
  }
  os << "</body>\n</html>\n";
  return os.str();
}

}  // namespace

std::string verdict_text(Verdict v) {
  switch (v) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kFails:
      return "fails";
    case Verdict::kNotApplicable:
      return "not applicable";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "not applicable";
}

std::string kind_text(ClaimKind k) {
  switch (k) {
    case ClaimKind::kPaper:
      return "paper claim";
    case ClaimKind::kAssumption:
      return "assumption";
    case ClaimKind::kImplementation:
      return "implementation check";
  }
  return "paper claim";
}

std::string verdict_label(Verdict v, ClaimKind k) {
  if (v == Verdict::kFails && k == ClaimKind::kAssumption) return "fails (design finding)";
  return verdict_text(v);
}

int ClaimCounts::total(ClaimKind k) const {
  int n = 0;
  for (int v = 0; v < 4; ++v) n += count[static_cast<int>(k)][v];
  return n;
}

int ClaimCounts::total() const {
  return total(ClaimKind::kPaper) + total(ClaimKind::kAssumption) +
         total(ClaimKind::kImplementation);
}

ClaimCounts count_claims(const Report& r) {
  ClaimCounts c;
  for (const Section& s : r.sections)
    for (const Claim& cl : s.claims) ++c.count[static_cast<int>(cl.kind)][static_cast<int>(cl.verdict)];
  return c;
}

std::string counts_text(const ClaimCounts& c) {
  std::string out;
  const struct {
    ClaimKind kind;
    const char* plural;
  } kinds[] = {{ClaimKind::kPaper, "paper claims"},
               {ClaimKind::kAssumption, "assumptions"},
               {ClaimKind::kImplementation, "implementation checks"}};
  const struct {
    Verdict v;
    const char* one;
    const char* many;
  } verdicts[] = {{Verdict::kHolds, "holds", "hold"},
                  {Verdict::kFails, "fails", "fail"},
                  {Verdict::kInconclusive, "inconclusive", "inconclusive"},
                  {Verdict::kNotApplicable, "not applicable", "not applicable"}};
  for (const auto& k : kinds) {
    const int n = c.total(k.kind);
    if (n == 0) continue;
    std::string parts;
    for (const auto& v : verdicts) {
      const int m = c.of(k.kind, v.v);
      if (m == 0) continue;
      parts += (parts.empty() ? "" : ", ") + std::to_string(m) + " " + (m == 1 ? v.one : v.many);
      if (v.v == Verdict::kFails && k.kind == ClaimKind::kAssumption) parts += ": design findings";
    }
    out += (out.empty() ? "" : "; ") + std::string(k.plural) + ": " + std::to_string(n) + " (" +
           parts + ")";
  }
  return out.empty() ? "no claims" : out;
}

std::string html_escaped(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string inline_svg(const std::string& svg, const std::string& prefix) {
  const auto start = svg.find("<svg");
  if (start == std::string::npos) throw ConfigError("inline svg: no <svg> element");
  std::string s = svg.substr(start);  // drops the XML prolog and any DOCTYPE before <svg>
  static const std::regex xmlns(R"re(\s+xmlns(:\w+)?\s*=\s*("[^"]*"|'[^']*'))re");
  s = std::regex_replace(s, xmlns, "");
  static const std::regex id(R"re(\bid\s*=\s*(["'])([^"']+)\1)re");
  s = std::regex_replace(s, id, "id=$1" + prefix + "$2$1");
  static const std::regex href(R"re(\b((?:xlink:)?href)\s*=\s*(["'])#([^"']+)\2)re");
  s = std::regex_replace(s, href, "$1=$2#" + prefix + "$3$2");
  static const std::regex url(R"re(url\(\s*#([^)\s]+)\s*\))re");
  s = std::regex_replace(s, url, "url(#" + prefix + "$1)");
  return s;
}

void write_report_files(const Report& r, const std::string& dir) {
  render_figures(r, dir);
  write_file_atomic(dir + "/index.md", markdown(r));
  write_file_atomic(dir + "/index.html", html(r, dir));
}

}  // namespace hinfcon::reports
