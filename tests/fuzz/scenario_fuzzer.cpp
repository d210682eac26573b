// The scenario reader under libFuzzer: any text gives a scenario or an error, never a crash. A
// scenario it gives is within the limits, and the world built from it (Bullet's tree, which
// obstacles beyond ~1e19 m once corrupted) answers rays and footprints.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "colav/sim/scenario.hpp"
#include "colav/core/geometry.hpp"
#include "colav/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto s = colav::sim::parseScenario(text, "fuzz.yaml", "");
  if (!s) {
    if (s.error().message.empty()) std::abort();
    return 0;
  }
  std::size_t shapes = 0;
  for (const auto& o : s->obstacles) shapes += o.shapes.size();
  if (shapes > colav::sim::kMaxShapes || s->laser.beams > colav::sim::kMaxLaserBeams ||
      !(s->laser.rate_hz <= colav::sim::kMaxLaserRate_hz) ||
      !(s->duration_s <= colav::sim::kMaxDuration_s)) {
    std::abort();
  }
  colav::sim::World world(s->obstacles);
  const colav::core::Pose2 start = s->robot.start;
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4;
    (void)world.castRay(start.position(), {std::cos(a), std::sin(a)}, s->laser.max_range_m);
  }
  const colav::core::Footprint fp = s->robot.footprint();
  (void)world.clearance(fp, start, 1.0);
  world.setTime(s->duration_s);
  (void)world.contains(start.position());
  return 0;
}
