#pragma once
// Reading human-written TOML files (scenarios, linear systems) with every problem reported as one
// ConfigError "<source>:<line>: <field>: <what>".
#include <toml++/toml.h>

#include <Eigen/Dense>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hinfcon {

// "a table", "an array", "a string", … for messages.
const char* toml_type_name(const toml::node& n);
// The line of n in its file (0 when toml++ does not know it).
int toml_line(const toml::node& n);

// Turns a problem into the one-line ConfigError "<source>:<line>: <field>: <what>".
class TomlReader {
 public:
  // Whether a TOML syntax error names its column after toml++'s description.
  enum class SyntaxColumn { kShown, kOmitted };

  explicit TomlReader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void fail(int line, const std::string& field, const std::string& what) const;

  // Parses `text`; a syntax error fails with the field "TOML syntax".
  toml::table parse(const std::string& text, SyntaxColumn column = SyntaxColumn::kShown) const;

  // A finite number (integer or floating point).
  double number(const toml::node& n, const std::string& field) const;
  const toml::array& array(const toml::node& n, const std::string& field) const;
  // An array of exactly `size` numbers.
  std::vector<double> numbers(const toml::node& n, const std::string& field, size_t size) const;
  // A gain: a positive scalar s meaning s I, or a size×size symmetric positive definite matrix.
  Eigen::MatrixXd gain(const toml::node& n, const std::string& field, int size) const;
  // An array of rows of finite numbers, all rows of one length; an entry's field is
  // "<field>(i,j)".
  Eigen::MatrixXd matrix(const toml::node& n, const std::string& field) const;

 private:
  std::string source_;
};

// A TOML table with its dotted name; reads its keys with the right file position in every error.
class TomlTable {
 public:
  TomlTable(const TomlReader& r, const toml::table& t, std::string path)
      : r_(r), t_(t), path_(std::move(path)) {}

  std::string field(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  int line() const { return toml_line(t_); }
  int line(const char* key) const {
    const toml::node* n = t_.get(key);
    return n ? toml_line(*n) : line();
  }
  const toml::node* find(const char* key) const { return t_.get(key); }
  [[noreturn]] void fail(const char* key, const std::string& what) const {
    r_.fail(line(key), field(key), what);
  }
  [[noreturn]] void fail_table(const std::string& what) const {
    r_.fail(line(), path_.empty() ? "(top level)" : path_, what);
  }

  // Refuses any key not in `allowed`, reporting the first one in the file.
  void allow(std::initializer_list<const char*> allowed) const;

  const toml::node& need(const char* key) const;

  double number(const char* key) const { return r_.number(need(key), field(key)); }
  double positive(const char* key) const;
  // Optional values leave `out` at its default when the key is absent.
  void number(const char* key, double& out) const {
    if (find(key)) out = number(key);
  }
  void positive(const char* key, double& out) const {
    if (find(key)) out = positive(key);
  }
  std::vector<double> numbers(const char* key, size_t size) const {
    return r_.numbers(need(key), field(key), size);
  }
  // `size` numbers, each positive; `what` names them in the message ("slopes must be positive").
  std::vector<double> positives(const char* key, size_t size, const std::string& what) const;
  Eigen::VectorXd vector(const char* key, size_t size) const;
  Eigen::MatrixXd gain(const char* key, int size) const {
    return r_.gain(need(key), field(key), size);
  }
  std::string string(const char* key) const;
  bool boolean(const char* key) const;
  long integer(const char* key) const;
  TomlTable table(const char* key) const;
  std::optional<TomlTable> optional_table(const char* key) const;
  const TomlReader& reader() const { return r_; }

 private:
  const TomlReader& r_;
  const toml::table& t_;
  std::string path_;
};

}  // namespace hinfcon
