#include "expression_parser.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>
#include <vector>

#include "hinfcon/common/error.h"

namespace hinfcon::conditions::detail {

namespace {

constexpr int kEof = -1, kNumber = -2, kIdentifier = -3;

// GiNaC's lexer (ginac/parser/lexer.cpp) on a string, with the column of each token.
class Lexer {
 public:
  Lexer(const std::string& s, std::size_t offset) : s_(s), offset_(offset) { next(); }

  int token = kEof;
  std::string str;         // the identifier, or the number as GiNaC's lexer spells it
  std::size_t column = 0;  // of the current token, 1-based in the whole text

  void next() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    column = offset_ + i_ + 1;
    if (i_ >= s_.size()) {
      token = kEof;
      return;
    }
    const unsigned char c = static_cast<unsigned char>(s_[i_]);
    if (std::isalpha(c)) {
      str.clear();
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
        str += s_[i_++];
      token = kIdentifier;
    } else if (std::isdigit(c) || c == '.') {
      number();
      token = kNumber;
    } else {
      token = c;
      ++i_;
    }
  }

 private:
  bool digit_at(std::size_t k) const {
    return k < s_.size() && std::isdigit(static_cast<unsigned char>(s_[k]));
  }
  // [0-9.]+ then, after e or E, an optional sign and digits; "E+" is inserted as GiNaC does.
  void number() {
    str.clear();
    while (i_ < s_.size() && (digit_at(i_) || s_[i_] == '.')) str += s_[i_++];
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      str += 'E';
      ++i_;
      if (digit_at(i_)) str += '+';
      if (i_ < s_.size()) str += s_[i_++];
      while (digit_at(i_)) str += s_[i_++];
    }
  }

  const std::string& s_;
  std::size_t offset_, i_ = 0;
};

// An expression with bounds on the exact numbers it can evaluate to: `bits`, on their size in
// bits (numerator and denominator), and `lv`, on log2 of its magnitude if it is (or cancels to) a
// number. Floating-point numbers (a literal with '.' or an exponent) add no bits: their powers
// are cheap.
struct Term {
  GiNaC::ex e;
  double bits = 0.0, lv = 0.0;
};

int precedence(int token) {
  if (token == '+' || token == '-') return 20;
  if (token == '*' || token == '/') return 40;
  if (token == '^') return 60;
  return -1;
}

// The text of an operand in a rendered power: parenthesised unless a symbol or a natural number.
std::string operand_text(const GiNaC::ex& e) {
  std::ostringstream s;
  s << e;
  const bool bare = GiNaC::is_a<GiNaC::symbol>(e) ||
                    (GiNaC::is_a<GiNaC::numeric>(e) && GiNaC::ex_to<GiNaC::numeric>(e).is_nonneg_integer());
  return bare ? s.str() : "(" + s.str() + ")";
}

// The value of a constant expression (no symbols) in floating point; false when it has symbols
// or GiNaC cannot evaluate it.
bool constant_value(const GiNaC::ex& e, GiNaC::numeric& value) {
  try {
    const GiNaC::ex v = e.evalf();
    if (!GiNaC::is_a<GiNaC::numeric>(v)) return false;
    value = GiNaC::ex_to<GiNaC::numeric>(v);
    return true;
  } catch (const std::exception&) {  // CLN's overflow, say: not this check's concern
    return false;
  }
}

