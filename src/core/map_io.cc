#include "core/map_io.h"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"

namespace fs = std::filesystem;

namespace carbench::core {
namespace {

struct GreyImage {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // row 0 at the top
};

std::string readAll(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open", file));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Refuses an image larger than a map may be, before anything is allocated for it.
void checkImageSize(const std::string& file, long long width, long long height) {
  if (width * height > kMaxMapCells) {
    throw ConfigError(fmt::format("{}: a {}x{} image has more than the {} cells a map may hold", file, width, height,
                                  kMaxMapCells));
  }
}

// PGM P5 (binary) or P2 (ASCII), maxval <= 255 or 16-bit (scaled down).
GreyImage readPgm(const std::string& file) {
  const std::string text = readAll(file);
  std::size_t pos = 0;
  auto skipSpaceAndComments = [&] {
    while (pos < text.size()) {
      if (std::isspace(static_cast<unsigned char>(text[pos]))) {
        ++pos;
      } else if (text[pos] == '#') {
        while (pos < text.size() && text[pos] != '\n') ++pos;
      } else {
        break;
      }
    }
  };
  auto readInt = [&](const char* what) {
    skipSpaceAndComments();
    const std::size_t start = pos;
    long long value = 0;
    while (pos < text.size() && std::isdigit(static_cast<unsigned char>(text[pos]))) {
      value = std::min(10 * value + (text[pos] - '0'), 1LL << 40);  // saturates: too large either way
      ++pos;
    }
    if (start == pos) throw ConfigError(fmt::format("{}: malformed PGM header (expected {})", file, what));
    if (value > std::numeric_limits<int>::max()) {
      throw ConfigError(fmt::format("{}: PGM {} {} is too large", file, what, text.substr(start, std::min<std::size_t>(pos - start, 24))));
    }
    return static_cast<int>(value);
  };
  if (text.size() < 2 || text[0] != 'P' || (text[1] != '5' && text[1] != '2')) {
    throw ConfigError(fmt::format("{}: not a PGM image (expected magic P5 or P2)", file));
  }
  const bool binary = text[1] == '5';
  pos = 2;
  GreyImage img;
  img.width = readInt("width");
  img.height = readInt("height");
  const int maxval = readInt("maxval");
  if (img.width <= 0 || img.height <= 0 || maxval <= 0 || maxval > 65535) {
    throw ConfigError(fmt::format("{}: bad PGM size {}x{} or maxval {}", file, img.width, img.height, maxval));
  }
  checkImageSize(file, img.width, img.height);
  const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
  const std::size_t bytes = maxval > 255 ? 2 : 1;
  if (binary) {
    ++pos;  // the single whitespace after maxval
    if (text.size() < pos + n * bytes) {
      throw ConfigError(fmt::format("{}: PGM data truncated ({} bytes, expected {})", file, text.size() - std::min(pos, text.size()), n * bytes));
    }
  }
  img.pixels.resize(n);
  if (binary) {
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned v = bytes == 1 ? static_cast<unsigned char>(text[pos + i])
                                    : (static_cast<unsigned char>(text[pos + 2 * i]) << 8) |
                                          static_cast<unsigned char>(text[pos + 2 * i + 1]);
      img.pixels[i] = static_cast<unsigned char>(std::lround(255.0 * v / maxval));
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const int v = readInt("pixel value");
      img.pixels[i] = static_cast<unsigned char>(std::lround(255.0 * std::min(v, maxval) / maxval));
    }
  }
  return img;
}

GreyImage readPngGrey(const std::string& file) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, file.c_str())) {
    throw ConfigError(fmt::format("{}: cannot read PNG: {}", file, image.message));
  }
  image.format = PNG_FORMAT_GRAY;
  GreyImage img;
  img.width = static_cast<int>(image.width);
  img.height = static_cast<int>(image.height);
  try {
    checkImageSize(file, image.width, image.height);
  } catch (const ConfigError&) {
    png_image_free(&image);
    throw;
  }
  img.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, img.pixels.data(), 0, nullptr)) {
    std::string msg = image.message;
    png_image_free(&image);
    throw ConfigError(fmt::format("{}: cannot decode PNG: {}", file, msg));
  }
  return img;
}

template <class T>
T yamlValue(const YAML::Node& root, const std::string& key, const std::string& file, bool required, T fallback) {
  const YAML::Node n = root[key];
  if (!n) {
    if (required) throw ConfigError(fmt::format("{}: missing key '{}'", file, key));
    return fallback;
  }
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(fmt::format("{}: key '{}' has the wrong type", file, key));
  }
}

unsigned char cellGrey(std::int8_t v) {
  if (v < 0) return 205;
  if (v >= 65) return 0;
  if (v <= 19) return 254;
  return 205;
}

}  // namespace

