#include "colav/sim/resources.hpp"

#include <cstdlib>
#include <system_error>

namespace colav::sim {

std::filesystem::path resourceFile(const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  // Asked for: $COLAV_DATA_DIR (data kept elsewhere, or the paths an installed copy will have).
  if (const char* dir = std::getenv("COLAV_DATA_DIR"); dir != nullptr && *dir != '\0') {
    return fs::path(dir) / relative;
  }
  std::error_code ec;
  // Installed: <prefix>/bin/<program> and <prefix>/share/colav/.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "colav" / relative;
    if (fs::is_regular_file(installed, ec)) return installed;
  }
  return fs::path(COLAV_RESOURCE_DIR) / relative;
}

}  // namespace colav::sim
