// The map image reader (PGM, PNG) under libFuzzer, and the boxes it becomes: any bytes give an
// image within the pixel limit or an error.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "map_image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto image = colav::sim::decodeOccupancyImage(bytes, "fuzz.pgm");
  if (!image) return 0;
  const auto pixels = static_cast<std::uint64_t>(image->width) *
                      static_cast<std::uint64_t>(image->height);
  if (pixels > colav::sim::kMaxImagePixels || image->occupancy.size() != pixels) std::abort();
  const auto boxes = colav::sim::occupiedBoxes(image.value(), {}, colav::sim::kMaxShapes);
  if (boxes && boxes->size() > pixels) std::abort();
  return 0;
}