OccupancyGrid readMapYaml(const std::string& yaml_file, MapFileInfo* info_out) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(fmt::format("{}: cannot open", yaml_file));
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: line {}: {}", yaml_file, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) throw ConfigError(fmt::format("{}: expected a map_server YAML mapping", yaml_file));
  MapFileInfo info;
  info.image = yamlValue<std::string>(root, "image", yaml_file, true, "");
  const double resolution = yamlValue<double>(root, "resolution", yaml_file, true, 0.0);
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw ConfigError(fmt::format("{}: key 'resolution' must be > 0 (m per cell), got {}", yaml_file, resolution));
  }
  const std::vector<double> origin = yamlValue<std::vector<double>>(root, "origin", yaml_file, true, {});
  if (origin.size() != 3 || !std::all_of(origin.begin(), origin.end(), [](double v) { return std::isfinite(v); })) {
    throw ConfigError(fmt::format("{}: key 'origin' must be [x, y, yaw], three finite numbers (m, m, rad)", yaml_file));
  }
  info.negate = yamlValue<int>(root, "negate", yaml_file, false, 0) != 0;
  info.occupied_thresh = yamlValue<double>(root, "occupied_thresh", yaml_file, false, 0.65);
  info.free_thresh = yamlValue<double>(root, "free_thresh", yaml_file, false, 0.196);
  if (!(info.free_thresh >= 0 && info.free_thresh < info.occupied_thresh && info.occupied_thresh <= 1)) {
    throw ConfigError(fmt::format("{}: need 0 <= free_thresh < occupied_thresh <= 1 (got {} and {})", yaml_file,
                                  info.free_thresh, info.occupied_thresh));
  }
  const std::string mode = yamlValue<std::string>(root, "mode", yaml_file, false, "trinary");
  if (mode != "trinary") {
    throw ConfigError(fmt::format("{}: key 'mode' '{}' is not supported (allowed: trinary)", yaml_file, mode));
  }
  fs::path image_path = info.image;
  if (image_path.is_relative()) image_path = fs::path(yaml_file).parent_path() / image_path;
  if (!core::pathExists(image_path)) {
    throw ConfigError(fmt::format("{}: key 'image': file {} does not exist", yaml_file, image_path.string()));
  }
  const std::string ext = image_path.extension().string();
  GreyImage img = (ext == ".png" || ext == ".PNG") ? readPngGrey(image_path.string()) : readPgm(image_path.string());

  OccupancyGrid grid(img.width, img.height, resolution, Pose2{origin[0], origin[1], origin[2]});
  for (int row = 0; row < img.height; ++row) {
    for (int col = 0; col < img.width; ++col) {
      const double pixel = img.pixels[static_cast<std::size_t>(row) * img.width + col];
      const double p = info.negate ? pixel / 255.0 : (255.0 - pixel) / 255.0;
      std::int8_t v = OccupancyGrid::kUnknown;
      if (p > info.occupied_thresh) v = OccupancyGrid::kOccupied;
      else if (p < info.free_thresh) v = OccupancyGrid::kFree;
      grid.at(col, img.height - 1 - row) = v;
    }
  }
  if (info_out) *info_out = info;
  return grid;
}

void writeMapYaml(const OccupancyGrid& grid, const std::string& base) {
  if (grid.width <= 0 || grid.height <= 0) throw ConfigError(fmt::format("{}: cannot write an empty map", base));
  std::string pgm = fmt::format("P5\n# CREATOR: carbench {:.3f} m/pix\n{} {}\n255\n", grid.resolution, grid.width,
                                grid.height);
  const std::size_t header = pgm.size();
  pgm.resize(header + static_cast<std::size_t>(grid.width) * grid.height);
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      pgm[header + static_cast<std::size_t>(row) * grid.width + col] =
          static_cast<char>(cellGrey(grid.at(col, grid.height - 1 - row)));
    }
  }
  const std::string image = fs::path(base).filename().string() + ".pgm";
  writeFileAtomic(base + ".pgm", pgm);
  writeFileAtomic(base + ".yaml",
                  fmt::format("image: {}\nmode: trinary\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
                              image, grid.resolution, grid.origin.x, grid.origin.y, grid.origin.yaw));
}

void writePng(const std::string& file, int width, int height, int channels, const unsigned char* pixels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3 && channels != 4)) {
    throw ConfigError(fmt::format("{}: bad PNG size {}x{}x{}", file, width, height, channels));
  }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = channels == 1 ? PNG_FORMAT_GRAY : channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_RGBA;
  const std::string tmp = file + ".tmp";
  if (!png_image_write_to_file(&image, tmp.c_str(), 0, pixels, 0, nullptr)) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw ConfigError(fmt::format("{}: cannot write PNG: {}", file, image.message));
  }
  fs::rename(tmp, file);
}

void writeGridPng(const OccupancyGrid& grid, const std::string& file, int scale) {
  scale = std::max(scale, 1);
  const int w = grid.width * scale, h = grid.height * scale;
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) px[static_cast<std::size_t>(y) * w + x] = cellGrey(grid.at(x / scale, grid.height - 1 - y / scale));
  }
  writePng(file, w, h, 1, px.data());
}

}  // namespace carbench::core
