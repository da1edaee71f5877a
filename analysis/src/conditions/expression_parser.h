#pragma once
// The grammar of GiNaC's parser (ginac/parser/parser.cpp and parse_binop_rhs.cpp, GiNaC 1.8),
// transcribed so that a text gives the same expression tree as GiNaC's own parser, with limits
// that GiNaC's parser does not have (issue 18):
//   - nesting: every parenthesis, function call and unary sign opens a level of recursion (in
//     GiNaC's parser a unary sign parses the rest of its group recursively); more than
//     kMaxNesting levels is an error ("nested too deeply") instead of a stack overflow;
//   - exact numbers: GiNaC evaluates rational powers exactly as it builds them, so "9^(9^9)" or
//     "(2*x)^(10^12)" would compute numbers of billions of digits. Each subexpression carries a
//     bound on the size of the exact numbers it can evaluate to (symbols count as 1, since a
//     symbolic part can cancel and leave its numbers); a power whose exponent can exceed
//     kMaxExponent in magnitude, or whose exact numbers can exceed kMaxExactBits bits, is an error.
// Numbers must be finite doubles with a decimal exponent of at most 400 in magnitude, and only the
// functions of kFunctions are called (the Scanner of expression_constraint.cpp checks the form of
// numbers, names and calls first, naming the column).
#include <ginac/ginac.h>

#include <cstddef>
#include <functional>
#include <string>

namespace hinfcon::conditions::detail {

// The functions a constraint may call, with their number of arguments.
struct FunctionInfo {
  const char* name;
  int arity;
};
inline constexpr FunctionInfo kFunctions[] = {
    {"sin", 1},  {"cos", 1},  {"tan", 1},  {"asin", 1}, {"acos", 1}, {"atan", 1},
    {"atan2", 2}, {"sinh", 1}, {"cosh", 1}, {"tanh", 1}, {"exp", 1},  {"log", 1},
    {"sqrt", 1}, {"abs", 1},  {"pow", 2}};
inline const FunctionInfo* find_function(const std::string& name) {
  for (const FunctionInfo& f : kFunctions)
    if (name == f.name) return &f;
  return nullptr;
}

inline constexpr int kMaxNesting = 64;
inline constexpr double kMaxExponent = 1e4;
inline constexpr double kMaxExactBits = 16384.0;
inline constexpr long kMaxDecimalExponent = 400;  // of a number literal, "1e-400"

// Parses `part` (at `offset` in the whole text; columns are 1-based) with the symbols of `table`.
// `fail` throws (a ConfigError naming the constraint) and does not return.
GiNaC::ex parse_expression(const std::string& part, std::size_t offset, const GiNaC::symtab& table,
                           const std::function<void(const std::string&)>& fail);

}  // namespace hinfcon::conditions::detail
