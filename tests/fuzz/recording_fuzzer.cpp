// The recording readers under libFuzzer: MCAP (io::readMcap), a colav recording's JSON messages
// (sim::readRecording), and readDriveLog, which tells a recording from a CARMEN log.
#include <cstdint>
#include <cstdlib>

#include "colav/io/mcap.hpp"
#include "colav/sim/recording.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const colav::fuzz::InputFile file(data, size);
  const auto mcap = colav::io::readMcap(file.path());
  const auto rec = colav::sim::readDriveLog(file.path());
  if (rec) {
    for (const auto& c : rec->cycles) {
      if (c.params_index < 0 || static_cast<std::size_t>(c.params_index) >= rec->params.size() ||
          c.frame.scan.ranges.size() != c.frame.scan.angles.size()) {
        std::abort();
      }
    }
  }
  (void)mcap;
  return 0;
}
