#include "hinfcon/analysis/conditions/expression_constraint.h"

#include <ginac/ginac.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "detail.h"
#include "expression_parser.h"
#include "symbolic_kinematics.h"
#include "hinfcon/robot/maths_visitor.h"
#include "hinfcon/common/error.h"

namespace hinfcon::conditions {

namespace {

using detail::find_function;
using detail::FunctionInfo;
using detail::kFunctions;

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

using detail::quoted;

std::string supported_functions() {
  std::string s;
  for (const FunctionInfo& f : kFunctions) s += (s.empty() ? "" : " ") + std::string(f.name);
  return s;
}

// Lexical and bracket checks ahead of GiNaC's parser, so that every error names a column (GiNaC
// reports none). `offset` is the position of a part in the whole text; columns are 1-based.
class Scanner {
 public:
  // `context` starts every message, e.g. "constraint 'x - z'".
  Scanner(std::string context, std::vector<std::string> symbols)
      : context_(std::move(context)), symbols_(std::move(symbols)) {}

  void scan(const std::string& part, std::size_t offset) const {
    struct Open {
      std::size_t column;
      const FunctionInfo* call;  // nullptr for a plain parenthesis
      int commas;
    };
    std::vector<Open> open;
    const FunctionInfo* pending_call = nullptr;
    std::size_t i = 0;
    while (i < part.size()) {
      const char c = part[i];
      const std::size_t column = offset + i + 1;
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
        std::size_t j = i;
        while (j < part.size() &&
               (std::isalnum(static_cast<unsigned char>(part[j])) || part[j] == '.' ||
                ((part[j] == '+' || part[j] == '-') && (part[j - 1] == 'e' || part[j - 1] == 'E'))))
          ++j;
        const std::string number = part.substr(i, j - i);
        char* end = nullptr;
        std::strtod(number.c_str(), &end);
        if (end != number.c_str() + number.size())
          fail("malformed number '" + number + "' at column " + std::to_string(column));
        i = j;
      } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        std::size_t j = i;
        while (j < part.size() &&
               (std::isalnum(static_cast<unsigned char>(part[j])) || part[j] == '_'))
          ++j;
        const std::string name = part.substr(i, j - i);
        std::size_t k = j;
        while (k < part.size() && std::isspace(static_cast<unsigned char>(part[k]))) ++k;
        const FunctionInfo* f = find_function(name);
        if (k < part.size() && part[k] == '(') {
          if (!f)
            fail("unknown function '" + name + "' at column " + std::to_string(column) +
                 " (supported: " + supported_functions() + ")");
          pending_call = f;
        } else if (!is_symbol(name)) {
          if (f)
            fail("function '" + name + "' at column " + std::to_string(column) +
                 " needs its argument in parentheses");
          fail("unknown symbol '" + name + "' at column " + std::to_string(column) +
               " (known: " + joined(symbols_) + ")");
        }
        i = j;
      } else if (c == '(') {
        open.push_back({column, pending_call, 0});
        pending_call = nullptr;
        ++i;
      } else if (c == ')') {
        if (open.empty()) fail("unmatched ')' at column " + std::to_string(column));
        const Open o = open.back();
        open.pop_back();
        if (o.call && o.commas + 1 != o.call->arity)
          fail("function '" + std::string(o.call->name) + "' at column " +
               std::to_string(o.column - std::string(o.call->name).size()) + " takes " +
               std::to_string(o.call->arity) + " argument(s), got " + std::to_string(o.commas + 1));
        ++i;
      } else if (c == ',') {
        if (open.empty() || !open.back().call)
          fail("',' outside a function's argument list at column " + std::to_string(column));
        ++open.back().commas;
        ++i;
      } else if (c == '+' || c == '-' || c == '*' || c == '/' || c == '^') {
        ++i;
      } else {
        fail(std::string("unexpected character '") + c + "' at column " + std::to_string(column));
      }
    }
    if (!open.empty()) fail("unclosed '(' at column " + std::to_string(open.back().column));
  }

  [[noreturn]] void fail(const std::string& why) const { throw ConfigError(context_ + ": " + why); }

 private:
  bool is_symbol(const std::string& name) const {
    for (const std::string& s : symbols_)
      if (s == name) return true;
    return false;
  }
  std::string context_;
  std::vector<std::string> symbols_;
};

