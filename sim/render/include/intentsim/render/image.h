#pragma once
// An 8-bit RGB image in memory, PNG output and contact sheets.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace intentsim::render {

/// An 8-bit RGB image, rows top to bottom, three bytes (r, g, b) per pixel.
struct Image {
  int width_px = 0;
  int height_px = 0;
  /// width_px * height_px * 3 bytes; row y starts at byte 3 * width_px * y.
  std::vector<std::uint8_t> rgb;

  /// An image of the given size filled with one colour (r, g, b in [0, 255]).
  static Image Filled(int width_px, int height_px, const Eigen::Vector3i& rgb);
  bool empty() const { return width_px == 0 || height_px == 0; }
  /// Colour (r, g, b in [0, 255]) of pixel (x, y), y counted from the top. Throws
  /// std::out_of_range naming the pixel and the image size when outside.
  Eigen::Vector3i Pixel(int x, int y) const;
};

/// The image as PNG bytes (8-bit RGB, no metadata, so equal images give equal bytes).
/// Throws std::invalid_argument on an empty image or a buffer of the wrong size.
std::string EncodePng(const Image& image);
/// Writes the image as PNG to `path` (overwritten). Throws std::runtime_error naming the path
/// when it cannot be written, std::invalid_argument as EncodePng.
void WritePng(const Image& image, const std::string& path);
/// Reads an 8-bit PNG (RGB or RGBA; alpha is dropped). Throws std::runtime_error naming the path
/// when the file is missing or not such a PNG.
Image ReadPng(const std::string& path);

/// Layout of a contact sheet.
struct ContactSheetOptions {
  int columns = 4;      ///< tiles per row, >= 1
  int gap_px = 6;       ///< space between and around tiles, >= 0
  int caption_px = 18;  ///< height of the caption strip under each tile (0 = no captions)
  Eigen::Vector3i background = Eigen::Vector3i(255, 255, 255);  ///< 0..255 each
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Tiles in a grid, row by row, each with its caption below it (captions may be empty or fewer
/// than the tiles). All tiles must have the same size. Throws std::invalid_argument when there
/// are no tiles, a tile is empty, or the sizes differ (naming the tile and both sizes).
Image ContactSheet(const std::vector<Image>& tiles, const std::vector<std::string>& captions,
                   const ContactSheetOptions& options = {});

}  // namespace intentsim::render
