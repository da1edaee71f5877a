#pragma once
// Sizes and Eigen types shared by the whole library.
//
// Vectors and matrices whose size is the number of joints n, of constraints m or of rigid-body
// parameters p are dynamic-size with a compile-time maximum: they live on the stack, so no model
// or right-hand-side evaluation ever allocates on the heap, and one code path serves any arm up to
// kMaxDof joints.
#include <Eigen/Core>

namespace hinfcon {

inline constexpr int kMaxDof = 7;             // joints n
inline constexpr int kMaxConstraints = 6;     // holonomic constraints m (< n)
inline constexpr int kMaxParams = 10 * kMaxDof;  // rigid-body parameters p (10 per link)

inline constexpr double kPi = 3.14159265358979323846;

template <class T>
using VecN = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
template <class T>
using MatN = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
template <class T>
using VecM = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxConstraints, 1>;
template <class T>
using MatMN = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxConstraints, kMaxDof>;
template <class T>
using MatM = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxConstraints, kMaxConstraints>;
template <class T>
using MatNM = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxConstraints>;
template <class T>
using VecP = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
template <class T>
using MatPN = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxDof>;

using Vec = VecN<double>;
using Mat = MatN<double>;
using VecC = VecM<double>;    // constraint-sized
using MatC = MatM<double>;
using MatCN = MatMN<double>;  // m x n, e.g. J
using MatNC = MatNM<double>;  // n x m, e.g. J^T
using ParamVec = VecP<double>;
using Regressor = MatPN<double>;  // p x n: Omega1 in (8)
using Vec3 = Eigen::Vector3d;

}  // namespace hinfcon