// The part, which passed the scanner, parsed with GiNaC's grammar and this module's limits on
// nesting and exact numbers (expression_parser.h); errors name the column.
GiNaC::ex parse_part(const std::string& part, std::size_t offset, const GiNaC::symtab& table,
                     const Scanner& scanner) {
  return detail::parse_expression(part, offset, table,
                                  [&scanner](const std::string& why) { scanner.fail(why); });
}

// Splits at ';', keeping each part's offset in the text; empty parts are errors.
std::vector<std::pair<std::string, std::size_t>> split_parts(const std::string& text) {
  std::vector<std::pair<std::string, std::size_t>> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(';', begin);
    const std::string part = text.substr(begin, end == std::string::npos ? end : end - begin);
    if (part.find_first_not_of(" \t\n") == std::string::npos)
      throw ConfigError("constraint " + quoted(text) + ": empty expression at column " +
                        std::to_string(begin + 1));
    parts.emplace_back(part, begin);
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return parts;
}

std::string print(const GiNaC::ex& e) {
  std::ostringstream s;
  s << e;
  return s.str();
}

// A straight-line program evaluating GiNaC expressions in double precision: one instruction per
// distinct subexpression (shared through `memo_`), register k holding instruction k's value.
class Program {
 public:
  explicit Program(std::vector<GiNaC::ex> variables) : variables_(std::move(variables)) {}

  int compile(const GiNaC::ex& e) {
    const auto it = memo_.find(e);
    if (it != memo_.end()) return it->second;
    const int r = emit_for(e);
    memo_.emplace(e, r);
    return r;
  }
  int size() const { return static_cast<int>(code_.size()); }

  // Runs instructions [0, end) on the joint angles q into registers r.
  void run(const double* q, double* r, int end) const {
    for (int k = 0; k < end; ++k) {
      const Instr& in = code_[k];
      const double a = in.a >= 0 ? r[in.a] : 0.0;
      switch (in.op) {
        case Op::kConst:
          r[k] = in.c;
          break;
        case Op::kVar:
          r[k] = q[in.n];
          break;
        case Op::kAdd:
          r[k] = a + r[in.b];
          break;
        case Op::kMul:
          r[k] = a * r[in.b];
          break;
        case Op::kPowInt:
          r[k] = std::pow(a, in.n);
          break;
        case Op::kPow:
          r[k] = std::pow(a, r[in.b]);
          break;
        case Op::kSqrt:
          r[k] = std::sqrt(a);
          break;
        case Op::kSin:
          r[k] = std::sin(a);
          break;
        case Op::kCos:
          r[k] = std::cos(a);
          break;
        case Op::kTan:
          r[k] = std::tan(a);
          break;
        case Op::kAsin:
          r[k] = std::asin(a);
          break;
        case Op::kAcos:
          r[k] = std::acos(a);
          break;
        case Op::kAtan:
          r[k] = std::atan(a);
          break;
        case Op::kAtan2:
          r[k] = std::atan2(a, r[in.b]);
          break;
        case Op::kSinh:
          r[k] = std::sinh(a);
          break;
        case Op::kCosh:
          r[k] = std::cosh(a);
          break;
        case Op::kTanh:
          r[k] = std::tanh(a);
          break;
        case Op::kExp:
          r[k] = std::exp(a);
          break;
        case Op::kLog:
          r[k] = std::log(a);
          break;
        case Op::kAbs:
          r[k] = std::abs(a);
          break;
      }
    }
  }

 private:
  enum class Op {
    kConst,
    kVar,
    kAdd,
    kMul,
    kPowInt,
    kPow,
    kSqrt,
    kSin,
    kCos,
    kTan,
    kAsin,
    kAcos,
    kAtan,
    kAtan2,
    kSinh,
    kCosh,
    kTanh,
    kExp,
    kLog,
    kAbs
  };
  struct Instr {
    Op op;
    int a = -1, b = -1, n = 0;
    double c = 0.0;
  };

  int emit(Instr in) {
    code_.push_back(in);
    return size() - 1;
  }
  int constant(double c) { return emit({Op::kConst, -1, -1, 0, c}); }

