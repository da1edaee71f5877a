#pragma once
// The shape rules of issue 14 ("Core redesign"), checked on the sources by tests/shape:
//   (a) no function in lib/ or analysis/ longer than kMaxFunctionLines lines,
//   (b) no source file in lib/src longer than kMaxSourceLines lines,
//   (c) no file(GLOB_RECURSE ...) in a CMakeLists.txt,
//   (d) no dynamic_cast to a concrete robot or surface type in analysis/.
#include <string>
#include <vector>

namespace hinfcon::shape {

inline constexpr int kMaxFunctionLines = 80;
inline constexpr int kMaxSourceLines = 500;

// One rule broken at path:line (path relative to the source root).
struct Finding {
  std::string path;
  int line = 0;
  std::string what;
};

// A function body, from the line of its opening brace to the line of its closing brace.
struct FunctionSpan {
  std::string name;  // the identifier before the parameter list ("lambda" for a lambda)
  int first_line = 0;
  int last_line = 0;
  int lines() const { return last_line - first_line + 1; }
};

// The text with comments, string and character literals and preprocessor lines blanked out
// (newlines kept, so line numbers do not move).
std::string strip_code(const std::string& text);

// The outermost function bodies of C++ text: a `{` after `)` (optionally followed by const,
// override, noexcept, final, a trailing return type or a constructor initializer list). Lambdas
// and local classes count as part of the enclosing function; namespaces, classes, enums and braced
// initialisers are not functions.
std::vector<FunctionSpan> function_spans(const std::string& text);

// Lines of a CMake file that call file(GLOB_RECURSE ...).
std::vector<int> glob_recurse_lines(const std::string& cmake_text);

// Lines of C++ text with a dynamic_cast (or std::dynamic_pointer_cast) to Planar2Arm,
// SerialChain, TaskSpaceConstraint or JointSpaceConstraint.
std::vector<int> concrete_cast_lines(const std::string& text);

// The number of lines of a file's text (a last line without a newline counts).
int line_count(const std::string& text);

// Every finding of rules (a)-(d) under `root`, sorted by path and line.
std::vector<Finding> check_source_tree(const std::string& root);

// The paths of an allowlist file: one per line; blank lines and `#` comments are skipped.
std::vector<std::string> read_allowlist(const std::string& path);

}  // namespace hinfcon::shape
