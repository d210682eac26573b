#include "map_image.hpp"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "colav/io/read_file.hpp"

namespace colav::sim {
namespace {

Error imageError(const std::string& image, const std::string& what) {
  return Error{image + ": " + what};
}

std::string tooLarge(std::uint64_t width, std::uint64_t height) {
  return "the image is " + std::to_string(width) + " x " + std::to_string(height) +
         " pixels, more than the " + std::to_string(kMaxImagePixels) +
         " (4096 x 4096) a map image may have";
}

/// The header and pixel tokens of a PGM: numbers separated by whitespace and '#' comments.
class PgmReader {
 public:
  explicit PgmReader(std::string_view data) : data_(data) {}

  /// Skips whitespace and comments; false at the end of the data.
  bool skipSpace() {
    while (pos_ < data_.size()) {
      const char c = data_[pos_];
      if (c == '#') {
        while (pos_ < data_.size() && data_[pos_] != '\n' && data_[pos_] != '\r') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c)) != 0) {
        ++pos_;
      } else {
        return true;
      }
    }
    return false;
  }

  /// The next decimal number, or -1 when there is none (the end, some other character, digits
  /// not followed by whitespace, a comment or the end: "1.5", or one over a billion).
  long long number() {
    if (!skipSpace()) return -1;
    long long v = -1;
    while (pos_ < data_.size() && std::isdigit(static_cast<unsigned char>(data_[pos_])) != 0) {
      v = (v < 0 ? 0 : v) * 10 + (data_[pos_] - '0');
      ++pos_;
      if (v > 1'000'000'000) return -1;
    }
    if (pos_ < data_.size() && data_[pos_] != '#' &&
        std::isspace(static_cast<unsigned char>(data_[pos_])) == 0) {
      return -1;
    }
    return v;
  }

  /// The next token's text, for messages.
  std::string token() {
    if (!skipSpace()) return "the end of the file";
    size_t end = pos_;
    while (end < data_.size() && end - pos_ < 16 &&
           std::isspace(static_cast<unsigned char>(data_[end])) == 0) {
      ++end;
    }
    std::string quoted(1, '\'');  // built by append: GCC 12 warns wrongly on "'" + s + "'"
    quoted.append(data_.substr(pos_, end - pos_));
    quoted += '\'';
    return quoted;
  }

  size_t& pos() { return pos_; }

 private:
  std::string_view data_;
  size_t pos_ = 0;
};

Result<OccupancyImage> readPgm(const std::string& image, std::string_view data) {
  const bool binary = data[1] == '5';
  PgmReader in(data);
  in.pos() = 2;
  const char* names[] = {"width", "height", "maxval"};
  long long header[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const size_t at = in.pos();
    header[i] = in.number();
    if (header[i] < 0) {
      in.pos() = at;
      in.skipSpace();
      return imageError(image, "at byte " + std::to_string(in.pos()) +
                                   ": PGM header: expected the " + names[i] +
                                   " (a whole number), got " + in.token());
    }
  }
  const long long width = header[0];
  const long long height = header[1];
  const long long maxval = header[2];
  if (width < 1 || height < 1) {
    return imageError(image, "PGM header: the image is " + std::to_string(width) + " x " +
                                 std::to_string(height) + " pixels (expected at least 1 x 1)");
  }
  if (maxval < 1 || maxval > 65535) {
    return imageError(image,
                      "PGM header: maxval " + std::to_string(maxval) + " is outside [1, 65535]");
  }
  const auto count = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  if (count > kMaxImagePixels) {
    return imageError(image, "PGM header: " + tooLarge(static_cast<std::uint64_t>(width),
                                                       static_cast<std::uint64_t>(height)));
  }

  // The pixels the data can hold, before anything is allocated for them: P5 one or two bytes
  // each, P2 at least a digit and a separator each.
  size_t raster = in.pos();
  if (binary) {
    // Exactly one whitespace character separates maxval from the raster.
    if (raster >= data.size() || std::isspace(static_cast<unsigned char>(data[raster])) == 0) {
      return imageError(image, "at byte " + std::to_string(raster) +
                                   ": PGM header: expected one whitespace character after maxval");
    }
    ++raster;
  }
  const size_t bytes_per_pixel = maxval < 256 ? 1 : 2;
  const std::uint64_t room = binary ? (data.size() - raster) / bytes_per_pixel
                                    : (data.size() - raster) / 2;
  if (room < count) {
    if (binary) {
      return imageError(image, "the pixel data ends after " + std::to_string(room) + " of " +
                                   std::to_string(count) + " pixels (at byte " +
                                   std::to_string(data.size()) + ")");
    }
    // P2: count the pixels there are for the message, without storing them.
    std::uint64_t n = 0;
    size_t at = in.pos();
    while (in.number() >= 0) {
      ++n;
      at = in.pos();
    }
    in.pos() = at;
    in.skipSpace();
    at = in.pos();
    if (at < data.size()) {
      return imageError(image, "at byte " + std::to_string(at) + ": pixel " + std::to_string(n) +
                                   ": expected a whole number, got " + in.token());
    }
    return imageError(image, "the pixel data ends after " + std::to_string(n) + " of " +
                                 std::to_string(count) + " pixels");
  }

  OccupancyImage out;
  out.width = static_cast<int>(width);
  out.height = static_cast<int>(height);
  out.occupancy.resize(count);
  const auto scale = static_cast<double>(maxval);
  auto put = [&](size_t i, long long v, size_t at) -> Status {
    if (v > maxval) {
      return imageError(image, "at byte " + std::to_string(at) + ": pixel " + std::to_string(i) +
                                   " has the value " + std::to_string(v) + ", above maxval " +
                                   std::to_string(maxval));
    }
    out.occupancy[i] = (scale - static_cast<double>(v)) / scale;
    return {};
  };

  size_t end = 0;  // where the data after the pixels starts
  if (binary) {
    for (size_t i = 0; i < count; ++i) {
      const size_t at = raster + i * bytes_per_pixel;
      const auto* p = reinterpret_cast<const unsigned char*>(data.data() + at);
      const long long v = bytes_per_pixel == 1 ? p[0] : (p[0] << 8) | p[1];  // big-endian
      if (Status st = put(i, v, at); !st) return st.error();
    }
    end = raster + count * bytes_per_pixel;
    // Whitespace may follow a raster (some writers end in a newline), nothing else.
    while (end < data.size() && std::isspace(static_cast<unsigned char>(data[end])) != 0) ++end;
  } else {
    for (size_t i = 0; i < count; ++i) {
      in.skipSpace();
      const size_t at = in.pos();
      const long long v = in.number();
      if (v < 0) {
        in.pos() = at;
        const std::string got = in.token();
        if (got == "the end of the file") {
          return imageError(image, "the pixel data ends after " + std::to_string(i) + " of " +
                                       std::to_string(count) + " pixels");
        }
        return imageError(image, "at byte " + std::to_string(at) + ": pixel " + std::to_string(i) +
                                     ": expected a whole number, got " + got);
      }
      if (Status st = put(i, v, at); !st) return st.error();
    }
    in.skipSpace();  // whitespace and comments may follow the pixels, nothing else
    end = in.pos();
  }
  if (end < data.size()) {
    return imageError(image, "at byte " + std::to_string(end) + ": " +
                                 std::to_string(data.size() - end) + " bytes after the " +
                                 std::to_string(count) +
                                 " pixels (a map image holds one image and nothing after it)");
  }
  return out;
}

Result<OccupancyImage> readPng(const std::string& image, std::string_view data) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&png, data.data(), data.size()) == 0) {
    std::string why = png.message;
    png_image_free(&png);
    return imageError(image, "cannot read the PNG: " + why);
  }
  // The header's size, before a pixel is decompressed.
  const std::uint64_t count = std::uint64_t{png.width} * std::uint64_t{png.height};
  if (png.width < 1 || png.height < 1 || count > kMaxImagePixels) {
    png_image_free(&png);
    return imageError(image, "PNG header: " + (count == 0 ? std::string("an empty image")
                                                          : tooLarge(png.width, png.height)));
  }
  OccupancyImage out;
  out.width = static_cast<int>(png.width);
  out.height = static_cast<int>(png.height);
  out.occupancy.resize(count);
  const bool sixteen_bit = (png.format & PNG_FORMAT_FLAG_LINEAR) != 0;
  bool done = false;
  if (sixteen_bit) {
    // 16-bit files are linear to libpng; read them so, with the alpha (premultiplied) to put
    // transparent pixels on white.
    png.format = PNG_FORMAT_LINEAR_Y_ALPHA;
    std::vector<png_uint_16> buf(2 * count);
    done = png_image_finish_read(&png, nullptr, buf.data(), 0, nullptr) != 0;
    for (size_t i = 0; done && i < count; ++i) {
      const double y_times_alpha = buf[2 * i];
      const double alpha = buf[2 * i + 1];
      out.occupancy[i] = (alpha - y_times_alpha) / 65535.0;  // 1 - (y*a + 1*(1-a))
    }
  } else {
    png.format = PNG_FORMAT_GRAY;
    // Without a background libpng composes transparent pixels onto the buffer: white, free.
    std::vector<png_byte> buf(count, 255);
    done = png_image_finish_read(&png, nullptr, buf.data(), 0, nullptr) != 0;
    for (size_t i = 0; done && i < count; ++i) {
      out.occupancy[i] = (255.0 - buf[i]) / 255.0;
    }
  }
  if (!done) {
    std::string why = png.message;
    png_image_free(&png);
    return imageError(image, "cannot read the PNG: " + why);
  }
  return out;
}

}  // namespace

