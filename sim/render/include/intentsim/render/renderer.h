#pragma once
// The headless renderer: an offscreen OSMesa OpenGL context (software, llvmpipe; no display, no
// EGL, no GPU), the scene drawn with legacy lit OpenGL, overlays and text with cairo.
//
// A Renderer owns its context; it is not thread-safe (give each thread its own). Geometry (unit
// box, cylinder, sphere, floor tiles) lives in display lists built once per Renderer; a frame
// only sets transforms and colours.

#include <memory>
#include <string>

#include "intentsim/render/image.h"
#include "intentsim/render/snapshot.h"

namespace intentsim::render {

/// Draws snapshots into images.
class Renderer {
 public:
  /// Creates the OSMesa context (RGBA, 24-bit depth). Throws std::runtime_error when OSMesa
  /// cannot create it, std::invalid_argument on invalid options.
  explicit Renderer(const RenderOptions& options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderOptions& options() const;
  /// GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& gl_renderer() const;
  /// GL_VERSION of the context, e.g. "4.5 (Compatibility Profile) Mesa 22.3.6".
  const std::string& gl_version() const;

  /// Draws `snapshot` into `image` (resized to the snapshot's size; no allocation when it already
  /// has that size). The same snapshot gives the same pixels every time. Throws
  /// std::invalid_argument as ValidateSnapshot does.
  void Render(const Snapshot& snapshot, Image* image);
  /// Render into a new image.
  Image Render(const Snapshot& snapshot);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace intentsim::render
