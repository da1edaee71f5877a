#include "hinfcon/common/toml_reader.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon {

const char* toml_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

int toml_line(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

void TomlReader::fail(int line, const std::string& field, const std::string& what) const {
  throw ConfigError(source_ + ":" + std::to_string(std::max(line, 1)) + ": " + field + ": " + what);
}

toml::table TomlReader::parse(const std::string& text, SyntaxColumn column) const {
  try {
    return toml::parse(text, source_);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    if (column == SyntaxColumn::kShown)
      what += " (column " + std::to_string(e.source().begin.column) + ")";
    fail(static_cast<int>(e.source().begin.line), "TOML syntax", what);
  }
}

double TomlReader::number(const toml::node& n, const std::string& field) const {
  double x;
  if (const auto* i = n.as_integer())
    x = static_cast<double>(i->get());
  else if (const auto* f = n.as_floating_point())
    x = f->get();
  else
    fail(toml_line(n), field, std::string("expected a number, got ") + toml_type_name(n));
  if (!std::isfinite(x)) fail(toml_line(n), field, "expected a finite number, got " + format_number(x));
  return x;
}

const toml::array& TomlReader::array(const toml::node& n, const std::string& field) const {
  const auto* a = n.as_array();
  if (!a) fail(toml_line(n), field, std::string("expected an array, got ") + toml_type_name(n));
  return *a;
}

std::vector<double> TomlReader::numbers(const toml::node& n, const std::string& field,
                                        size_t size) const {
  const toml::array& a = array(n, field);
  if (a.size() != size)
    fail(toml_line(n), field,
         "expected " + std::to_string(size) + " values, got " + std::to_string(a.size()));
  std::vector<double> v;
  for (const toml::node& e : a) v.push_back(number(e, field));
  return v;
}

Eigen::MatrixXd TomlReader::gain(const toml::node& n, const std::string& field, int size) const {
  if (n.is_number()) {
    const double s = number(n, field);
    if (!(s > 0.0)) fail(toml_line(n), field, "a scalar gain must be positive, got " + format_number(s));
    return s * Eigen::MatrixXd::Identity(size, size);
  }
  const std::string shape = std::to_string(size) + "x" + std::to_string(size);
  if (!n.is_array())
    fail(toml_line(n), field,
         "expected a positive number (times the identity) or a " + shape + " matrix, got " +
             toml_type_name(n));
  const toml::array& rows = *n.as_array();
  if (rows.size() != static_cast<size_t>(size))
    fail(toml_line(n), field,
         "expected a " + shape + " matrix, got " + std::to_string(rows.size()) + " rows");
  Eigen::MatrixXd A(size, size);
  for (int i = 0; i < size; ++i) {
    const toml::node& row = *rows.get(static_cast<size_t>(i));
    if (!row.is_array())
      fail(toml_line(row), field,
           "expected a " + shape + " matrix (an array of arrays), row " + std::to_string(i + 1) +
               " is " + toml_type_name(row));
    const std::vector<double> v = numbers(row, field, static_cast<size_t>(size));
    for (int j = 0; j < size; ++j) A(i, j) = v[static_cast<size_t>(j)];
  }
  for (int i = 0; i < size; ++i)
    for (int j = i + 1; j < size; ++j)
      if (A(i, j) != A(j, i))
        fail(toml_line(n), field,
             "matrix must be symmetric, got (" + std::to_string(i + 1) + "," +
                 std::to_string(j + 1) + ") = " + format_number(A(i, j)) + " but (" +
                 std::to_string(j + 1) + "," + std::to_string(i + 1) + ") = " + format_number(A(j, i)));
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues().minCoeff();
  if (!(lmin > 0.0))
    fail(toml_line(n), field,
         "matrix must be positive definite, got smallest eigenvalue " + format_approx(lmin));
  return A;
}

Eigen::MatrixXd TomlReader::matrix(const toml::node& n, const std::string& field) const {
  const auto* rows = n.as_array();
  if (!rows || rows->empty() || !(*rows)[0].is_array())
    fail(toml_line(n), field, "expected a matrix as an array of rows, e.g. [[1, 0], [0, 1]]");
  const std::size_t cols = (*rows)[0].as_array()->size();
  if (cols == 0) fail(toml_line(n), field, "expected at least one column, got an empty row");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows->size()), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const toml::node& r = (*rows)[i];
    const auto* row = r.as_array();
    const std::string where = "row " + std::to_string(i + 1);
    if (!row) fail(toml_line(r), field, where + ": expected an array of numbers");
    if (row->size() != cols)
      fail(toml_line(r), field,
           where + ": expected " + std::to_string(cols) + " entries (as row 1), got " +
               std::to_string(row->size()));
    for (std::size_t j = 0; j < cols; ++j) {
      const toml::node& e = (*row)[j];
      const std::string at = field + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ")";
      if (!e.is_integer() && !e.is_floating_point()) fail(toml_line(e), at, "expected a number");
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = number(e, at);
    }
  }
  return m;
}

void TomlTable::allow(std::initializer_list<const char*> allowed) const {
  const toml::node* first = nullptr;
  std::string first_key;
  for (auto&& [k, v] : t_) {
    const std::string_view key = k.str();
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [key](const char* a) { return key == a; });
    if (!known && (!first || toml_line(v) < toml_line(*first))) {
      first = &v;
      first_key = std::string(key);
    }
  }
  if (!first) return;
  std::string list;
  for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  r_.fail(toml_line(*first), field(first_key), "unknown key (allowed here: " + list + ")");
}

const toml::node& TomlTable::need(const char* key) const {
  const toml::node* n = t_.get(key);
  if (!n) r_.fail(line(), field(key), "missing required value");
  return *n;
}

double TomlTable::positive(const char* key) const {
  const double x = number(key);
  if (!(x > 0.0)) fail(key, "must be positive, got " + format_number(x));
  return x;
}

std::vector<double> TomlTable::positives(const char* key, size_t size,
                                         const std::string& what) const {
  const std::vector<double> v = numbers(key, size);
  for (size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > 0.0))
      fail(key, what + " must be positive, got " + format_number(v[i]) + " (entry " +
                    std::to_string(i + 1) + ")");
  return v;
}

Eigen::VectorXd TomlTable::vector(const char* key, size_t size) const {
  const std::vector<double> v = numbers(key, size);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::string TomlTable::string(const char* key) const {
  const toml::node& n = need(key);
  if (const auto* s = n.as_string()) return s->get();
  fail(key, std::string("expected a string, got ") + toml_type_name(n));
}

bool TomlTable::boolean(const char* key) const {
  const toml::node& n = need(key);
  if (const auto* b = n.as_boolean()) return b->get();
  fail(key, std::string("expected true or false, got ") + toml_type_name(n));
}

long TomlTable::integer(const char* key) const {
  const toml::node& n = need(key);
  if (const auto* i = n.as_integer()) return static_cast<long>(i->get());
  fail(key, std::string("expected an integer, got ") + toml_type_name(n));
}

TomlTable TomlTable::table(const char* key) const {
  const toml::node* n = t_.get(key);
  if (!n) r_.fail(line(), field(key), "missing required table [" + field(key) + "]");
  if (!n->is_table()) fail(key, std::string("expected a table, got ") + toml_type_name(*n));
  return TomlTable(r_, *n->as_table(), field(key));
}

std::optional<TomlTable> TomlTable::optional_table(const char* key) const {
  if (!find(key)) return std::nullopt;
  return table(key);
}

}  // namespace hinfcon