Result<OccupancyImage> decodeOccupancyImage(std::string_view data, const std::string& name) {
  try {
    static constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (data.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8,
                                       reinterpret_cast<const unsigned char*>(data.data()))) {
      return readPng(name, data);
    }
    if (data.size() >= 2 && data[0] == 'P' && (data[1] == '2' || data[1] == '5')) {
      return readPgm(name, data);
    }
    if (data.size() >= 2 && data[0] == 'P' && data[1] >= '1' && data[1] <= '7') {
      return imageError(name, std::string("a P") + data[1] +
                                  " Netpbm image; expected a greyscale PGM (P2 or P5) or a PNG");
    }
    return imageError(name, data.empty() ? "an empty file, expected a PGM (P2 or P5) or PNG image"
                                         : "not a PGM (P2 or P5) or PNG image");
  } catch (const std::exception& e) {  // bad_alloc and the like: an error, never an abort
    return imageError(name, std::string("cannot read the image: ") + e.what());
  }
}

Result<OccupancyImage> readOccupancyImage(const std::filesystem::path& image) {
  Result<std::string> data = io::readRegularFile(image, "map image", io::kMaxImageBytes);
  if (!data) return data.error();
  return decodeOccupancyImage(data.value(), image.string());
}

Result<std::vector<Shape>> occupiedBoxes(const OccupancyImage& image,
                                         const MapPlacement& placement, std::size_t max_boxes) {
  const double res = placement.resolution_m;
  const double c = std::cos(placement.origin.theta);
  const double s = std::sin(placement.origin.theta);
  const Vec2 origin = placement.origin.position();
  // A run of occupied pixels, columns [first, end), from row `top` down to the current row.
  struct Run {
    int first, end, top;
  };
  std::vector<Shape> boxes;
  const auto close = [&](const Run& r, int bottom) {  // rows r.top .. bottom
    const double x = 0.5 * (r.first + r.end) * res;
    const double y = (image.height - 0.5 * (r.top + bottom + 1)) * res;
    Shape box;
    box.kind = Shape::Kind::kBox;
    box.center = origin + Vec2(c * x - s * y, s * x + c * y);
    box.yaw = placement.origin.theta;
    box.half = Vec2(0.5 * (r.end - r.first) * res, 0.5 * (bottom - r.top + 1) * res);
    boxes.push_back(box);
  };
  std::vector<Run> open, next;  // each sorted by column
  for (int row = 0; row <= image.height; ++row) {
    next.clear();
    size_t k = 0;  // the open runs before `col` that did not go on are closed as we pass them
    int col = 0;
    while (row < image.height && col < image.width) {
      if (!(image.at(col, row) > placement.occupied_thresh)) {
        ++col;
        continue;
      }
      const int first = col;
      while (col < image.width && image.at(col, row) > placement.occupied_thresh) ++col;
      while (k < open.size() && open[k].first < first) close(open[k++], row - 1);
      if (k < open.size() && open[k].first == first && open[k].end == col) {
        next.push_back(open[k++]);  // the same columns as the run above: it grows down
      } else {
        next.push_back({first, col, row});
      }
    }
    while (k < open.size()) close(open[k++], row - 1);
    std::swap(open, next);
    if (boxes.size() + open.size() > max_boxes) {
      return Error{"the occupied pixels make more than " + std::to_string(max_boxes) +
                   " boxes (by row " + std::to_string(row) + " of " +
                   std::to_string(image.height) + ")"};
    }
  }
  return boxes;
}

}  // namespace colav::sim
