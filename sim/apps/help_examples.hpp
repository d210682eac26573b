#pragma once

#include <filesystem>
#include <string>

#include "colav/sim/resources.hpp"

namespace colav::sim {

/// A resource file as the programs find it (installed share/colav/, or the source tree's
/// resources/), for the examples in --help: they then work from any folder.
[[nodiscard]] inline std::string exampleResource(const std::filesystem::path& relative) {
  return resourceFile(relative).string();
}

/// The folder of the scenario suite, found the same way.
[[nodiscard]] inline std::string exampleScenarioFolder() {
  return resourceFile(std::filesystem::path("scenarios") / "office.yaml").parent_path().string();
}

}  // namespace colav::sim
