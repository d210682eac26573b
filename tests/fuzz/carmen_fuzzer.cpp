// The CARMEN log reader under libFuzzer (plain or gzip), and its import as a recording.
#include <cstdint>
#include <cstdlib>

#include "colav/io/carmen_log.hpp"
#include "colav/sim/recording.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const colav::fuzz::InputFile file(data, size);
  const auto log = colav::io::readCarmenLog(file.path());
  if (log) {
    if (log->lasers.empty()) std::abort();  // a log without a scan is an error
    for (const auto& l : log->lasers) (void)colav::io::toScan(l);
  }
  const auto rec = colav::sim::importCarmen(file.path());
  if (rec.ok() != log.ok()) std::abort();
  return 0;
}
