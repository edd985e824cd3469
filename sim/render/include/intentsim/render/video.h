#pragma once
// Video files of rendered frames (FFmpeg's libavcodec and libavformat), and the strip chart of
// the goals' scores that videos show under the scene.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "intentsim/render/image.h"

namespace intentsim::render {

/// The container of a video path from its extension: "mp4" (.mp4) or "webm" (.webm). Throws
/// std::invalid_argument naming the path for any other extension.
std::string VideoContainer(const std::string& path);

/// How a video is encoded.
struct VideoOptions {
  std::string container = "mp4";  ///< "mp4" (H.264, else MPEG-4 part 2) or "webm" (VP9, else VP8)
  int fps = 30;                   ///< frames per second, 1..240
  /// Constant quality: x264's and VPx's CRF (0-51 / 0-63, lower is better); MPEG-4 part 2 uses
  /// the quantiser crf / 6 + 1 (2-31).
  int crf = 18;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Encodes frames into a video file. Frames are encoded on a thread of the writer's own while
/// the caller draws the next one (at most two frames wait). The output is bit-exact: the same
/// frames give the same bytes. Throws std::runtime_error naming the path and FFmpeg's reason
/// when the file cannot be opened or written, std::invalid_argument for odd or out-of-range
/// sizes (the codecs need even sides, at most 8192).
class VideoWriter {
 public:
  VideoWriter(const std::string& path, int width_px, int height_px, const VideoOptions& options);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Queues one frame (width_px x height_px, RGB). Rethrows an error of the encoding thread.
  void Add(Image frame);
  /// Encodes what is queued, flushes the encoder and writes the trailer. Rethrows an error of
  /// the encoding thread. Without Finish the file is incomplete (the destructor only stops).
  void Finish();
  /// The encoder in use, e.g. "libx264" or "mpeg4".
  const std::string& codec() const;
  int frames_added() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The goals' scores over a clip, drawn as a strip chart under each video frame.
struct ScoreStrip {
  /// scores[i][g]: goal g's score at the clip's i-th frame, in [0, 1].
  std::vector<Eigen::VectorXd> scores;
  std::vector<std::string> names;        ///< goal names (goal order)
  std::vector<Eigen::Vector3d> colours;  ///< goal colours, 0..1 (goal order)
  int true_goal = -1;                    ///< the grasped goal (drawn thicker), -1 = none
  /// Seconds to the grasp at the clip's first and last frame (the axis); the grasp itself is
  /// marked where it falls inside.
  double first_sec = 0.0, last_sec = 0.0;
  int height_px = 120;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// `frame` with the strip chart below it: every goal's score over the clip, a cursor at the
/// clip's frame `index`, the grasp marked. The result is frame.height_px + strip.height_px
/// high. Throws std::invalid_argument when `index` is outside the scores or the strip invalid.
Image WithScoreStrip(const Image& frame, const ScoreStrip& strip, int index);

}  // namespace intentsim::render