  int emit_for(const GiNaC::ex& e) {
    using GiNaC::is_a;
    if (is_a<GiNaC::numeric>(e)) {
      const GiNaC::numeric& v = GiNaC::ex_to<GiNaC::numeric>(e);
      // The parser refuses what is not real as it builds it (expression_parser.cpp, not_real);
      // this is the last guard, for a complex number that only simplification or a derivative
      // brings in.
      if (!v.is_real())
        throw ConfigError("constraint: the expression is not real (it evaluates to the complex "
                          "number " + print(e) + ")");
      return constant(v.to_double());
    }
    if (is_a<GiNaC::constant>(e)) return compile(e.evalf());
    if (is_a<GiNaC::symbol>(e)) {
      for (std::size_t k = 0; k < variables_.size(); ++k)
        if (e.is_equal(variables_[k])) return emit({Op::kVar, -1, -1, static_cast<int>(k), 0.0});
      throw ConfigError("constraint: unexpected symbol " + print(e));
    }
    if (is_a<GiNaC::add>(e) || is_a<GiNaC::mul>(e)) {
      const Op op = is_a<GiNaC::add>(e) ? Op::kAdd : Op::kMul;
      int r = compile(e.op(0));
      for (std::size_t i = 1; i < e.nops(); ++i) r = emit({op, r, compile(e.op(i))});
      return r;
    }
    if (is_a<GiNaC::power>(e)) {
      const int base = compile(e.op(0));
      const GiNaC::ex& exponent = e.op(1);
      if (is_a<GiNaC::numeric>(exponent)) {
        const GiNaC::numeric& v = GiNaC::ex_to<GiNaC::numeric>(exponent);
        if (v.is_integer()) return emit({Op::kPowInt, base, -1, v.to_int()});
        if (v.is_rational() && v.denom() == 2) {
          const int root = emit({Op::kSqrt, base});
          return v.numer() == 1 ? root : emit({Op::kPowInt, root, -1, v.numer().to_int()});
        }
      }
      return emit({Op::kPow, base, compile(exponent)});
    }
    if (is_a<GiNaC::function>(e)) {
      const std::string name = GiNaC::ex_to<GiNaC::function>(e).get_name();
      static const std::map<std::string, Op> unary = {
          {"sin", Op::kSin},   {"cos", Op::kCos},   {"tan", Op::kTan},   {"asin", Op::kAsin},
          {"acos", Op::kAcos}, {"atan", Op::kAtan}, {"sinh", Op::kSinh}, {"cosh", Op::kCosh},
          {"tanh", Op::kTanh}, {"exp", Op::kExp},   {"log", Op::kLog},   {"abs", Op::kAbs}};
      const auto u = unary.find(name);
      if (u != unary.end() && e.nops() == 1) return emit({u->second, compile(e.op(0))});
      if (name == "atan2" && e.nops() == 2)
        return emit({Op::kAtan2, compile(e.op(0)), compile(e.op(1))});
      throw ConfigError("constraint: function " + name + " (in " + print(e) +
                        ") has no numerical evaluation here (supported: " + supported_functions() +
                        ")");
    }
    throw ConfigError("constraint: cannot evaluate " + print(e));
  }

  std::vector<GiNaC::ex> variables_;
  std::vector<Instr> code_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> memo_;
};

// m, from the text, checked before the base class sees it (its message knows no expression).
int equation_count(const std::string& text, int dof) {
  const int m = static_cast<int>(split_parts(text).size());
  if (dof < 1 || dof > kMaxDof)
    throw ConfigError("constraint " + quoted(text) + ": need 1 to " + std::to_string(kMaxDof) +
                      " joints, got n = " + std::to_string(dof));
  if (m >= dof)
    throw ConfigError("constraint " + quoted(text) + ": m = " + std::to_string(m) +
                      " equations on n = " +
                      std::to_string(dof) + " joints leave no motion (need m < n)");
  return m;
}

}  // namespace

struct ExpressionConstraint::Impl {
  std::string text;
  std::vector<double> links;
  std::string chain;  // the serial chain whose tool point is x, y, z (empty: none)
  std::vector<std::string> expressions, psi_text, jacobian_text;
  Program program;
  std::vector<int> psi, jac, hess;  // registers: Ψ_i, J_ik (row-major), ∂²Ψ_i/∂θ_k∂θ_j
  int jacobian_end = 0;             // instructions needed for Ψ and J only

  explicit Impl(std::vector<GiNaC::ex> q) : program(std::move(q)) {}

