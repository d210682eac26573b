#pragma once

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <string_view>

#include "colav/core/result.hpp"

namespace colav::sim {

/// Where a program writes one of its outputs (a report, a trace, a CSV, a recording) so that a
/// run that fails loses nothing: a regular file (or one not there yet) is written to a temporary
/// file beside it and renamed over it by commit(), so until then the old file is untouched and a
/// failed run leaves it as it was. A target that is not a regular file (/dev/stdout, /dev/full,
/// a pipe) cannot be replaced by a rename and is written directly. A symbolic link is followed:
/// the file it names is replaced, not the link.
class OutputTarget {
 public:
  /// What a program killed mid-run (SIGKILL: no chance to clean up) leaves of this output.
  enum class WhenKilled {
    kNothing,  ///< a temporary file beside the target; the target as it was
    /// A new target (none there yet) is written in place, so that a recording of a drive cut
    /// short still reads under the name asked for; an existing one is replaced only at the
    /// end, as with kNothing. A run that fails removes what it wrote.
    kWhatWasWritten,
  };

  /// Prepares writing `target`: an empty path, a folder, or a folder it cannot create a file in
  /// is an error naming `what` ("the trace") and the path.
  [[nodiscard]] static Result<OutputTarget> prepare(const std::filesystem::path& target,
                                                    std::string_view what,
                                                    WhenKilled killed = WhenKilled::kNothing);

  OutputTarget() = default;
  OutputTarget(OutputTarget&& other) noexcept;
  OutputTarget& operator=(OutputTarget&& other) noexcept;
  OutputTarget(const OutputTarget&) = delete;
  OutputTarget& operator=(const OutputTarget&) = delete;
  /// Removes the temporary file unless commit() renamed it.
  ~OutputTarget();

  /// The file to write: the temporary one, or the target itself when written in place.
  [[nodiscard]] const std::filesystem::path& writePath() const { return write_path_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// Renames the temporary file over the target (nothing to do for a target written in place).
  [[nodiscard]] Status commit();
  /// Removes the temporary file (or the new target written in place): the target stays as it
  /// was.
  void discard();
  /// `message` (a writer's error) with the temporary file's name replaced by the target's: a
  /// person asked for the target and never saw the other.
  [[nodiscard]] std::string naming(std::string message) const;

 private:
  std::filesystem::path target_;      ///< as given, for messages
  std::filesystem::path final_path_;  ///< the file the rename replaces (a link followed)
  std::filesystem::path write_path_;
  std::string what_;
  bool temporary_ = false;  ///< write_path_ is a temporary file still to be renamed or removed
  bool created_ = false;    ///< write_path_ is a new target written in place, removed on discard
};

/// A text output (--report, --csv, --output, --trace), or the standard output when the name is
/// "-": every program names, writes and checks its outputs alike. Nothing reaches the target
/// until commit(), which also checks that every byte was written (a full disk is an error).
class OutputFile {
 public:
  /// Opens `path` for writing ("-": standard output); the error names `what` and the file.
  [[nodiscard]] static Result<OutputFile> open(
      const std::filesystem::path& path, std::string_view what = "the output",
      OutputTarget::WhenKilled killed = OutputTarget::WhenKilled::kNothing);
  [[nodiscard]] std::ostream& stream();
  [[nodiscard]] bool toStdout() const { return to_stdout_; }
  /// Flushes and checks that everything written reached the file (a full disk shows here),
  /// without putting it in place yet: a program with several outputs finishes them all before
  /// it commits any, so a failed write leaves every target as it was.
  [[nodiscard]] Status finish();
  /// finish() unless done, then puts the file in place.
  [[nodiscard]] Status commit();
  /// Drops what was written: the target stays as it was (the destructor does the same).
  void discard();

 private:
  std::string what_;
  std::filesystem::path path_;
  bool to_stdout_ = false;
  bool finished_ = false;
  OutputTarget target_;
  std::ofstream file_;
};

/// Writes `text` to `path` ("-": standard output) at once, through OutputFile.
[[nodiscard]] Status writeOutput(const std::filesystem::path& path, const std::string& text,
                                 std::string_view what = "the output");

}  // namespace colav::sim
