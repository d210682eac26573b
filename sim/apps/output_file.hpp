#pragma once

#include <fstream>
#include <ostream>
#include <string>

#include "colav/core/result.hpp"

namespace colav::sim {

/// A file a program was asked to write (--report, --csv, --output), or its standard output when
/// the name is "-": every subcommand treats the name alike and checks the writing the same way.
class OutputFile {
 public:
  /// Opens `path` for writing ("-": standard output); the error names the file.
  [[nodiscard]] static Result<OutputFile> open(const std::string& path);
  [[nodiscard]] std::ostream& stream();
  [[nodiscard]] bool toStdout() const { return to_stdout_; }
  /// Flushes, and checks that everything written reached the file (a full disk shows here).
  [[nodiscard]] Status close();

 private:
  std::string path_;
  bool to_stdout_ = false;
  std::ofstream file_;
};

/// Writes `text` to `path` ("-": standard output) at once.
[[nodiscard]] Status writeOutput(const std::string& path, const std::string& text);

}  // namespace colav::sim