  // Ψ, J and the second derivatives of the parsed equations in the joint angles q.
  void compile(const std::vector<GiNaC::ex>& equations, const std::vector<GiNaC::ex>& q,
               const Scanner& scanner) {
    const int m = static_cast<int>(equations.size()), n = static_cast<int>(q.size());
    // Ψ, then J, then the second derivatives (j ≥ k, by symmetry), so that a call without J̇ runs a
    // prefix of the program.
    std::vector<GiNaC::ex> dpsi(m * n);  // J, symbolic
    for (int i = 0; i < m; ++i) {
      bool depends = false;
      for (int k = 0; k < n; ++k) {
        dpsi[i * n + k] = equations[i].diff(GiNaC::ex_to<GiNaC::symbol>(q[k]));
        depends = depends || !dpsi[i * n + k].is_zero();
      }
      if (!depends)
        scanner.fail("equation " + std::to_string(i + 1) + " (" + expressions[i] +
                     ") does not depend on the joint angles");
      psi.push_back(program.compile(equations[i]));
      psi_text.push_back(print(equations[i]));
    }
    for (const GiNaC::ex& e : dpsi) {
      jac.push_back(program.compile(e));
      jacobian_text.push_back(print(e));
    }
    jacobian_end = program.size();
    hess.assign(m * n * n, -1);
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < n; ++k)
        for (int j = k; j < n; ++j) {
          const int r =
              program.compile(dpsi[i * n + k].diff(GiNaC::ex_to<GiNaC::symbol>(q[j])));
          hess[(i * n + k) * n + j] = hess[(i * n + j) * n + k] = r;
        }
  }
};

ExpressionConstraint::ExpressionConstraint(const std::string& text, int dof,
                                           std::vector<double> planar_links)
    : ExpressionConstraint(text, dof, std::move(planar_links), nullptr, "") {}

ExpressionConstraint::ExpressionConstraint(const std::string& text, const SerialChain& chain)
    : ExpressionConstraint(text, chain.model(), chain.name()) {}

ExpressionConstraint::ExpressionConstraint(const std::string& text,
                                           const ChainModel<double>& chain, const std::string& name)
    : ExpressionConstraint(text, chain.n, {}, &chain, name) {}

