#include "shape/shape_rules.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace hinfcon::shape {
namespace {

namespace fs = std::filesystem;

bool is_ident(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// A ' inside a number (C++14 digit separator, 1'000) rather than a character literal.
bool is_digit_separator(const std::string& s, std::size_t i) {
  if (i == 0 || i + 1 >= s.size() || !is_ident(s[i - 1]) || !is_ident(s[i + 1])) return false;
  std::size_t j = i;
  while (j > 0 && (is_ident(s[j - 1]) || s[j - 1] == '\'' || s[j - 1] == '.')) --j;
  return std::isdigit(static_cast<unsigned char>(s[j])) != 0;
}

// Blanks s[from, to) except newlines.
void blank(std::string& s, std::size_t from, std::size_t to) {
  for (std::size_t k = from; k < to && k < s.size(); ++k)
    if (s[k] != '\n') s[k] = ' ';
}

// The end (one past) of the literal opened by the quote at i; raw strings R"d( ... )d" too.
std::size_t literal_end(const std::string& s, std::size_t i) {
  const char quote = s[i];
  if (quote == '"' && i > 0 && s[i - 1] == 'R') {
    const std::size_t paren = s.find('(', i);
    if (paren != std::string::npos) {
      const std::string close = ")" + s.substr(i + 1, paren - i - 1) + "\"";
      const std::size_t end = s.find(close, paren);
      return end == std::string::npos ? s.size() : end + close.size();
    }
  }
  std::size_t k = i + 1;
  while (k < s.size() && s[k] != quote && s[k] != '\n') k += s[k] == '\\' ? 2 : 1;
  return std::min(k + 1, s.size());
}

// The end of the preprocessor directive starting at i (continuation lines included).
std::size_t directive_end(const std::string& s, std::size_t i) {
  std::size_t k = i;
  while (k < s.size()) {
    const std::size_t nl = s.find('\n', k);
    if (nl == std::string::npos) return s.size();
    std::size_t last = nl;
    while (last > k && (s[last - 1] == ' ' || s[last - 1] == '\t' || s[last - 1] == '\r')) --last;
    if (last == k || s[last - 1] != '\\') return nl;
    k = nl + 1;
  }
  return s.size();
}

// The index of the last non-space character before `pos`, or -1.
long last_significant(const std::string& s, long pos) {
  long p = pos - 1;
  while (p >= 0 && std::isspace(static_cast<unsigned char>(s[static_cast<std::size_t>(p)]))) --p;
  return p;
}

// The index of the bracket that opens the one closing at p, or -1.
long matching_open(const std::string& s, long p) {
  const char close = s[static_cast<std::size_t>(p)];
  const char open = close == ')' ? '(' : close == '}' ? '{' : close == ']' ? '[' : '<';
  int depth = 0;
  for (long k = p; k >= 0; --k) {
    const char c = s[static_cast<std::size_t>(k)];
    if (c == close) ++depth;
    if (c == open && --depth == 0) return k;
  }
  return -1;
}

// The identifier ending at p (empty when s[p] is not an identifier character).
std::string word_ending_at(const std::string& s, long p) {
  long k = p;
  while (k >= 0 && is_ident(s[static_cast<std::size_t>(k)])) --k;
  return s.substr(static_cast<std::size_t>(k + 1), static_cast<std::size_t>(p - k));
}

bool is_qualifier(const std::string& w) {
  return w == "const" || w == "override" || w == "final" || w == "noexcept" || w == "mutable" ||
         w == "volatile";
}

// Skips a trailing return type "-> T" ending at p; returns the index before the arrow, or p.
long skip_trailing_return(const std::string& s, long p) {
  for (long q = p; q > 0; --q) {
    const char c = s[static_cast<std::size_t>(q)];
    if (c == '>' && s[static_cast<std::size_t>(q - 1)] == '-') return last_significant(s, q - 1);
    if (!(is_ident(c) || std::isspace(static_cast<unsigned char>(c)) || c == ':' || c == '<' ||
          c == '>' || c == ',' || c == '*' || c == '&'))
      return p;
  }
  return p;
}

// The name of the function whose parameter list closes at p.
std::string function_name(const std::string& s, long p) {
  const long open = matching_open(s, p);
  if (open < 0) return "?";
  const long q = last_significant(s, open);
  if (q < 0) return "?";
  if (s[static_cast<std::size_t>(q)] == ']') return "lambda";
  const std::string w = word_ending_at(s, q);
  return w.empty() ? "operator" : w;
}

// For a `}` at p ending a constructor initializer list ": a_{x}, b_(y)", the index of the `)`
// that closes the constructor's parameter list (after its qualifiers), else -1.
long initializer_list_start(const std::string& s, long p) {
  const auto at = [&s](long k) { return s[static_cast<std::size_t>(k)]; };
  while (p >= 0 && (at(p) == '}' || at(p) == ')')) {
    const long open = matching_open(s, p);
    if (open < 0) return -1;
    long q = last_significant(s, open);
    if (q >= 0 && at(q) == '>') {
      const long angle = matching_open(s, q);
      if (angle < 0) return -1;
      q = last_significant(s, angle);
    }
    if (q < 0 || !is_ident(at(q))) return -1;
    while (q >= 0 && (is_ident(at(q)) || (at(q) == ':' && q > 0 && at(q - 1) == ':')))
      q -= is_ident(at(q)) ? 1 : 2;  // a member or base name, possibly qualified
    q = last_significant(s, q + 1);
    if (q < 0) return -1;
    if (at(q) == ',') {
      p = last_significant(s, q);
      continue;
    }
    if (at(q) != ':') return -1;
    long r = last_significant(s, q);
    for (std::string w; r >= 0 && is_qualifier(w = word_ending_at(s, r));)
      r = last_significant(s, r - static_cast<long>(w.size()) + 1);
    return r >= 0 && at(r) == ')' ? r : -1;
  }
  return -1;
}

// The closing `)` of the parameter list when the `{` at `brace` opens a function body, else -1.
long function_parameters_end(const std::string& s, long brace) {
  long p = skip_trailing_return(s, last_significant(s, brace));
  while (p >= 0) {
    const char c = s[static_cast<std::size_t>(p)];
    if (c == ')') {
      const long open = matching_open(s, p);
      const long before = open < 0 ? -1 : last_significant(s, open);
      if (before < 0 || word_ending_at(s, before) != "noexcept") return p;
      p = before;  // noexcept(...): its qualifier word is skipped next
      continue;
    }
    if (c == '}') return initializer_list_start(s, p);
    const std::string w = word_ending_at(s, p);
    if (!is_qualifier(w)) return -1;
    p = last_significant(s, p - static_cast<long>(w.size()) + 1);
  }
  return -1;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<int> regex_lines(const std::string& text, const std::regex& re) {
  std::vector<int> lines;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it) {
    const auto at = text.begin() + it->position(0);
    lines.push_back(1 + static_cast<int>(std::count(text.begin(), at, '\n')));
  }
  return lines;
}

bool is_cpp_source(const fs::path& p) { return p.extension() == ".h" || p.extension() == ".cpp"; }

void check_cpp_file(const fs::path& file, const std::string& rel, std::vector<Finding>& out) {
  const std::string text = read_text(file);
  for (const FunctionSpan& f : function_spans(text))
    if (f.lines() > kMaxFunctionLines)
      out.push_back({rel, f.first_line,
                     "function " + f.name + " is " + std::to_string(f.lines()) + " lines (max " +
                         std::to_string(kMaxFunctionLines) + ")"});
  const int n = line_count(text);
  if (rel.rfind("lib/src/", 0) == 0 && n > kMaxSourceLines)
    out.push_back({rel, 1, "file is " + std::to_string(n) + " lines (max " +
                               std::to_string(kMaxSourceLines) + " in lib/src)"});
  if (rel.rfind("analysis/", 0) == 0)
    for (int line : concrete_cast_lines(text))
      out.push_back({rel, line, "dynamic_cast to a concrete robot or surface type"});
}

void check_cmake_file(const fs::path& file, const std::string& rel, std::vector<Finding>& out) {
  for (int line : glob_recurse_lines(read_text(file)))
    out.push_back({rel, line, "file(GLOB_RECURSE ...): list the sources explicitly"});
}

}  // namespace

std::string strip_code(const std::string& text) {
  std::string s = text;
  bool line_start = true;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    std::size_t end = i;
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      end = s.find('\n', i);
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      end = s.find("*/", i + 2);
      end = end == std::string::npos ? s.size() : end + 2;
    } else if (c == '#' && line_start) {
      end = directive_end(s, i);
    } else if (c == '"' || (c == '\'' && !is_digit_separator(s, i))) {
      end = literal_end(s, i);
    }
    if (end == std::string::npos) end = s.size();
    if (end > i) {
      blank(s, i, end);
      i = end;
      continue;
    }
    if (c == '\n') line_start = true;
    else if (!std::isspace(static_cast<unsigned char>(c))) line_start = false;
    ++i;
  }
  return s;
}