// Issue 18: a constraint is evaluated in real double-precision arithmetic, so an expression that
// is not real anywhere is an error naming the sub-expression, not a complex number met later.
// `what` is a function's name, or "^" for a power; `built` the sub-expression as GiNaC evaluated
// it; `args` its operands. Refused: a constant sub-expression whose value is not real (the square
// root or logarithm of a negative constant, asin or acos beyond [-1, 1], a negative constant to a
// fractional power, ...), and a negative constant base to a power that is not constant (not real
// for every non-integer value of the exponent). The operands were checked as they were built, so
// the first sub-expression refused is the innermost one. "" when it is real.
std::string not_real(const std::string& what, const GiNaC::ex& built,
                     const std::vector<GiNaC::ex>& args, std::size_t column) {
  std::string text;
  if (what == "^") {
    text = operand_text(args[0]) + "^" + operand_text(args[1]);
  } else {
    std::ostringstream s;
    s << what << "(";
    for (std::size_t k = 0; k < args.size(); ++k) s << (k ? ", " : "") << args[k];
    text = s.str() + ")";
  }
  text += " at column " + std::to_string(column);
  GiNaC::numeric value, base;
  if (constant_value(built, value)) {
    if (value.is_real()) return "";
    std::string why;
    const bool negative = constant_value(args[0], base) && base.is_real() && base.is_negative();
    if (what == "sqrt" && negative) why = "the square root of a negative number";
    else if (what == "log" && negative) why = "the logarithm of a negative number";
    else if ((what == "asin" || what == "acos") && constant_value(args[0], base) && base.is_real())
      why = "the argument of " + what + " lies outside [-1, 1]";
    else if ((what == "^" || what == "pow") && negative)
      why = "a negative number to a power that is not a whole number";
    const double im = value.imag().to_double();
    const std::string value_text = format_number(value.real().to_double()) +
                                   (im < 0.0 ? " - " : " + ") + format_number(std::abs(im)) + "i";
    return text + " is not a real number (" + (why.empty() ? "" : why + ": ") + "it is " +
           value_text + ")";
  }
  if ((what == "^" || what == "pow") && constant_value(args[0], base) && base.is_real() &&
      base.is_negative())
    return text + " is not real wherever its exponent is not a whole number (a negative base to "
                  "a variable power)";
  return "";
}

class Parser {
 public:
  Parser(const std::string& part, std::size_t offset, const GiNaC::symtab& table,
         const std::function<void(const std::string&)>& fail)
      : lex_(part, offset), table_(table), fail_(fail) {}

  GiNaC::ex parse() {
    const Term t = expression();
    if (lex_.token != kEof) syntax("expected an operator or the end, got " + describe());
    return t.e;
  }

 private:
  [[noreturn]] void error(const std::string& why) {
    fail_(why);
    throw ConfigError(why);  // fail_ throws; this keeps the promise of [[noreturn]]
  }
  [[noreturn]] void syntax(const std::string& why) {
    error("syntax error at column " + std::to_string(lex_.column) + ": " + why);
  }
  std::string describe() const {
    if (lex_.token == kEof) return "the end of the expression";
    if (lex_.token == kNumber) return "number '" + lex_.str + "'";
    if (lex_.token == kIdentifier) return "'" + lex_.str + "'";
    return std::string("'") + static_cast<char>(lex_.token) + "'";
  }

  Term expression() {
    Term lhs = primary();
    return binop_rhs(0, std::move(lhs));
  }

  // One level of nesting: a parenthesis, a function's argument, a unary sign (whose operand is
  // the rest of the group, parsed recursively as GiNaC does), or an operand.
  Term primary() {
    struct Level {
      int& depth;
      explicit Level(int& d) : depth(++d) {}
      ~Level() { --depth; }
    } level(depth_);
    if (depth_ > kMaxNesting)
      error("nested too deeply at column " + std::to_string(lex_.column) + " (more than " +
            std::to_string(kMaxNesting) +
            " levels of parentheses, function calls and unary signs)");
    switch (lex_.token) {
      case kIdentifier:
        return identifier();
      case kNumber:
        return number();
      case '(': {
        lex_.next();
        Term t = expression();
        if (lex_.token != ')') syntax("expected ')', got " + describe());
        lex_.next();
        return t;
      }
      case '-':
      case '+':
        return binop_rhs(0, Term{GiNaC::ex(0)});  // 0 ± …, as GiNaC's parse_unary_expr
      default:
        syntax("unexpected " + describe());
    }
  }

  Term number() {
    const double v = std::strtod(lex_.str.c_str(), nullptr);
    // CLN reads a literal exactly before rounding it: "1e-99999999999" would compute
    // 10^99999999999.
    const std::size_t e = lex_.str.find('E');
    const bool huge_exponent =
        e != std::string::npos &&
        (lex_.str.size() - e > 6 ||
         std::abs(std::atol(lex_.str.c_str() + e + 1)) > kMaxDecimalExponent);
    if (!std::isfinite(v) || huge_exponent)
      error("number '" + lex_.str + "' at column " + std::to_string(lex_.column) +
            " is out of range");
    Term t{GiNaC::numeric(lex_.str.c_str())};
    t.lv = v >= 1.0 ? std::log2(v) : 0.0;
    const bool exact = lex_.str.find_first_of(".E") == std::string::npos;
    t.bits = exact ? t.lv + 1.0 : 0.0;
    lex_.next();
    return t;
  }

