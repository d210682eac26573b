#include "colav/sim/resources.hpp"

#include <cstdlib>
#include <system_error>

namespace colav::sim {

std::optional<std::filesystem::path> installedDataDir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  fs::path dir = exe.parent_path().parent_path() / "share" / "colav";
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

std::filesystem::path resourceFile(const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  // Asked for: $COLAV_DATA_DIR (data kept elsewhere, or the paths an installed copy will have).
  if (const char* dir = std::getenv("COLAV_DATA_DIR"); dir != nullptr && *dir != '\0') {
    return fs::path(dir) / relative;
  }
  if (const auto installed = installedDataDir()) {
    std::error_code ec;
    if (fs::is_regular_file(*installed / relative, ec)) return *installed / relative;
  }
  return fs::path(COLAV_RESOURCE_DIR) / relative;
}

}  // namespace colav::sim
