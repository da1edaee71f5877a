#pragma once
// How an analysis reaches a robot's templated maths without knowing its concrete type:
// RobotModel::accept(visitor) calls the visit for the maths the robot is written in.
//
// Why a visitor and not virtual functions per scalar type. A virtual function cannot be a
// template, so the alternative is one virtual M, C, Ω1 … per scalar (double, Interval,
// Dual<Interval, 9>, nested Duals) on every robot. Those would instantiate Boost.Interval code in
// lib/'s translation units, which are not compiled with -frounding-math -fno-builtin-sqrt (under
// optimisation the enclosures then come out too narrow, TOOLCHAIN.md); lib/ would depend on the
// analyses' scalar types; and every new scalar would touch every robot. The visitor hands over
// the constant templated description instead, and the analysis instantiates it on its own
// scalars in its own (suitably compiled) translation units. The set of maths is closed here: a
// new kind is a new visit, and every visitor stops compiling until it says what to do with it.
#include "hinfcon/common/types.h"

namespace hinfcon {

class RobotModel;
struct Planar2Maths;
template <class T>
struct ChainModel;

class RobotMathsVisitor {
 public:
  virtual ~RobotMathsVisitor() = default;
  // The two-link planar arm (planar2.h) with its true Φ1 (8).
  virtual void visit(const Planar2Maths& maths, const ParamVec& phi) = 0;
  // A serial chain of revolute joints (chain_dynamics.h) with its true Φ1 (8), 10 per link.
  virtual void visit(const ChainModel<double>& chain, const ParamVec& phi) = 0;
  // A robot without templated maths (BaseParameterModel): say what is supported.
  virtual void unsupported(const RobotModel& robot) = 0;
};

}  // namespace hinfcon
