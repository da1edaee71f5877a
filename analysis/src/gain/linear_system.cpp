#include "hinfcon/analysis/gain/linear_system.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "hinfcon/common/error.h"

namespace hinfcon::gain {
namespace {

constexpr const char* kKnownFields = "A, B, C, D, P";
// P is accepted as symmetric when |P − Pᵀ| ≤ this times max |P| (round-off of a computed P).
constexpr double kSymmetryTol = 1e-12;

// The shortest decimal text that reads back as x, so messages show the numbers as written.
std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

// Calls fail(field, message) for the first shape problem of s (sizes only, not values).
template <class Fail>
void check_shapes(const LinearSystem& s, Fail&& fail) {
  const Eigen::Index n = s.A.rows();
  if (n == 0 || s.A.cols() != n)
    fail("A", "expected a square matrix with at least one row, got " + shape(n, s.A.cols()));
  if (s.B.rows() != n || s.B.cols() == 0)
    fail("B", "expected " + std::to_string(n) +
                  " rows (the states of A) and at least one column, "
                  "got " +
                  shape(s.B.rows(), s.B.cols()));
  if (s.C.cols() != n || s.C.rows() == 0)
    fail("C", "expected " + std::to_string(n) +
                  " columns (the states of A) and at least one row, "
                  "got " +
                  shape(s.C.rows(), s.C.cols()));
  if (s.D.rows() != s.C.rows() || s.D.cols() != s.B.cols())
    fail("D", "expected " + shape(s.C.rows(), s.B.cols()) + " (outputs of C x inputs of B), got " +
                  shape(s.D.rows(), s.D.cols()));
  if (s.has_storage() && (s.P.rows() != n || s.P.cols() != n))
    fail("P",
         "expected " + shape(n, n) + " (the states of A), got " + shape(s.P.rows(), s.P.cols()));
}

// "P(i,j) = a but P(j,i) = b" for the most asymmetric pair, or "" when P is symmetric.
std::string asymmetry(const Eigen::MatrixXd& P) {
  const double scale = P.cwiseAbs().maxCoeff();
  Eigen::Index wi = 0, wj = 0;
  const double worst = (P - P.transpose()).cwiseAbs().maxCoeff(&wi, &wj);
  if (worst <= kSymmetryTol * scale) return "";
  return "P(" + std::to_string(wi + 1) + "," + std::to_string(wj + 1) + ") = " + format_number(P(wi, wj)) +
         " but P(" + std::to_string(wj + 1) + "," + std::to_string(wi + 1) +
         ") = " + format_number(P(wj, wi));
}

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(int line, const std::string& field, const std::string& what) const {
    throw ConfigError(source_ + ":" + std::to_string(std::max(line, 1)) + ": " + field + ": " +
                      what);
  }

  // An array of rows of finite numbers, all rows of one length.
  Eigen::MatrixXd matrix(const toml::node& n, const std::string& field) const {
    const auto* rows = n.as_array();
    if (!rows || rows->empty() || !(*rows)[0].is_array())
      fail(line_of(n), field, "expected a matrix as an array of rows, e.g. [[1, 0], [0, 1]]");
    const std::size_t cols = (*rows)[0].as_array()->size();
    if (cols == 0) fail(line_of(n), field, "expected at least one column, got an empty row");
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows->size()), static_cast<Eigen::Index>(cols));
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const toml::node& r = (*rows)[i];
      const auto* row = r.as_array();
      const std::string where = "row " + std::to_string(i + 1);
      if (!row) fail(line_of(r), field, where + ": expected an array of numbers");
      if (row->size() != cols)
        fail(line_of(r), field,
             where + ": expected " + std::to_string(cols) + " entries (as row 1), got " +
                 std::to_string(row->size()));
      for (std::size_t j = 0; j < cols; ++j) {
        const toml::node& e = (*row)[j];
        const std::string at =
            field + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ")";
        double x;
        if (const auto* k = e.as_integer())
          x = static_cast<double>(k->get());
        else if (const auto* f = e.as_floating_point())
          x = f->get();
        else
          fail(line_of(e), at, "expected a number");
        if (!std::isfinite(x)) fail(line_of(e), at, "expected a finite number, got " + format_number(x));
        m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = x;
      }
    }
    return m;
  }

 private:
  std::string source_;
};

}  // namespace

void LinearSystem::validate(const std::string& what) const {
  const auto fail = [&](const std::string& field, const std::string& message) {
    throw ConfigError(what + ": " + field + ": " + message);
  };
  check_shapes(*this, fail);
  for (const auto& [name, m] : {std::pair<const char*, const Eigen::MatrixXd*>{"A", &A},
                                {"B", &B},
                                {"C", &C},
                                {"D", &D},
                                {"P", &P}})
    if (!m->allFinite()) fail(name, "expected finite entries");
  if (has_storage()) {
    const std::string why = asymmetry(P);
    if (!why.empty()) fail("P", "expected a symmetric matrix, got " + why);
  }
}

LinearSystem parse_linear_system(const std::string& text, const std::string& source) {
  const Reader reader(source);
  toml::table table;
  try {
    table = toml::parse(std::string_view(text), std::string_view(source));
  } catch (const toml::parse_error& e) {
    reader.fail(static_cast<int>(e.source().begin.line), "TOML syntax",
                std::string(e.description()));
  }
  for (const auto& [key, node] : table) {
    const std::string_view k = key.str();
    if (k != "A" && k != "B" && k != "C" && k != "D" && k != "P")
      reader.fail(line_of(node), std::string(k),
                  std::string("unknown field (known: ") + kKnownFields + ")");
  }
  LinearSystem s;
  for (const char* field : {"A", "B", "C"})
    if (!table.contains(field))
      throw ConfigError(source + ": " + field + ": missing (a system needs A, B and C)");
  s.A = reader.matrix(*table.get("A"), "A");
  s.B = reader.matrix(*table.get("B"), "B");
  s.C = reader.matrix(*table.get("C"), "C");
  s.D = table.contains("D") ? reader.matrix(*table.get("D"), "D")
                            : Eigen::MatrixXd::Zero(s.C.rows(), s.B.cols());
  if (table.contains("P")) s.P = reader.matrix(*table.get("P"), "P");
  check_shapes(s, [&](const std::string& field, const std::string& message) {
    const toml::node* node = table.get(field);
    reader.fail(node ? line_of(*node) : 0, field, message);
  });
  if (s.has_storage()) {
    const std::string why = asymmetry(s.P);
    if (!why.empty())
      reader.fail(line_of(*table.get("P")), "P", "expected a symmetric matrix, got " + why);
  }
  return s;
}

LinearSystem read_linear_system(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the linear-system file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_linear_system(text.str(), path);
}

}  // namespace hinfcon::gain
