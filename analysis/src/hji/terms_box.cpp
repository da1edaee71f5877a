// hji_terms.h's templates on intervals and on the Dual<Interval, kDirs> of the planar arm's
// mean-value form (compiled with -frounding-math -fno-builtin-sqrt, interval.h).
#include "terms_impl.h"

namespace hinfcon::hji {

HINFCON_HJI_INSTANTIATE(Interval)
HINFCON_HJI_INSTANTIATE(DualI)

}  // namespace hinfcon::hji
