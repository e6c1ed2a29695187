#include "intercept/convert.h"

#include <cmath>

namespace restyle::intercept {

float halfToFloat(uint16_t h) {
  const uint32_t sign = h >> 15, exp = (h >> 10) & 0x1f, mant = h & 0x3ff;
  float v;
  if (exp == 0) v = std::ldexp(float(mant), -24);
  else if (exp == 31) v = mant ? NAN : INFINITY;
  else v = std::ldexp(float(mant | 0x400), int(exp) - 25);
  return sign ? -v : v;
}

}  // namespace restyle::intercept
