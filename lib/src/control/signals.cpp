#include "hinfcon/control/signals.h"

namespace hinfcon {

void reference_signals(const Partition& P, const DesiredState& d, const Vec& q, const Vec& qd,
                       double Lambda, Vec& theta_err, Vec& qr1, Vec& ar1, Vec& s) {
  const int r = static_cast<int>(P.independent.size());
  theta_err = q - d.theta;  // (23), (24)
  qr1.resize(r);
  ar1.resize(r);
  s.resize(r);
  for (int j = 0; j < r; ++j) {
    const int k = P.independent[j];
    qr1[j] = d.theta_dot[k] - Lambda * theta_err[k];                // (25)
    ar1[j] = d.theta_ddot[k] - Lambda * (qd[k] - d.theta_dot[k]);  // NOTES (33)
    s[j] = qd[k] - qr1[j];                                          // (27)
  }
}

}  // namespace hinfcon
