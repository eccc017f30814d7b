#pragma once
// Number formatting for generated MJCF. Load time only.

#include <cstdio>
#include <string>

namespace burrow::sim::internal {

// 17 significant digits read back as the same double, so the generated model carries exactly the
// values it was given (URDF figures, scenario parameters).
inline std::string MjcfNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

}  // namespace burrow::sim::internal
