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

// What kind of check a claim is (issue 16). A reader takes only paper claims as findings about
// the paper:
//   kPaper           what a theorem or an equation of the paper states, tested on runs;
//   kAssumption      a hypothesis of a theorem checked on a scenario's design (a failure is a
//                    design finding about the scenario, not a failure of the paper);
//   kImplementation  an identity or inequality that holds by construction (completing squares,
//                    an exact identity, a property of the implemented formula): it can fail only
//                    through a bug, so it is evidence about hinfcon, not about the paper.
enum class ClaimKind { kPaper, kAssumption, kImplementation };
// "paper claim", "assumption", "implementation check".
std::string kind_text(ClaimKind k);
// The verdict as the claims table shows it: a failed assumption reads "fails (design finding)".
std::string verdict_label(Verdict v, ClaimKind k);

// One row of the claims table. The verdict is computed from data by a rule in claims.h; `reason`
// says which rule decided it (and, for "not applicable", why the claim could not be tested).
struct Claim {
  std::string claim;       // what the paper says, in words
  std::string reference;   // "Theorem 2, (79)"
  std::string experiment;  // registry name of the experiment that measured it
  std::string measured;    // the measured figure, e.g. "slope -1.02 ± 0.03"
  Verdict verdict = Verdict::kNotApplicable;
  std::string reason;
  ClaimKind kind = ClaimKind::kPaper;
};

// Verdicts counted per kind, for the report's header and the command's last line.
struct ClaimCounts {
  int count[3][4] = {};  // [kind][verdict]
  int total(ClaimKind k) const;
  int total() const;
  int of(ClaimKind k, Verdict v) const { return count[static_cast<int>(k)][static_cast<int>(v)]; }
};
struct Report;
ClaimCounts count_claims(const Report& r);
// "paper claims: 21 (15 hold, 3 fail, 3 inconclusive); assumptions: 6 (4 hold, 2 fail: design
// findings); implementation checks: 12 (12 hold)" — zero counts left out.
std::string counts_text(const ClaimCounts& c);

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
