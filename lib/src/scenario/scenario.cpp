#include "hinfcon/scenario/scenario.h"

#include "hinfcon/common/io.h"

namespace hinfcon {

std::string Scenario::hash() const { return fnv1a_hex(text); }  // FNV-1a 64 of the text

}  // namespace hinfcon