  Term identifier() {
    const std::string name = lex_.str;
    const std::size_t column = lex_.column;
    lex_.next();
    if (lex_.token != '(') {
      const auto it = table_.find(name);
      if (it == table_.end())
        error("unknown symbol '" + name + "' at column " + std::to_string(column));
      Term t{it->second};
      t.lv = GiNaC::is_a<GiNaC::constant>(it->second) ? 2.0 : 0.0;  // pi < 4
      return t;
    }
    lex_.next();  // (
    std::vector<Term> args;
    if (lex_.token != ')') {
      while (true) {
        args.push_back(expression());
        if (lex_.token == ')') break;
        if (lex_.token != ',') syntax("expected ')' or ',' in the arguments, got " + describe());
        lex_.next();
      }
    }
    lex_.next();  // )
    return call(name, column, args);
  }

  Term call(const std::string& name, std::size_t column, const std::vector<Term>& args) {
    const FunctionInfo* f = find_function(name);
    if (!f || f->arity != static_cast<int>(args.size()))
      error("unknown function '" + name + "' with " + std::to_string(args.size()) +
            " argument(s) at column " + std::to_string(column));
    if (name == "pow" && args.size() == 2) return power(args[0], args[1], column, "pow");
    if (name == "sqrt" && args.size() == 1)
      return real({GiNaC::sqrt(args[0].e), args[0].bits, args[0].lv}, name, args, column);
    GiNaC::exvector v;
    Term t;
    t.lv = 2.0;  // the functions' values and their simplifications (exp(log(a)) = a) stay bounded
    for (const Term& a : args) {
      v.push_back(a.e);
      t.bits += a.bits + 1.0;
      t.lv = std::max(t.lv, a.lv);
    }
    try {  // GiNaC evaluates the function as it is built: log(0), tan(pi/2) are poles
      t.e = GiNaC::function(GiNaC::function::find_function(name, static_cast<unsigned>(v.size())), v);
    } catch (const GiNaC::pole_error&) {
      std::ostringstream s;
      s << name << "(";
      for (std::size_t k = 0; k < v.size(); ++k) s << (k ? ", " : "") << v[k];
      error(s.str() + ") at column " + std::to_string(column) + " is not defined (a pole of " +
            name + ")");
    }
    return real(std::move(t), name, args, column);
  }

  // `t`, built by `what` (a function's name, or "^") from `args`, unless it is not real.
  Term real(Term t, const std::string& what, const std::vector<Term>& args, std::size_t column) {
    std::vector<GiNaC::ex> operands;
    for (const Term& a : args) operands.push_back(a.e);
    const std::string problem = not_real(what, t.e, operands, column);
    if (!problem.empty()) error(problem);
    return t;
  }

  // GiNaC's exact power, refused when its numbers could grow beyond the limits.
  Term power(const Term& base, const Term& exponent, std::size_t column, const char* what = "^") {
    if (exponent.lv > std::log2(kMaxExponent))
      error("the exponent at column " + std::to_string(column) + " can exceed " +
            std::to_string(static_cast<long>(kMaxExponent)) + " in magnitude");
    const double scale = std::exp2(exponent.lv);
    Term t;
    t.bits = base.bits * scale + exponent.bits;
    if (t.bits > kMaxExactBits)
      error("the power at column " + std::to_string(column) +
            " can make exact numbers of more than " +
            std::to_string(static_cast<long>(kMaxExactBits)) +
            " bits");
    t.lv = std::max(base.lv, base.bits) * scale;
    // GiNaC throws for 0^0 and 0^-1 while it builds the power (and for the log 0 of d/dq 0^q
    // while it differentiates), and leaks the half-built object.
    if (base.e.is_zero() && !(GiNaC::is_a<GiNaC::numeric>(exponent.e) &&
                              GiNaC::ex_to<GiNaC::numeric>(exponent.e).is_positive()))
      error("0 to a power that is not a positive number at column " + std::to_string(column) +
            " (a division by zero, 0^0 or a pole of its derivative)");
    t.e = GiNaC::pow(base.e, exponent.e);
    return real(std::move(t), what, {base, exponent}, column);
  }

