#pragma once
// `intentsim render --video`: an episode clip with the snapshot overlays and a strip chart of
// the goals' scores under the scene.

#include <optional>
#include <string>

namespace intentsim::apps {

struct VideoRequest {
  std::string data, recording, model, scene, camera = "overview", out;
  int width = 640, height = 480;
  int fps = 30;
  std::optional<int> segment;   ///< a segment of the segmentation file (0-based)
  std::optional<int> from, to;  ///< or a frame range [from, to]
  int strip_px = 120;           ///< height of the strip chart under the scene
  bool labels = true;
  bool force = false;
  bool report = true;  ///< print the renderer and the result (the command)
};

/// Renders and encodes the clip into `out` (atomically; the container from its extension).
/// Returns the number of video frames. Throws std::invalid_argument on a bad request,
/// std::runtime_error when reading, rendering or writing fails.
int RenderVideo(const VideoRequest& request);

}  // namespace intentsim::apps
