#pragma once

#include <filesystem>
#include <optional>

namespace colav::sim {

/// The installed data folder, <prefix>/share/colav beside the running program's <prefix>/bin,
/// when there is one (the program runs installed, not from a build).
[[nodiscard]] std::optional<std::filesystem::path> installedDataDir();

/// A file of colav's resources (`scenarios/office.yaml`, say): under $COLAV_DATA_DIR when that is
/// set, else the installed share/colav/ beside the running program when it is there, else the
/// source tree's resources/.
[[nodiscard]] std::filesystem::path resourceFile(const std::filesystem::path& relative);

/// The scenario the programs open when given none: an office floor, room to room.
[[nodiscard]] inline std::filesystem::path defaultScenario() {
  return resourceFile(std::filesystem::path("scenarios") / "office.yaml");
}

}  // namespace colav::sim
