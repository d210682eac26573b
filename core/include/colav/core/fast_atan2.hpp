#pragma once

#include <array>
#include <cmath>

namespace colav::core {

/// atan(j / 8) for j = 0..8, the anchors of atan2Near.
inline const std::array<double, 9> kAtanEighths = [] {
  std::array<double, 9> t{};
  for (int j = 0; j <= 8; ++j) t[static_cast<size_t>(j)] = std::atan(j / 8.0);
  return t;
}();

/// atan2(y, x) for finite (x, y) not both near zero, within 1e-14 rad (std::atan2 is a libm call
/// that costs about ten times this). With t = min / max of |x|, |y| in [0, 1] and c = j / 8 the
/// nearest eighth, atan(t) = atan(c) + atan(u), u = (t - c) / (1 + t c), |u| <= 1/16; atan(u)'s
/// series to u^11 leaves less than u^13 / 13 < 1e-16; the rest are a few roundings of values
/// below 4.
[[nodiscard]] inline double atan2Near(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool steep = ay > ax;
  const double t = steep ? ax / ay : ay / ax;
  const int j = static_cast<int>(t * 8.0 + 0.5);
  const double c = j * 0.125;
  const double u = (t - c) / (1.0 + t * c), u2 = u * u;
  const double series =
      u * (1.0 + u2 * (-1.0 / 3 + u2 * (1.0 / 5 + u2 * (-1.0 / 7 +
                                                           u2 * (1.0 / 9 + u2 * (-1.0 / 11))))));
  double a = kAtanEighths[static_cast<size_t>(j)] + series;
  if (steep) a = M_PI_2 - a;
  if (x < 0) a = M_PI - a;
  return y < 0 ? -a : a;
}

}  // namespace colav::core
