#include "output_file.hpp"

#include <iostream>

namespace colav::sim {

Result<OutputFile> OutputFile::open(const std::string& path) {
  OutputFile out;
  out.path_ = path;
  out.to_stdout_ = path == "-";
  if (!out.to_stdout_) {
    out.file_.open(path, std::ios::binary);
    if (!out.file_) return Error{"cannot write " + path};
  }
  return out;
}

std::ostream& OutputFile::stream() { return to_stdout_ ? std::cout : file_; }

Status OutputFile::close() {
  stream().flush();
  if (!to_stdout_) file_.close();
  if (!stream()) return Error{"cannot write " + path_};
  return {};
}

Status writeOutput(const std::string& path, const std::string& text) {
  auto out = OutputFile::open(path);
  if (!out) return out.error();
  out->stream() << text;
  return out->close();
}

}  // namespace colav::sim
