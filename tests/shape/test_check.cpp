// The shape rules of issue 14 on the sources (shape_rules.h), and the checker on small fixtures.
// Findings in the files of tests/shape/allowlist.txt are reported but do not fail; an allowlist
// entry without findings fails, so the list only shrinks.
#define BOOST_TEST_MODULE shape_check
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <iostream>
#include <set>
#include <string>

#include "shape/shape_rules.h"

namespace shape = hinfcon::shape;

namespace {

// A function `name` whose body spans `lines` lines, from "{" to "}".
std::string function_of(const std::string& name, int lines) {
  std::string s = "int " + name + "(int x) {\n";
  for (int i = 0; i < lines - 2; ++i) s += "  x += 1;\n";
  return s + "  return x; }\n";
}

std::vector<int> lengths(const std::string& text) {
  std::vector<int> v;
  for (const shape::FunctionSpan& f : shape::function_spans(text)) v.push_back(f.lines());
  return v;
}

}  // namespace

BOOST_AUTO_TEST_CASE(an_81_line_function_is_flagged_an_80_line_one_is_not) {
  const auto spans = shape::function_spans(function_of("f", 81) + function_of("g", 80));
  BOOST_TEST_REQUIRE(spans.size() == 2u);
  BOOST_TEST(spans[0].name == "f");
  BOOST_TEST(spans[0].first_line == 1);
  BOOST_TEST(spans[0].lines() == 81);
  BOOST_TEST(spans[0].lines() > shape::kMaxFunctionLines);
  BOOST_TEST(spans[1].name == "g");
  BOOST_TEST(spans[1].lines() == 80);
  BOOST_TEST(!(spans[1].lines() > shape::kMaxFunctionLines));
}

BOOST_AUTO_TEST_CASE(a_long_class_with_short_methods_is_not_a_function) {
  std::string text = "class Long : public Base<int> {\n public:\n";
  for (int i = 0; i < 60; ++i)
    text += "  int get" + std::to_string(i) + "() const { return " + std::to_string(i) + "; }\n";
  text += "  Long() : a_{1}, b_(2) {\n    a_ += b_;\n  }\n  int a_, b_;\n};\n";
  const std::vector<int> v = lengths(text);
  BOOST_TEST(v.size() == 61u);
  BOOST_TEST(*std::max_element(v.begin(), v.end()) == 3);
}

BOOST_AUTO_TEST_CASE(namespaces_enums_and_initialisers_are_not_functions) {
  std::string text = "namespace hinfcon::detail {\nnamespace {\n";
  for (int i = 0; i < 90; ++i) text += "const int k" + std::to_string(i) + " = " + std::to_string(i) + ";\n";
  text += "enum class Kind : int { kA, kB };\n";
  text += "const Entry kTable[] = {\n  {\"a\", f(1)},\n  {\"b\", g(2)},\n};\n";
  text += "struct S final {\n  std::vector<int> v{1, 2};\n};\n";
  text += "}  // namespace\n}  // namespace hinfcon::detail\n";
  BOOST_TEST(shape::function_spans(text).empty());
}

BOOST_AUTO_TEST_CASE(lambdas_count_in_their_function_and_literals_are_ignored) {
  const std::string text =
      "auto f(int x) -> std::vector<int> {\n"
      "  const auto g = [&](int y) {\n"
      "    return y + 1;  // }\n"
      "  };\n"
      "  const char* s = \"} {\";\n"
      "  const char c = '}';\n"
      "  const char* r = R\"x(})\" {)x\";\n"
      "  /* } */ return {g(x), 1'000};\n"
      "}\n"
      "#define BODY(x) { x }\n"
      "void h() noexcept(true) {\n"
      "}\n";
  const auto spans = shape::function_spans(text);
  BOOST_TEST_REQUIRE(spans.size() == 2u);
  BOOST_TEST(spans[0].name == "f");
  BOOST_TEST(spans[0].lines() == 9);
  BOOST_TEST(spans[1].name == "h");
  BOOST_TEST(spans[1].first_line == 11);
  BOOST_TEST(spans[1].lines() == 2);
}

BOOST_AUTO_TEST_CASE(glob_recurse_and_concrete_casts_are_found) {
  const std::string cmake =
      "# file(GLOB_RECURSE in a comment)\n"
      "file(GLOB X *.cpp)\n"
      "FILE( GLOB_RECURSE Y CONFIGURE_DEPENDS src/*.cpp)\n";
  BOOST_TEST(shape::glob_recurse_lines(cmake) == std::vector<int>{3});
  const std::string code =
      "const auto* a = dynamic_cast<const Planar2Arm*>(r);\n"
      "// dynamic_cast<const SerialChain*>(r)\n"
      "auto c = std::dynamic_pointer_cast<const TaskSpaceConstraint<LineSurface, 2, 1>>(k);\n"
      "const auto* d = dynamic_cast<const RobotModel*>(r);\n";
  BOOST_TEST(shape::concrete_cast_lines(code) == (std::vector<int>{1, 3}));
  BOOST_TEST(shape::line_count("a\nb\n") == 2);
  BOOST_TEST(shape::line_count("a\nb") == 2);
}

// The sources of this checkout. Every finding is printed; those outside the allowlist fail.
BOOST_AUTO_TEST_CASE(sources_keep_the_shape_rules) {
  const std::string root = HINFCON_SOURCE_DIR;
  const std::vector<std::string> allowed = shape::read_allowlist(root + "/tests/shape/allowlist.txt");
  const std::set<std::string> allow(allowed.begin(), allowed.end());
  std::set<std::string> with_findings;
  for (const shape::Finding& f : shape::check_source_tree(root)) {
    const std::string where = f.path + ":" + std::to_string(f.line) + ": " + f.what;
    with_findings.insert(f.path);
    if (allow.count(f.path))
      std::cout << "allowed (tests/shape/allowlist.txt): " << where << "\n";
    else
      BOOST_ERROR(where);
  }
  for (const std::string& path : allow)
    if (!with_findings.count(path))
      BOOST_ERROR(path + ": no findings any more: remove it from tests/shape/allowlist.txt");
}
