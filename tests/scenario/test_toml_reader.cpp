#define BOOST_TEST_MODULE toml_reader
// The TOML reader shared by scenario files and linear-system files (common/toml_reader.h): every
// problem is one ConfigError "<source>:<line>: <field>: <what>".
#include <boost/test/unit_test.hpp>
#include <string>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/toml_reader.h"

using hinfcon::TomlReader;
using hinfcon::TomlTable;
using hinfcon::test::config_error;
using hinfcon::test::matrices_near;

namespace {

const std::string kText = R"(# line 1
[a]
x = 2
v = [1, 2.5]
K = [[2.0, 1.0], [1.0, 2.0]]
bad = [[1.0, 2.0], [3.0, 1.0]]
M = [[1, 2], [3, "x"]]
s = "text"
zeta = 1
alpha = 0
)";

}  // namespace

BOOST_AUTO_TEST_CASE(reads_values_and_names_file_line_and_field) {
  const TomlReader r("f.toml");
  const toml::table root = r.parse(kText);
  const TomlTable top(r, root, "");
  const TomlTable a = top.table("a");
  BOOST_TEST(a.number("x") == 2.0);
  BOOST_TEST(a.numbers("v", 2) == (std::vector<double>{1.0, 2.5}));
  BOOST_TEST(a.string("s") == "text");
  Eigen::Matrix2d K;
  K << 2.0, 1.0, 1.0, 2.0;
  BOOST_TEST(matrices_near(a.gain("K", 2), K, 0.0));
  BOOST_TEST(matrices_near(a.gain("x", 2), Eigen::Matrix2d(2.0 * Eigen::Matrix2d::Identity()), 0.0));
  BOOST_TEST(config_error([&] { a.number("s"); }) ==
             "f.toml:8: a.s: expected a number, got a string");
  BOOST_TEST(config_error([&] { a.numbers("v", 3); }) == "f.toml:4: a.v: expected 3 values, got 2");
  BOOST_TEST(config_error([&] { a.number("missing"); }) == "f.toml:2: a.missing: missing required value");
  BOOST_TEST(config_error([&] { top.table("b"); }) == "f.toml:1: b: missing required table [b]");
  BOOST_TEST(config_error([&] { a.gain("bad", 2); }) ==
             "f.toml:6: a.bad: matrix must be symmetric, got (1,2) = 2 but (2,1) = 3");
  BOOST_TEST(config_error([&] { a.positive("alpha"); }) == "f.toml:10: a.alpha: must be positive, got 0");
}

BOOST_AUTO_TEST_CASE(allow_names_the_first_unknown_key_in_the_file) {
  const TomlReader r("f.toml");
  const toml::table root = r.parse(kText);
  const TomlTable a = TomlTable(r, root, "").table("a");
  // Unknown here: bad (line 6), zeta (9) and alpha (10); alpha sorts first, bad is first in the file.
  BOOST_TEST(config_error([&] { a.allow({"x", "v", "K", "M", "s"}); }) ==
             "f.toml:6: a.bad: unknown key (allowed here: x, v, K, M, s)");
}

BOOST_AUTO_TEST_CASE(matrix_entries_are_named_by_row_and_column) {
  const TomlReader r("sys.toml");
  const toml::table root = r.parse(kText);
  const toml::node& M = *root["a"].as_table()->get("M");
  BOOST_TEST(config_error([&] { r.matrix(M, "M"); }) == "sys.toml:7: M(2,2): expected a number");
}

BOOST_AUTO_TEST_CASE(syntax_errors_name_the_line_and_optionally_the_column) {
  const TomlReader r("f.toml");
  const std::string with = config_error([&] { r.parse("x = 1\ny = = 2\n"); });
  const std::string without =
      config_error([&] { r.parse("x = 1\ny = = 2\n", TomlReader::SyntaxColumn::kOmitted); });
  BOOST_TEST(with.rfind("f.toml:2: TOML syntax: ", 0) == 0, with);
  BOOST_TEST(with.find("(column ") != std::string::npos, with);
  BOOST_TEST(without.rfind("f.toml:2: TOML syntax: ", 0) == 0, without);
  BOOST_TEST(without.find("(column ") == std::string::npos, without);
}