std::vector<FunctionSpan> function_spans(const std::string& text) {
  const std::string s = strip_code(text);
  std::vector<FunctionSpan> spans;
  std::size_t depth = 0, function_depth = 0;  // function_depth: depth inside the open body, or 0
  int line = 1;
  FunctionSpan open;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\n') ++line;
    if (s[i] == '{') {
      ++depth;
      if (function_depth != 0) continue;
      const long params = function_parameters_end(s, static_cast<long>(i));
      if (params < 0) continue;
      open = {function_name(s, params), line, line};
      function_depth = depth;
    } else if (s[i] == '}' && depth > 0) {
      if (depth == function_depth) {
        open.last_line = line;
        spans.push_back(open);
        function_depth = 0;
      }
      --depth;
    }
  }
  return spans;
}

std::vector<int> glob_recurse_lines(const std::string& cmake_text) {
  std::string text = cmake_text;
  for (std::size_t i = text.find('#'); i != std::string::npos; i = text.find('#', i)) {
    const std::size_t nl = text.find('\n', i);
    blank(text, i, nl == std::string::npos ? text.size() : nl);
  }
  static const std::regex re(R"(\bfile\s*\(\s*GLOB_RECURSE\b)", std::regex::icase);
  return regex_lines(text, re);
}

std::vector<int> concrete_cast_lines(const std::string& text) {
  static const std::regex re(
      R"(\b(dynamic_cast|dynamic_pointer_cast)\s*<\s*(const\s+)?(::)?(hinfcon::)?)"
      R"((Planar2Arm|SerialChain|TaskSpaceConstraint|JointSpaceConstraint)\b)");
  return regex_lines(strip_code(text), re);
}

