#include "map_image.hpp"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace colav::sim {
namespace {

// Larger images are surely a mistake (and would need gigabytes of boxes).
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 28;

Error imageError(const std::filesystem::path& image, const std::string& what) {
  return Error{image.string() + ": " + what};
}

/// The header and pixel tokens of a PGM: numbers separated by whitespace and '#' comments.
class PgmReader {
 public:
  explicit PgmReader(const std::string& data) : data_(data) {}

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

  /// The next decimal number, or -1 when there is none (the end, or some other character).
  long long number() {
    if (!skipSpace()) return -1;
    long long v = -1;
    while (pos_ < data_.size() && std::isdigit(static_cast<unsigned char>(data_[pos_])) != 0) {
      v = (v < 0 ? 0 : v) * 10 + (data_[pos_] - '0');
      ++pos_;
      if (v > 1'000'000'000) return -1;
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
    quoted.append(data_, pos_, end - pos_);
    quoted += '\'';
    return quoted;
  }

  size_t& pos() { return pos_; }

 private:
  const std::string& data_;
  size_t pos_ = 0;
};

Result<OccupancyImage> readPgm(const std::filesystem::path& image, const std::string& data) {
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
      return imageError(image, std::string("PGM header: expected the ") + names[i] +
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
  if (count > kMaxPixels) {
    return imageError(image, "the image is too large (" + std::to_string(width) + " x " +
                                 std::to_string(height) + " pixels)");
  }

  OccupancyImage out;
  out.width = static_cast<int>(width);
  out.height = static_cast<int>(height);
  out.occupancy.resize(count);
  const auto scale = static_cast<double>(maxval);
  auto put = [&](size_t i, long long v) -> Status {
    if (v > maxval) {
      return imageError(image, "pixel " + std::to_string(i) + " has the value " +
                                   std::to_string(v) + ", above maxval " + std::to_string(maxval));
    }
    out.occupancy[i] = (scale - static_cast<double>(v)) / scale;
    return {};
  };

  if (binary) {
    // Exactly one whitespace character separates maxval from the raster.
    size_t pos = in.pos();
    if (pos >= data.size() || std::isspace(static_cast<unsigned char>(data[pos])) == 0) {
      return imageError(image, "PGM header: expected one whitespace character after maxval");
    }
    ++pos;
    const size_t bytes_per_pixel = maxval < 256 ? 1 : 2;
    const size_t available = (data.size() - pos) / bytes_per_pixel;
    if (available < count) {
      return imageError(image, "the pixel data ends after " + std::to_string(available) + " of " +
                                   std::to_string(count) + " pixels");
    }
    for (size_t i = 0; i < count; ++i) {
      const auto* p =
          reinterpret_cast<const unsigned char*>(data.data() + pos + i * bytes_per_pixel);
      const long long v = bytes_per_pixel == 1 ? p[0] : (p[0] << 8) | p[1];  // big-endian
      if (Status st = put(i, v); !st) return st.error();
    }
  } else {
    for (size_t i = 0; i < count; ++i) {
      const size_t at = in.pos();
      const long long v = in.number();
      if (v < 0) {
        in.pos() = at;
        const std::string got = in.token();
        if (got == "the end of the file") {
          return imageError(image, "the pixel data ends after " + std::to_string(i) + " of " +
                                       std::to_string(count) + " pixels");
        }
        return imageError(image,
                          "pixel " + std::to_string(i) + ": expected a whole number, got " + got);
      }
      if (Status st = put(i, v); !st) return st.error();
    }
  }
  return out;
}

Result<OccupancyImage> readPng(const std::filesystem::path& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, image.c_str()) == 0) {
    std::string why = png.message;
    png_image_free(&png);
    return imageError(image, "cannot read the PNG: " + why);
  }
  const std::uint64_t count = std::uint64_t{png.width} * std::uint64_t{png.height};
  if (png.width < 1 || png.height < 1 || count > kMaxPixels) {
    png_image_free(&png);
    return imageError(image, "the PNG is " + std::to_string(png.width) + " x " +
                                 std::to_string(png.height) + " pixels (too large or empty)");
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

Result<OccupancyImage> readOccupancyImage(const std::filesystem::path& image) {
  std::ifstream in(image, std::ios::binary);
  if (!in) return imageError(image, "cannot open the image file");
  if (std::filesystem::is_directory(image)) return imageError(image, "is a folder, not an image");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return imageError(image, "read error");
  static constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (data.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8,
                                     reinterpret_cast<const unsigned char*>(data.data()))) {
    data.clear();
    return readPng(image);
  }
  if (data.size() >= 2 && data[0] == 'P' && (data[1] == '2' || data[1] == '5')) {
    return readPgm(image, data);
  }
  if (data.size() >= 2 && data[0] == 'P' && data[1] >= '1' && data[1] <= '7') {
    return imageError(image, std::string("a P") + data[1] +
                                 " Netpbm image; expected a greyscale PGM (P2 or P5) or a PNG");
  }
  return imageError(image, "not a PGM (P2 or P5) or PNG image");
}

std::vector<Shape> occupiedBoxes(const OccupancyImage& image, const MapPlacement& placement) {
  std::vector<Shape> boxes;
  const double res = placement.resolution_m;
  const double c = std::cos(placement.origin.theta);
  const double s = std::sin(placement.origin.theta);
  const Vec2 origin = placement.origin.position();
  for (int row = 0; row < image.height; ++row) {
    const double y = (image.height - 1 - row + 0.5) * res;
    int col = 0;
    while (col < image.width) {
      if (!(image.at(col, row) > placement.occupied_thresh)) {
        ++col;
        continue;
      }
      const int first = col;
      while (col < image.width && image.at(col, row) > placement.occupied_thresh) ++col;
      const int run = col - first;  // pixels first .. col-1
      const double x = (first + 0.5 * run) * res;
      Shape box;
      box.kind = Shape::Kind::kBox;
      box.center = origin + Vec2(c * x - s * y, s * x + c * y);
      box.yaw = placement.origin.theta;
      box.half = Vec2(0.5 * run * res, 0.5 * res);
      boxes.push_back(box);
    }
  }
  return boxes;
}

}  // namespace colav::sim
