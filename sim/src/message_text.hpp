#pragma once

#include <cstdio>
#include <string>

namespace colav::sim {

/// A duration in a message: "2.0", not std::to_string's "2.000000".
inline std::string secondsText(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", s);
  return text;
}

}  // namespace colav::sim
