#include "intentsim/render/image.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "cairo_util.h"

namespace intentsim::render {
namespace {

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

Image Image::Filled(int width_px, int height_px, const Eigen::Vector3i& rgb) {
  if (width_px < 0 || height_px < 0) {
    throw std::invalid_argument("Image::Filled: size " + Size(width_px, height_px) +
                                " must not be negative");
  }
  Image image;
  image.width_px = width_px;
  image.height_px = height_px;
  image.rgb.resize(static_cast<size_t>(width_px) * height_px * 3);
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    for (int c = 0; c < 3; ++c) image.rgb[i + c] = static_cast<std::uint8_t>(rgb[c]);
  }
  return image;
}

Eigen::Vector3i Image::Pixel(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_px || y >= height_px) {
    throw std::out_of_range("Image::Pixel(" + std::to_string(x) + ", " + std::to_string(y) +
                            ") is outside the " + Size(width_px, height_px) + " image");
  }
  const std::uint8_t* p = rgb.data() + (static_cast<size_t>(y) * width_px + x) * 3;
  return Eigen::Vector3i(p[0], p[1], p[2]);
}

std::string EncodePng(const Image& image) {
  if (image.empty()) {
    throw std::invalid_argument("EncodePng: the image is empty (" +
                                Size(image.width_px, image.height_px) + ")");
  }
  if (image.rgb.size() != static_cast<size_t>(image.width_px) * image.height_px * 3) {
    throw std::invalid_argument(
        "EncodePng: a " + Size(image.width_px, image.height_px) + " image needs " +
        std::to_string(static_cast<size_t>(image.width_px) * image.height_px * 3) +
        " bytes, the buffer has " + std::to_string(image.rgb.size()));
  }
  internal::SurfacePtr surface = internal::MakeSurface(image.width_px, image.height_px);
  internal::ImageToSurface(image, surface.get());
  std::string bytes;
  const cairo_status_t status =
      cairo_surface_write_to_png_stream(surface.get(), AppendToString, &bytes);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(std::string("EncodePng: cairo failed: ") +
                             cairo_status_to_string(status));
  }
  return bytes;
}

void WritePng(const Image& image, const std::string& path) {
  const std::string bytes = EncodePng(image);
  // stdio rather than a stream, for the cause (errno) of a failed write: disk full, file size
  // limit, no permission.
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    throw std::runtime_error("WritePng: cannot create " + path + ": " + std::strerror(errno) +
                             "; check that the folder exists and is writable");
  }
  const bool wrote =
      std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0;
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    throw std::runtime_error("WritePng: cannot write " + path + ": " +
                             std::strerror(wrote ? errno : write_errno) +
                             " (disk full or over the file size limit?)");
  }
}

Image ReadPng(const std::string& path) {
  internal::SurfacePtr png(cairo_image_surface_create_from_png(path.c_str()));
  const cairo_status_t status = cairo_surface_status(png.get());
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("ReadPng: cannot read " + path + ": " +
                             cairo_status_to_string(status));
  }
  const int w = cairo_image_surface_get_width(png.get());
  const int h = cairo_image_surface_get_height(png.get());
  // Paint onto an opaque RGB24 surface (drops alpha; un-premultiplies nothing for opaque PNGs).
  internal::SurfacePtr rgb = internal::MakeSurface(w, h);
  internal::ContextPtr cr = internal::MakeContext(rgb.get());
  cairo_set_source_surface(cr.get(), png.get(), 0, 0);
  cairo_set_operator(cr.get(), CAIRO_OPERATOR_SOURCE);
  cairo_paint(cr.get());
  Image image;
  internal::SurfaceToImage(rgb.get(), &image);
  return image;
}

void ContactSheetOptions::Validate() const {
  if (columns < 1) {
    throw std::invalid_argument("ContactSheetOptions::columns = " + std::to_string(columns) +
                                ". Violated constraint: columns >= 1");
  }
  if (gap_px < 0 || caption_px < 0) {
    throw std::invalid_argument("ContactSheetOptions::gap_px = " + std::to_string(gap_px) +
                                ", caption_px = " + std::to_string(caption_px) +
                                ". Violated constraint: both >= 0");
  }
  if ((background.array() < 0).any() || (background.array() > 255).any()) {
    throw std::invalid_argument("ContactSheetOptions::background must be in [0, 255]");
  }
}

Image ContactSheet(const std::vector<Image>& tiles, const std::vector<std::string>& captions,
                   const ContactSheetOptions& options) {
  options.Validate();
  if (tiles.empty()) throw std::invalid_argument("ContactSheet: no tiles to arrange");
  const int tile_w = tiles[0].width_px;
  const int tile_h = tiles[0].height_px;
  for (size_t i = 0; i < tiles.size(); ++i) {
    if (tiles[i].empty()) {
      throw std::invalid_argument("ContactSheet: tile " + std::to_string(i) + " is empty");
    }
    if (tiles[i].width_px != tile_w || tiles[i].height_px != tile_h) {
      throw std::invalid_argument("ContactSheet: tile " + std::to_string(i) + " is " +
                                  Size(tiles[i].width_px, tiles[i].height_px) + ", tile 0 is " +
                                  Size(tile_w, tile_h) + "; all tiles must have one size");
    }
  }
  const int n = static_cast<int>(tiles.size());
  const int columns = std::min(options.columns, n);
  const int rows = (n + columns - 1) / columns;
  const int cell_w = tile_w + options.gap_px;
  const int cell_h = tile_h + options.caption_px + options.gap_px;
  const int width = columns * cell_w + options.gap_px;
  const int height = rows * cell_h + options.gap_px;
  Image sheet = Image::Filled(width, height, options.background);
  for (int i = 0; i < n; ++i) {
    const int x0 = options.gap_px + (i % columns) * cell_w;
    const int y0 = options.gap_px + (i / columns) * cell_h;
    for (int y = 0; y < tile_h; ++y) {
      std::copy_n(tiles[i].rgb.data() + static_cast<size_t>(y) * tile_w * 3, tile_w * 3,
                  sheet.rgb.data() + (static_cast<size_t>(y0 + y) * width + x0) * 3);
    }
  }
  if (options.caption_px > 0 && !captions.empty()) {
    internal::SurfacePtr surface = internal::MakeSurface(width, height);
    internal::ImageToSurface(sheet, surface.get());
    internal::ContextPtr cr = internal::MakeContext(surface.get());
    const double font_px = std::max(6.0, 0.72 * options.caption_px);
    cairo_set_font_size(cr.get(), font_px);
    const Eigen::Vector3d bg = options.background.cast<double>() / 255.0;
    const Eigen::Vector3d ink =
        bg.sum() > 1.5 ? Eigen::Vector3d(0.1, 0.1, 0.1) : Eigen::Vector3d(0.95, 0.95, 0.95);
    internal::SetColour(cr.get(), ink);
    for (int i = 0; i < n && i < static_cast<int>(captions.size()); ++i) {
      const int x0 = options.gap_px + (i % columns) * cell_w;
      const int y0 = options.gap_px + (i / columns) * cell_h + tile_h;
      cairo_save(cr.get());
      cairo_rectangle(cr.get(), x0, y0, tile_w, options.caption_px);
      cairo_clip(cr.get());
      internal::DrawText(cr.get(), x0 + 2, y0 + 0.5 * options.caption_px + 0.35 * font_px,
                         captions[i]);
      cairo_restore(cr.get());
    }
    internal::SurfaceToImage(surface.get(), &sheet);
  }
  return sheet;
}

}  // namespace intentsim::render
