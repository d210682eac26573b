#include "colav/sim/live_teleop.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace colav::sim {

bool LiveTeleop::take(const std::string& topic, const std::string& json) {
  if (topic != kTopic) return false;
  const auto j = nlohmann::json::parse(json, nullptr, false);
  const auto number = [&j](const char* part, const char* axis) -> std::optional<double> {
    if (!j.is_object() || !j.contains(part) || !j[part].is_object()) return std::nullopt;
    const auto it = j[part].find(axis);
    if (it == j[part].end()) return 0.0;  // an axis left out is 0
    if (!it->is_number() || !std::isfinite(it->get<double>())) return std::nullopt;
    return it->get<double>();
  };
  const auto v = number("linear", "x"), omega = number("angular", "z");
  if (!v || !omega) return false;  // not a Twist: ignored
  std::lock_guard<std::mutex> lock(mutex_);
  v_ = *v;
  omega_ = *omega;
  when_ = std::chrono::steady_clock::now();
  fresh_ = true;
  return true;
}

std::optional<TeleopInput> LiveTeleop::poll(const core::Params& params) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!fresh_) return std::nullopt;
  const double age =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - when_).count();
  if (age > kHoldS) {
    fresh_ = false;
    return TeleopInput{};  // the Twists stopped: the robot stops
  }
  return TeleopInput{std::clamp(v_ / params.max_v_mps, -1.0, 1.0),
                     std::clamp(omega_ / params.max_omega_radps, -1.0, 1.0), true};
}

}  // namespace colav::sim
