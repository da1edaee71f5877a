// hji_terms.h's templates on doubles and on the Dual<double, ·> of the mean-value form's
// gradient. Compiled with -frounding-math -fno-builtin-sqrt like every HJI source.
#include "terms_impl.h"

namespace hinfcon::hji {

HINFCON_HJI_INSTANTIATE(double)
HINFCON_HJI_INSTANTIATE(DualD)
HINFCON_HJI_INSTANTIATE(DualDW)

void storage_gradient(const HjiModel& md, const double* th, const double* s, const double* m,
                      double* grad) {
  const int n = md.n;
  VecN<double> q(n), e(n), sv(n), mv(n);
  for (int i = 0; i < n; ++i) {
    q[i] = th[i];
    sv[i] = s[i];
    mv[i] = m[i];
  }
  for (int k = 0; k < n; ++k) {  // ∂V0/∂θ_k: the rate of V0 along θ̇ = e_k
    e.setZero();
    e[k] = 1.0;
    grad[k] = detail::storage_rate(md, q, e, sv);
  }
  MatN<double> M;
  detail::mass_matrix(md, q.data(), M);
  VecN<double> Vs, Vm;
  detail::storage_state_gradient(md, M, sv, mv, Vs, Vm);
  for (int i = 0; i < n; ++i) {
    grad[n + i] = Vs[i];
    grad[2 * n + i] = Vm[i];
  }
}

}  // namespace hinfcon::hji
