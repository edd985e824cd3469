#pragma once
// Private cairo helpers: Image <-> cairo surfaces, fonts and text.

#include <cairo.h>

#include <Eigen/Core>
#include <memory>
#include <string>

#include "intentsim/render/image.h"

namespace intentsim::render::internal {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

/// A new RGB24 surface; throws std::runtime_error when cairo cannot allocate it.
SurfacePtr MakeSurface(int width_px, int height_px);
/// A drawing context on `surface`, with the project's font (DejaVu Sans) selected.
ContextPtr MakeContext(cairo_surface_t* surface);
/// Copies an RGB24 surface into `image` (resized).
void SurfaceToImage(cairo_surface_t* surface, Image* image);
/// Copies `image` into an RGB24 surface of the same size.
void ImageToSurface(const Image& image, cairo_surface_t* surface);

void SetColour(cairo_t* cr, const Eigen::Vector3d& rgb, double alpha = 1.0);
/// Text extents width in pixels at the current font.
double TextWidth(cairo_t* cr, const std::string& text);
/// Draws text with its left baseline at (x, y).
void DrawText(cairo_t* cr, double x, double y, const std::string& text);
/// Draws text on a translucent box of colour `halo` so it reads on any background.
void DrawHaloText(cairo_t* cr, double x, double y, const std::string& text,
                  const Eigen::Vector3d& fill, const Eigen::Vector3d& halo);

}  // namespace intentsim::render::internal