  static Term negated(const Term& t) { return {-t.e, t.bits + 1.0, t.lv}; }

  // ginac/parser/parse_binop_rhs.cpp: operands of a run of compatible operators are collected
  // and the sum or product built once.
  Term binop_rhs(int expr_prec, Term lhs) {
    std::vector<Term> args{lhs};
    int binop = -1, orig_binop = -1;
    std::size_t op_column = 0;
    bool need_sign_flip = false;
    while (true) {
      const int prec = precedence(lex_.token);
      if (prec < 0 || prec < expr_prec)
        return args.size() > 1 ? combine(orig_binop, args, op_column) : lhs;
      if (args.size() == 1) orig_binop = lex_.token;
      binop = lex_.token;
      op_column = lex_.column;
      lex_.next();
      Term rhs = primary();
      if (prec < precedence(lex_.token)) rhs = binop_rhs(prec + 1, std::move(rhs));
      if (need_sign_flip) rhs = negated(rhs);
      args.push_back(std::move(rhs));
      if (binop == lex_.token) continue;
      if ((binop == '+' && lex_.token == '-') || (binop == '-' && lex_.token == '+')) {
        need_sign_flip = lex_.token != orig_binop;
        continue;
      }
      lhs = combine(orig_binop, args, op_column);
      args.assign(1, lhs);
    }
  }

  Term combine(int op, const std::vector<Term>& args, std::size_t op_column) {
    if (op == '^') {
      if (args.size() != 2)
        error("syntax error at column " + std::to_string(op_column) +
              ": a power of a power needs parentheses, (a^b)^c or a^(b^c)");
      return power(args[0], args[1], op_column);
    }
    Term t;
    GiNaC::exvector v;
    for (std::size_t k = 0; k < args.size(); ++k) {
      const Term& a = args[k];
      if (k > 0) v.push_back(a.e);
      t.bits += a.bits + 1.0;
      if (op == '+' || op == '-') t.lv = std::max(t.lv, a.lv);
      else t.lv += (op == '/' && k > 0) ? a.bits : a.lv;  // |1/(p/q)| ≤ q
    }
    if (op == '+' || op == '-') t.lv += std::log2(static_cast<double>(args.size()));
    const GiNaC::ex& first = args[0].e;
    if (op == '+') {
      v.insert(v.begin(), first);
      t.e = GiNaC::dynallocate<GiNaC::add>(v);
    } else if (op == '-') {
      const GiNaC::ex rest = GiNaC::dynallocate<GiNaC::mul>(GiNaC::dynallocate<GiNaC::add>(v),
                                                            GiNaC::numeric(-1));
      t.e = GiNaC::dynallocate<GiNaC::add>(first, rest);
    } else if (op == '*') {
      v.insert(v.begin(), first);
      t.e = GiNaC::dynallocate<GiNaC::mul>(v);
    } else {  // '/'
      const GiNaC::ex divisor = GiNaC::dynallocate<GiNaC::mul>(v);
      if (divisor.is_zero())  // GiNaC's 1/0 throws and leaks the half-built power
        error("division by zero at column " + std::to_string(op_column));
      const GiNaC::ex rest = GiNaC::pow(divisor, GiNaC::numeric(-1));
      t.e = GiNaC::dynallocate<GiNaC::mul>(first, rest);
    }
    return t;
  }

  Lexer lex_;
  const GiNaC::symtab& table_;
  const std::function<void(const std::string&)>& fail_;
  int depth_ = 0;
};

}  // namespace

GiNaC::ex parse_expression(const std::string& part, std::size_t offset, const GiNaC::symtab& table,
                           const std::function<void(const std::string&)>& fail) {
  try {
    return Parser(part, offset, table, fail).parse();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {  // GiNaC's or CLN's own (an overflow, say)
    const std::string what = e.what();
    fail("cannot read '" + part + "': " + what.substr(0, what.find('\n')));
    throw;
  }
}

}  // namespace hinfcon::conditions::detail