int line_count(const std::string& text) {
  const int newlines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return newlines + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

std::vector<Finding> check_source_tree(const std::string& root) {
  const fs::path base(root);
  std::vector<Finding> out;
  for (const char* dir : {"lib", "analysis"})
    for (const auto& e : fs::recursive_directory_iterator(base / dir))
      if (e.is_regular_file() && is_cpp_source(e.path()))
        check_cpp_file(e.path(), fs::relative(e.path(), base).generic_string(), out);
  check_cmake_file(base / "CMakeLists.txt", "CMakeLists.txt", out);
  for (const char* dir : {"lib", "analysis", "reports", "experiments", "tests"})
    for (const auto& e : fs::recursive_directory_iterator(base / dir))
      if (e.is_regular_file() && e.path().filename() == "CMakeLists.txt")
        check_cmake_file(e.path(), fs::relative(e.path(), base).generic_string(), out);
  std::sort(out.begin(), out.end(), [](const Finding& a, const Finding& b) {
    return a.path != b.path ? a.path < b.path : a.line < b.line;
  });
  return out;
}

std::vector<std::string> read_allowlist(const std::string& path) {
  std::istringstream in(read_text(path));
  std::vector<std::string> paths;
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find('#'));
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    paths.push_back(line.substr(first, last - first + 1));
  }
  return paths;
}

}  // namespace hinfcon::shape
