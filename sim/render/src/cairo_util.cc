#include "cairo_util.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace intentsim::render::internal {

SurfacePtr MakeSurface(int width_px, int height_px) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(
        "cairo: cannot create a " + std::to_string(width_px) + "x" + std::to_string(height_px) +
        " image surface: " + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  return surface;
}

ContextPtr MakeContext(cairo_surface_t* surface) {
  ContextPtr cr(cairo_create(surface));
  cairo_select_font_face(cr.get(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         CAIRO_FONT_WEIGHT_NORMAL);
  // Grey-scale antialiasing and no hinting: the same pixels on every machine with the font.
  cairo_font_options_t* font = cairo_font_options_create();
  cairo_font_options_set_antialias(font, CAIRO_ANTIALIAS_GRAY);
  cairo_font_options_set_hint_style(font, CAIRO_HINT_STYLE_NONE);
  cairo_font_options_set_hint_metrics(font, CAIRO_HINT_METRICS_OFF);
  cairo_set_font_options(cr.get(), font);
  cairo_font_options_destroy(font);
  return cr;
}

void SurfaceToImage(cairo_surface_t* surface, Image* image) {
  cairo_surface_flush(surface);
  const int w = cairo_image_surface_get_width(surface);
  const int h = cairo_image_surface_get_height(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const unsigned char* data = cairo_image_surface_get_data(surface);
  image->width_px = w;
  image->height_px = h;
  image->rgb.resize(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    std::uint8_t* out = image->rgb.data() + static_cast<size_t>(y) * w * 3;
    for (int x = 0; x < w; ++x) {
      const std::uint32_t p = row[x];
      out[3 * x + 0] = static_cast<std::uint8_t>((p >> 16) & 0xff);
      out[3 * x + 1] = static_cast<std::uint8_t>((p >> 8) & 0xff);
      out[3 * x + 2] = static_cast<std::uint8_t>(p & 0xff);
    }
  }
}

void ImageToSurface(const Image& image, cairo_surface_t* surface) {
  cairo_surface_flush(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  for (int y = 0; y < image.height_px; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    const std::uint8_t* in = image.rgb.data() + static_cast<size_t>(y) * image.width_px * 3;
    for (int x = 0; x < image.width_px; ++x) {
      row[x] = 0xff000000u | (std::uint32_t{in[3 * x]} << 16) |
               (std::uint32_t{in[3 * x + 1]} << 8) | std::uint32_t{in[3 * x + 2]};
    }
  }
  cairo_surface_mark_dirty(surface);
}

void SetColour(cairo_t* cr, const Eigen::Vector3d& rgb, double alpha) {
  cairo_set_source_rgba(cr, rgb.x(), rgb.y(), rgb.z(), alpha);
}

double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

void DrawText(cairo_t* cr, double x, double y, const std::string& text) {
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
}

void DrawHaloText(cairo_t* cr, double x, double y, const std::string& text,
                  const Eigen::Vector3d& fill, const Eigen::Vector3d& halo) {
  // A translucent box behind the text: as readable as a stroked outline and much cheaper.
  cairo_font_extents_t font;
  cairo_font_extents(cr, &font);
  cairo_rectangle(cr, x - 2.0, y - font.ascent, TextWidth(cr, text) + 4.0,
                  font.ascent + font.descent);
  SetColour(cr, halo, 0.72);
  cairo_fill(cr);
  SetColour(cr, fill);
  DrawText(cr, x, y, text);
}

}  // namespace intentsim::render::internal
