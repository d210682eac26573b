#include "colav/io/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace colav::io {
namespace {

/// Closes a file descriptor on every way out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_;
};

std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "is a folder";
  if (S_ISFIFO(mode)) return "is a named pipe (FIFO)";
  if (S_ISCHR(mode)) return "is a character device";
  if (S_ISBLK(mode)) return "is a block device";
  if (S_ISSOCK(mode)) return "is a socket";
  return "is not a regular file";
}

Error notRegular(const std::filesystem::path& path, mode_t mode, std::string_view what) {
  return Error{path.string() + ": " + kindOf(mode) + ", expected a " + std::string(what) +
               " (a regular file)"};
}

Error systemError(const std::filesystem::path& path, std::string_view doing,
                  std::string_view what, int err) {
  return Error{path.string() + ": cannot " + std::string(doing) + " the " + std::string(what) +
               ": " + std::strerror(err)};
}

Error tooLarge(const std::filesystem::path& path, std::uintmax_t size, std::string_view what,
               std::uintmax_t max_bytes) {
  return Error{path.string() + ": is " + std::to_string(size) + " bytes, more than the " +
               bytesText(max_bytes) + " a " + std::string(what) + " may have"};
}

}  // namespace

std::string bytesText(std::uintmax_t bytes) {
  if (bytes >= 1024 * kMiB && bytes % (1024 * kMiB) == 0) {
    return std::to_string(bytes / (1024 * kMiB)) + " GiB";
  }
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= 1024 && bytes % 1024 == 0) return std::to_string(bytes / 1024) + " KiB";
  return std::to_string(bytes) + " bytes";
}

Status checkRegularFile(const std::filesystem::path& path, std::string_view what) {
  if (path.empty()) return Error{"an empty path, expected a " + std::string(what)};
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return systemError(path, "open", what, errno);
  if (!S_ISREG(st.st_mode)) return notRegular(path, st.st_mode, what);
  return {};
}

Result<std::string> readRegularFile(const std::filesystem::path& path, std::string_view what,
                                    std::uintmax_t max_bytes) {
  if (path.empty()) return Error{"an empty path, expected a " + std::string(what)};
  // O_NONBLOCK: opening a named pipe does not wait for a writer; what it is is checked on the
  // open descriptor, so the file looked at is the file read.
  const Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) return systemError(path, "open", what, errno);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return systemError(path, "look at", what, errno);
  if (!S_ISREG(st.st_mode)) return notRegular(path, st.st_mode, what);
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) return tooLarge(path, size, what, max_bytes);
  std::string data(static_cast<size_t>(size), '\0');
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::read(fd.get(), data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return systemError(path, "read", what, errno);
    if (n == 0) break;  // shrunk while read
    done += static_cast<size_t>(n);
  }
  data.resize(done);
  return data;
}

}  // namespace colav::io
