// hji_terms.h's templates on the Dual<Interval, kWideDirs> of a general arm's mean-value form
// (compiled with -frounding-math -fno-builtin-sqrt, interval.h).
#include "terms_impl.h"

namespace hinfcon::hji {

HINFCON_HJI_INSTANTIATE(DualIW)

}  // namespace hinfcon::hji
