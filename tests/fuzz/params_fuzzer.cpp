// The parameter-file reader under libFuzzer: any text gives parameters or an error, and
// parameters it gives write out (dumpParams) and read back to the same.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "colav/io/params_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto p = colav::io::parseParams(text, "fuzz.yaml");
  if (p) {
    const auto again = colav::io::parseParams(colav::io::dumpParams(p.value()), "dump.yaml");
    if (!again || !(again.value() == p.value())) std::abort();
  } else if (p.error().message.empty()) {
    std::abort();
  }
  return 0;
}
