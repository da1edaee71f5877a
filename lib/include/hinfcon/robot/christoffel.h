#pragma once
// Generic Coriolis matrix in Christoffel form from a templated mass-matrix functor, with ∂M/∂θ
// by automatic differentiation (ceres::Jet):
//   C_ij = Σ_k ½ (∂M_ij/∂θ_k + ∂M_ik/∂θ_j − ∂M_jk/∂θ_i) θ̇_k,
// so that Ṁ − 2C is skew symmetric (Property 2). The functor has the signature
//   template <class T> void operator()(const T* q, T* M) const;   // M row-major N×N
#include <ceres/jet.h>

namespace hinfcon {

template <int N, class MassFunctor>
void christoffel_coriolis(const MassFunctor& mass, const double* q, const double* qd, double* C) {
  using Jet = ceres::Jet<double, N>;
  Jet qj[N];
  for (int k = 0; k < N; ++k) qj[k] = Jet(q[k], k);
  Jet M[N * N];
  mass(qj, M);
  // dM[(i*N + j)*N + k] = ∂M_ij/∂θ_k
  auto dM = [&](int i, int j, int k) { return M[i * N + j].v[k]; };
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      double c = 0.0;
      for (int k = 0; k < N; ++k)
        c += 0.5 * (dM(i, j, k) + dM(i, k, j) - dM(j, k, i)) * qd[k];
      C[i * N + j] = c;
    }
}

}  // namespace hinfcon
