#include "colav/sim/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <system_error>
#include <utility>

namespace colav::sim {
namespace fs = std::filesystem;

namespace {

/// Whether `path` names a file of the system's own (/dev/stdout, /dev/fd/1, /proc/self/fd/1):
/// written as it is, never replaced. Following /dev/stdout would find the file the shell
/// redirected to and replace it, which a `>>` redirection did not ask for.
bool systemFile(const fs::path& path) {
  const std::string text = path.lexically_normal().string();
  return text.starts_with("/dev/") || text.starts_with("/proc/");
}

std::string errnoText(int error) { return std::strerror(error); }

}  // namespace

Result<OutputTarget> OutputTarget::prepare(const fs::path& target, std::string_view what,
                                           WhenKilled killed) {
  OutputTarget out;
  out.target_ = target;
  out.what_ = std::string(what);
  const std::string named = out.what_ + " " + target.string();
  if (target.empty()) return Error{out.what_ + ": an empty file name"};
  std::error_code ec;
  fs::path final_path = target;
  if (!systemFile(target) && fs::is_symlink(target, ec)) {
    final_path = fs::canonical(target, ec);  // a dangling link: write where it points
    if (ec) final_path = fs::weakly_canonical(target, ec);
    if (ec) return Error{"cannot write " + named + ": " + ec.message()};
  }
  const fs::file_status status = fs::status(final_path, ec);
  if (fs::is_directory(status)) return Error{"cannot write " + named + ": it is a folder"};
  out.final_path_ = final_path;
  if (systemFile(target) || (fs::exists(status) && !fs::is_regular_file(status))) {
    out.write_path_ = target;  // a device or a pipe: written directly, its writes checked
    return out;
  }
  if (killed == WhenKilled::kWhatWasWritten) {
    // Created here only when not there: an existing file is never cut, and the check and the
    // creation are one step.
    const int fd = ::open(final_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      out.write_path_ = final_path;
      out.created_ = true;
      return out;
    }
    if (errno != EEXIST) return Error{"cannot write " + named + ": " + errnoText(errno)};
  }
  // A new name in the target's folder, so that the rename stays on one file system.
  static std::atomic<unsigned> counter{0};
  const fs::path folder = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
  for (int attempt = 0; attempt < 100; ++attempt) {
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "." + a string.
    std::string name(1, '.');
    name.append(final_path.filename().string()).append(".").append(std::to_string(::getpid()));
    name.append(".").append(std::to_string(counter++)).append(".tmp");
    const fs::path temporary = folder / name;
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST) continue;
      return Error{"cannot write " + named + ": " + errnoText(errno)};
    }
    ::close(fd);
    if (fs::is_regular_file(status)) {  // the replacement keeps the old file's permissions
      fs::permissions(temporary, status.permissions(), ec);
    }
    out.write_path_ = temporary;
    out.temporary_ = true;
    return out;
  }
  return Error{"cannot write " + named + ": no free temporary name beside it"};
}

OutputTarget::OutputTarget(OutputTarget&& other) noexcept
    : target_(std::move(other.target_)),
      final_path_(std::move(other.final_path_)),
      write_path_(std::move(other.write_path_)),
      what_(std::move(other.what_)),
      temporary_(std::exchange(other.temporary_, false)),
      created_(std::exchange(other.created_, false)) {}

OutputTarget& OutputTarget::operator=(OutputTarget&& other) noexcept {
  if (this != &other) {
    discard();
    target_ = std::move(other.target_);
    final_path_ = std::move(other.final_path_);
    write_path_ = std::move(other.write_path_);
    what_ = std::move(other.what_);
    temporary_ = std::exchange(other.temporary_, false);
    created_ = std::exchange(other.created_, false);
  }
  return *this;
}

OutputTarget::~OutputTarget() { discard(); }

Status OutputTarget::commit() {
  created_ = false;  // in place and complete: kept
  if (!temporary_) return {};
  std::error_code ec;
  fs::rename(write_path_, final_path_, ec);
  if (ec) {
    discard();
    return Error{"cannot write " + what_ + " " + target_.string() + ": " + ec.message()};
  }
  temporary_ = false;
  return {};
}

void OutputTarget::discard() {
  if (!temporary_ && !created_) return;
  std::error_code ec;
  fs::remove(write_path_, ec);
  temporary_ = created_ = false;
}

std::string OutputTarget::naming(std::string message) const {
  const std::string temporary = write_path_.string();
  if (temporary.empty() || !temporary_) return message;
  const std::string target = target_.string();
  for (size_t at = message.find(temporary); at != std::string::npos;
       at = message.find(temporary, at + target.size())) {
    message.replace(at, temporary.size(), target);
  }
  return message;
}

Result<OutputFile> OutputFile::open(const fs::path& path, std::string_view what,
                                    OutputTarget::WhenKilled killed) {
  OutputFile out;
  out.what_ = std::string(what);
  out.path_ = path;
  out.to_stdout_ = path == "-";
  if (out.to_stdout_) return out;
  auto target = OutputTarget::prepare(path, what, killed);
  if (!target) return target.error();
  out.target_ = std::move(target.value());
  out.file_.open(out.target_.writePath(), std::ios::binary | std::ios::trunc);
  if (!out.file_) return Error{"cannot write " + out.what_ + " " + path.string()};
  return out;
}

std::ostream& OutputFile::stream() { return to_stdout_ ? std::cout : file_; }

Status OutputFile::finish() {
  if (finished_) return {};
  finished_ = true;
  const Error failed{"cannot write " + what_ + " " + path_.string() +
                     (to_stdout_ ? "" : ": the writing failed (a full disk?)")};
  if (to_stdout_) {
    std::cout.flush();
    if (!std::cout) return failed;
    return {};
  }
  file_.flush();
  file_.close();  // a device's last buffered bytes are written here
  if (!file_) {
    target_.discard();
    return failed;
  }
  return {};
}

Status OutputFile::commit() {
  if (Status st = finish(); !st) return st;
  if (to_stdout_) return {};
  return target_.commit();
}

void OutputFile::discard() {
  if (to_stdout_) return;
  file_.close();
  target_.discard();
}

Status writeOutput(const fs::path& path, const std::string& text, std::string_view what) {
  auto out = OutputFile::open(path, what);
  if (!out) return out.error();
  out->stream() << text;
  return out->commit();
}

}  // namespace colav::sim
