// libFuzzer target: the constraint-expression parser (analysis/src/conditions, GiNaC), as
// `hinfcon check conditions --constraint TEXT` and a `--region` bound use it: the constraint of
// the planar two-link arm (x, y from its links), evaluated with J and J̇ once it compiles, and the
// same text read as an angle. Contract: a constraint or a ConfigError, nothing else.
// Differential check: wherever the parser (expression_parser.h, GiNaC's grammar with limits)
// accepts a text, GiNaC's own parser must accept it too and give the same expression.
#include <ginac/ginac.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "conditions/expression_parser.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/common/error.h"

namespace {

const GiNaC::symtab& symbols() {
  static const GiNaC::symtab table = [] {
    GiNaC::symtab t;
    const GiNaC::realsymbol q1("q1"), q2("q2");
    t["q1"] = t["theta1"] = q1;
    t["q2"] = t["theta2"] = q2;
    t["x"] = GiNaC::numeric(1.0) * GiNaC::cos(q1) + GiNaC::numeric(0.8) * GiNaC::cos(q1 + q2);
    t["y"] = GiNaC::numeric(1.0) * GiNaC::sin(q1) + GiNaC::numeric(0.8) * GiNaC::sin(q1 + q2);
    t["pi"] = t["Pi"] = GiNaC::Pi;
    return t;
  }();
  return table;
}

void same_as_ginac(const std::string& text) {
  GiNaC::ex ours;
  try {
    ours = hinfcon::conditions::detail::parse_expression(
        text, 0, symbols(), [](const std::string& why) { throw hinfcon::ConfigError(why); });
  } catch (const hinfcon::ConfigError&) {
    return;
  }
  try {
    GiNaC::parser p(symbols(), true);
    const GiNaC::ex theirs = p(text);
    if (ours.is_equal(theirs)) return;
    std::fprintf(stderr, "parsers differ on '%s'\n", text.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "GiNaC's parser refuses '%s': %s\n", text.c_str(), e.what());
  }
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using hinfcon::conditions::ExpressionConstraint;
  try {
    const ExpressionConstraint c(text, 2, {1.0, 0.8});
    hinfcon::Vec q(2), qd(2);
    q << 0.3, -0.7;
    qd << 0.1, 0.2;
    hinfcon::ConstraintEval e;
    c.evaluate(q, qd, e);
  } catch (const hinfcon::ConfigError&) {
  }
  try {
    (void)hinfcon::conditions::parse_angle(text, "fuzz");
  } catch (const hinfcon::ConfigError&) {
  }
  if (text.find('\0') == std::string::npos) same_as_ginac(text);
  return 0;
}
