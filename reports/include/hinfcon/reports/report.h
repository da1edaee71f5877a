#pragma once
// The reproduction report: a claims table (claim, paper reference, experiment, measured figure,
// verdict) and one section per experiment with its figure, the command that regenerates it and
// the hashes of the scenarios it ran. Written as DIR/index.md (png figures) and DIR/index.html
// (one self-contained page: the svg figures inlined, inline CSS, no external URL).
#include <string>
#include <vector>

namespace hinfcon::reports {

// kInconclusive: the claim was tested but the data cannot decide it (a run stopped for a reason
// that is not a finding about the claim, an uncertified fold, a transient tail).
enum class Verdict { kHolds, kFails, kNotApplicable, kInconclusive };

// "holds", "fails", "not applicable", "inconclusive".
std::string verdict_text(Verdict v);

// One row of the claims table. The verdict is computed from data by a rule in claims.h; `reason`
// says which rule decided it (and, for "not applicable", why the claim could not be tested).
struct Claim {
  std::string claim;       // what the paper says, in words
  std::string reference;   // "Theorem 2, (79)"
  std::string experiment;  // registry name of the experiment that measured it
  std::string measured;    // the measured figure, e.g. "slope -1.02 ± 0.03"
  Verdict verdict = Verdict::kNotApplicable;
  std::string reason;
};

// A gnuplot figure: the plot commands with their inline data, without terminal and output.
struct Figure {
  std::string name;     // file stem, unique in the report: figures/<name>.svg and .png
  std::string caption;  // one or two sentences: what is plotted and what to look at
  std::string script;
  int width = 900, height = 520;  // pixels
};

// A scenario a section ran, by label ("K = 20 I") and content hash (Scenario::hash()).
struct ScenarioRef {
  std::string label, name, hash;
};

struct Section {
  std::string name;     // registry name (anchor)
  std::string title;
  std::string summary;  // what is run and how the verdict is decided (a paragraph)
  std::vector<Claim> claims;
  std::vector<Figure> figures;
  std::string command;  // the exact command that regenerates this section and its figures
  std::vector<ScenarioRef> scenarios;
  std::vector<std::vector<std::string>> table;  // optional data table; first row is the header
  double elapsed_s = 0.0;
};

struct Report {
  std::string title;
  std::vector<std::string> preamble;  // lines under the title: version, mode, command, timing
  std::vector<Section> sections;
};

// Renders every figure twice (figures/<name>.svg for the HTML, figures/<name>.png for the
// Markdown) and writes DIR/index.md and DIR/index.html. `dir` must exist; callers that need the
// whole report to appear at once write into a temporary directory and rename it (write_report_dir).
void write_report_files(const Report& r, const std::string& dir);

// Inline-able svg: the XML prolog, DOCTYPE and namespace declarations removed (HTML5 puts <svg>
// in the SVG namespace by itself) and every id, with the references to it, prefixed by `prefix`
// so that several gnuplot figures can share one page.
std::string inline_svg(const std::string& svg, const std::string& prefix);

// HTML text escaping (& < > ").
std::string html_escaped(const std::string& s);

}  // namespace hinfcon::reports
