// The MovingAI readers (.map and .scen) under libFuzzer: the same bytes as both.
#include <cstdint>
#include <cstdlib>

#include "colav/io/movingai.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const colav::fuzz::InputFile file(data, size);
  if (const auto map = colav::io::readMovingAiMap(file.path())) {
    const auto cells = static_cast<std::size_t>(map->width) * static_cast<std::size_t>(map->height);
    if (map->blocked.size() != cells || cells > size) std::abort();
    (void)colav::io::toGrid(map.value());
  }
  (void)colav::io::readMovingAiScen(file.path());
  return 0;
}
