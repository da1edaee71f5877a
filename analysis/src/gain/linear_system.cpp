#include "hinfcon/analysis/gain/linear_system.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "hinfcon/common/error.h"
#include "hinfcon/common/toml_reader.h"

namespace hinfcon::gain {
namespace {

constexpr const char* kKnownFields = "A, B, C, D, P";
// P is accepted as symmetric when |P − Pᵀ| ≤ this times max |P| (round-off of a computed P).
constexpr double kSymmetryTol = 1e-12;

// "rows x cols", for messages.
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
  const TomlReader reader(source);
  const toml::table table = reader.parse(text, TomlReader::SyntaxColumn::kOmitted);
  for (const auto& [key, node] : table) {
    const std::string_view k = key.str();
    if (k != "A" && k != "B" && k != "C" && k != "D" && k != "P")
      reader.fail(toml_line(node), std::string(k),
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
    reader.fail(node ? toml_line(*node) : 0, field, message);
  });
  if (s.has_storage()) {
    const std::string why = asymmetry(s.P);
    if (!why.empty())
      reader.fail(toml_line(*table.get("P")), "P", "expected a symmetric matrix, got " + why);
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
