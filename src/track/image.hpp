// SPDX-License-Identifier: MIT
/// @file Grayscale camera frames: 8- or 16-bit PNG (libpng) and TIFF, single or multi-page
/// (libtiff), read from files or memory, and 16-bit PNG writing for the synthetic camera. Any
/// unreadable, truncated, colour or unsupported-depth input raises IoError naming the file and
/// what was expected.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace granshock::track {

struct Image {
  int width = 0, height = 0;
  int bits = 16;              ///< 8 or 16 (the stored depth)
  std::vector<float> pixels;  ///< row-major, value in counts
  /// PNG text chunks (tEXt: keyword, value), written and read; granshock render records
  /// "granshock:frame_interval_s" and "granshock:time_s" in each frame
  std::vector<std::pair<std::string, std::string>> text;
  /// The value of text chunk `key`, or "" when the frame has none.
  std::string text_value(const std::string& key) const {
    for (const auto& [k, v] : text)
      if (k == key) return v;
    return {};
  }
  float at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// Every page of a PNG or TIFF held in memory (`name` is used in messages).
std::vector<Image> decode_image(const std::uint8_t* data, std::size_t size,
                                const std::string& name);
/// Every page of a PNG or TIFF file.
std::vector<Image> read_image(const std::filesystem::path& path);
/// Write a 16-bit (or 8-bit) grayscale PNG; values are rounded and clamped to the depth.
void write_png(const std::filesystem::path& path, const Image& img);

/// Frame files from arguments: directories (their .png/.tif/.tiff files, sorted by name), glob
/// patterns, or files. IoError if nothing matches.
std::vector<std::filesystem::path> expand_frame_args(const std::vector<std::string>& args);

}  // namespace granshock::track
