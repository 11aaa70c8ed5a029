// Numbers as text for tables, reports and console lines.
#pragma once

#include <cstdio>
#include <string>

namespace monocap {

// `v` in fixed point with `digits` decimals, as printf's "%.*f" writes it
// ("3.14", "nan", "inf").
inline std::string Fixed(double v, int digits = 1) {
  char buffer[512];  // DBL_MAX in fixed point is 309 digits
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

}  // namespace monocap
