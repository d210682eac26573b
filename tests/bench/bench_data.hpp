// Where colav-bench finds the shared benchmark data (BARN fields, the Intel CARMEN log, MovingAI
// maps): --data DIR, else $COLAV_SHARED_DIR, else the folder the build was configured with
// (-DCOLAV_SHARED_DIR). DIR is the folder that holds benchmarks/, as for the test suite.
#pragma once

#include <filesystem>
#include <string>

namespace colav::bench {

/// Uses `root` (the folder holding benchmarks/) from now on, as --data gives it.
void setDataRoot(const std::filesystem::path& root);

/// The benchmarks/ folder the data is read from (whether or not it is there).
[[nodiscard]] std::filesystem::path benchmarksDir();

/// Where benchmarksDir() came from: "--data", "$COLAV_SHARED_DIR" or "the build's default".
[[nodiscard]] std::string dataSource();

/// The message for a benchmark whose data file is missing: it names the file, the folder looked
/// in and where that came from, and how to give another.
[[nodiscard]] std::string missingData(const std::filesystem::path& file);

}  // namespace colav::bench