ExpressionConstraint::ExpressionConstraint(const std::string& text, int dof,
                                           std::vector<double> planar_links,
                                           const ChainModel<double>* chain,
                                           const std::string& chain_name)
    : Constraint(dof, equation_count(text, dof)) {
  const int n = dof;
  if (!planar_links.empty() && static_cast<int>(planar_links.size()) != n)
    throw ConfigError("constraint " + quoted(text) + ": planar chain needs " + std::to_string(n) +
                      " link lengths, got " + std::to_string(planar_links.size()));
  std::vector<GiNaC::ex> q;
  GiNaC::symtab table;
  std::vector<std::string> known;
  for (int k = 0; k < n; ++k) {
    const std::string qk = "q" + std::to_string(k + 1), tk = "theta" + std::to_string(k + 1);
    q.push_back(GiNaC::realsymbol(qk));
    table[qk] = table[tk] = q.back();
    known.push_back(qk);
    known.push_back(tk);
  }
  if (!planar_links.empty()) {
    GiNaC::ex x = 0, y = 0, angle = 0;
    for (int k = 0; k < n; ++k) {
      angle += q[k];
      x += GiNaC::numeric(planar_links[k]) * GiNaC::cos(angle);
      y += GiNaC::numeric(planar_links[k]) * GiNaC::sin(angle);
    }
    table["x"] = x;
    table["y"] = y;
    known.push_back("x");
    known.push_back("y");
  }
  if (chain) {
    const std::array<GiNaC::ex, 3> p = detail::tool_point(*chain, q);
    for (int a = 0; a < 3; ++a) {
      const std::string name(1, "xyz"[a]);
      table[name] = p[a];
      known.push_back(name);
    }
  }
  table["pi"] = table["Pi"] = GiNaC::Pi;
  known.push_back("pi");

  impl_ = std::make_unique<Impl>(q);
  impl_->text = text;
  impl_->links = std::move(planar_links);
  if (chain) impl_->chain = chain_name;
  const Scanner scanner("constraint " + quoted(text), known);
  std::vector<GiNaC::ex> psi;
  for (const auto& [part, offset] : split_parts(text)) {
    scanner.scan(part, offset);
    psi.push_back(parse_part(part, offset, table, scanner));
    const std::size_t b = part.find_first_not_of(" \t\n"), e = part.find_last_not_of(" \t\n");
    impl_->expressions.push_back(part.substr(b, e - b + 1));
  }
  try {
    impl_->compile(psi, q, scanner);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {  // GiNaC's (d/dq 0^q1 threw; the parser refuses 0^q1 now)
    const std::string what = e.what();
    scanner.fail("cannot differentiate: " + what.substr(0, what.find('\n')));
  }
}

ExpressionConstraint::~ExpressionConstraint() = default;

std::string ExpressionConstraint::describe() const {
  std::string s = "Psi = " + joined(impl_->expressions) + " (expression in the joint angles";
  if (!impl_->links.empty()) {
    std::ostringstream l;
    for (std::size_t k = 0; k < impl_->links.size(); ++k) l << (k ? ", " : "") << impl_->links[k];
    s += " and x, y of the planar chain with links [" + l.str() + "] m";
  }
  if (!impl_->chain.empty()) s += " and x, y, z of the tool point of " + impl_->chain;
  return s + ")";
}

const std::vector<std::string>& ExpressionConstraint::expressions() const {
  return impl_->expressions;
}
const std::vector<std::string>& ExpressionConstraint::psi_text() const { return impl_->psi_text; }
const std::vector<std::string>& ExpressionConstraint::jacobian_text() const {
  return impl_->jacobian_text;
}
int ExpressionConstraint::program_size() const { return impl_->program.size(); }

void ExpressionConstraint::DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out,
                                      bool with_dot) const {
  const int n = dof(), m = num_constraints();
  // Grows once per thread; an evaluation allocates nothing after the first.
  thread_local std::vector<double> registers;
  if (registers.size() < static_cast<std::size_t>(impl_->program.size()))
    registers.resize(impl_->program.size());
  double* r = registers.data();
  impl_->program.run(q.data(), r, with_dot ? impl_->program.size() : impl_->jacobian_end);
  for (int i = 0; i < m; ++i) {
    out.psi[i] = r[impl_->psi[i]];
    for (int k = 0; k < n; ++k) out.J(i, k) = r[impl_->jac[i * n + k]];
  }
  if (!with_dot) return;
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < n; ++k) {
      double s = 0.0;
      for (int j = 0; j < n; ++j) s += r[impl_->hess[(i * n + k) * n + j]] * qd[j];
      out.J_dot(i, k) = s;  // J̇ = Σ_j (∂J/∂θ_j) θ̇_j
    }
}

std::shared_ptr<ExpressionConstraint> make_expression_constraint(const std::string& text,
                                                                 const RobotModel& robot) {
  // The robot's maths through its visitor (maths_visitor.h): link lengths or the chain.
  struct Kinematics final : RobotMathsVisitor {
    std::vector<double> links;
    std::optional<ChainModel<double>> chain;
    bool supported = false;
    void visit(const Planar2Maths& maths, const ParamVec&) override {
      links = {maths.l1, maths.l2};
      supported = true;
    }
    void visit(const ChainModel<double>& m, const ParamVec&) override {
      chain = m;
      supported = true;
    }
    void unsupported(const RobotModel&) override {}
  } k;
  robot.accept(k);
  if (!k.supported)
    throw ConfigError("constraint " + quoted(text) + ": x, y, z are defined for the planar2 arm and "
                      "for serial chains; robot " + robot.name() + " is neither");
  if (k.chain)
    return std::make_shared<ExpressionConstraint>(text, *k.chain, robot.name());
  return std::make_shared<ExpressionConstraint>(text, robot.dof(), k.links);
}

double parse_angle(const std::string& text, const std::string& what) {
  const Scanner scanner(what + " " + quoted(text), {"pi"});
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw ConfigError(what + ": expected a number, got nothing");
  scanner.scan(text, 0);
  GiNaC::symtab table;
  table["pi"] = table["Pi"] = GiNaC::Pi;
  const GiNaC::ex v = parse_part(text, 0, table, scanner).evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(v) || !GiNaC::ex_to<GiNaC::numeric>(v).is_real())
    throw ConfigError(what + ": " + quoted(text) + " is not a real number");
  return GiNaC::ex_to<GiNaC::numeric>(v).to_double();
}

}  // namespace hinfcon::conditions
