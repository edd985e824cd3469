// The strip chart of the goals' scores under a video frame (video.h).
#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "cairo_util.h"
#include "intentsim/render/video.h"

namespace intentsim::render {
namespace {

constexpr double kMarginPx = 8.0;
constexpr double kAxisLabelPx = 14.0;

}  // namespace

void ScoreStrip::Validate() const {
  if (scores.empty()) throw std::invalid_argument("ScoreStrip::scores is empty");
  const Eigen::Index goals = scores.front().size();
  for (size_t i = 0; i < scores.size(); ++i) {
    if (scores[i].size() != goals) {
      throw std::invalid_argument("ScoreStrip::scores[" + std::to_string(i) + "] has " +
                                  std::to_string(scores[i].size()) + " goals, scores[0] " +
                                  std::to_string(goals));
    }
  }
  if (static_cast<Eigen::Index>(colours.size()) != goals ||
      static_cast<Eigen::Index>(names.size()) != goals) {
    throw std::invalid_argument("ScoreStrip: " + std::to_string(colours.size()) + " colours and " +
                                std::to_string(names.size()) + " names for " +
                                std::to_string(goals) + " goals");
  }
  if (true_goal < -1 || true_goal >= goals) {
    throw std::invalid_argument("ScoreStrip::true_goal = " + std::to_string(true_goal) +
                                ". Violated constraint: -1 <= true_goal < goals");
  }
  if (height_px < 40 || height_px > 2000) {
    throw std::invalid_argument("ScoreStrip::height_px = " + std::to_string(height_px) +
                                ". Violated constraint: 40 <= height_px <= 2000");
  }
}

Image WithScoreStrip(const Image& frame, const ScoreStrip& strip, int index) {
  strip.Validate();
  const int n = static_cast<int>(strip.scores.size());
  if (index < 0 || index >= n) {
    throw std::invalid_argument("WithScoreStrip: index " + std::to_string(index) +
                                " is outside the clip's " + std::to_string(n) + " frames");
  }
  const int w = frame.width_px, h = frame.height_px + strip.height_px;
  internal::SurfacePtr surface = internal::MakeSurface(w, h);
  internal::ContextPtr cr = internal::MakeContext(surface.get());
  cairo_t* c = cr.get();
  internal::SetColour(c, Eigen::Vector3d(1, 1, 1));
  cairo_paint(c);

  // The plot area: time along x (seconds to the grasp), score 0..1 up.
  const double x0 = kMarginPx, x1 = w - kMarginPx;
  const double y0 = frame.height_px + kMarginPx;
  const double y1 = h - kMarginPx - kAxisLabelPx;
  const auto x_of = [&](int i) {
    return n == 1 ? x0 : x0 + (x1 - x0) * static_cast<double>(i) / (n - 1);
  };
  const auto y_of = [&](double s) { return y1 - (y1 - y0) * std::clamp(s, 0.0, 1.0); };
  internal::SetColour(c, Eigen::Vector3d(0.85, 0.85, 0.85));
  cairo_set_line_width(c, 1.0);
  cairo_rectangle(c, x0, y0, x1 - x0, y1 - y0);
  cairo_stroke(c);
  // The grasp (0 s), where it falls in the clip.
  const double span = strip.last_sec - strip.first_sec;
  if (span > 0 && strip.first_sec <= 0.0 && strip.last_sec >= 0.0) {
    const double xg = x0 + (x1 - x0) * (-strip.first_sec) / span;
    internal::SetColour(c, Eigen::Vector3d(0.0, 0.75, 0.2));
    cairo_move_to(c, xg, y0);
    cairo_line_to(c, xg, y1);
    cairo_stroke(c);
  }
  const Eigen::Index goals = strip.scores.front().size();
  for (Eigen::Index g = 0; g < goals; ++g) {
    if (g == strip.true_goal) continue;  // drawn last, on top
    internal::SetColour(c, strip.colours[static_cast<size_t>(g)]);
    cairo_set_line_width(c, 1.5);
    for (int i = 0; i < n; ++i) {
      const double y = y_of(strip.scores[static_cast<size_t>(i)](g));
      i == 0 ? cairo_move_to(c, x_of(i), y) : cairo_line_to(c, x_of(i), y);
    }
    cairo_stroke(c);
  }
  if (strip.true_goal >= 0) {
    internal::SetColour(c, strip.colours[static_cast<size_t>(strip.true_goal)]);
    cairo_set_line_width(c, 3.5);
    for (int i = 0; i < n; ++i) {
      const double y = y_of(strip.scores[static_cast<size_t>(i)](strip.true_goal));
      i == 0 ? cairo_move_to(c, x_of(i), y) : cairo_line_to(c, x_of(i), y);
    }
    cairo_stroke(c);
  }
  // The cursor at the current frame.
  internal::SetColour(c, Eigen::Vector3d(0.1, 0.1, 0.1));
  cairo_set_line_width(c, 1.5);
  cairo_move_to(c, x_of(index), y0);
  cairo_line_to(c, x_of(index), y1);
  cairo_stroke(c);
  // Axis labels: the clip's ends in seconds to the grasp, and the grasped goal's name.
  cairo_set_font_size(c, 11.0);
  internal::SetColour(c, Eigen::Vector3d(0.2, 0.2, 0.2));
  const auto seconds = [](double t) {
    std::ostringstream s;
    s.precision(1);
    s << std::fixed << t << " s";
    return s.str();
  };
  internal::DrawText(c, x0, h - 4.0, seconds(strip.first_sec));
  const std::string last = seconds(strip.last_sec);
  internal::DrawText(c, x1 - internal::TextWidth(c, last), h - 4.0, last);
  const std::string title =
      strip.true_goal >= 0
          ? "scores (thick: " + strip.names[static_cast<size_t>(strip.true_goal)] + ", grasped)"
          : "scores";
  internal::DrawText(c, (x0 + x1 - internal::TextWidth(c, title)) / 2.0, h - 4.0, title);
  cairo_surface_flush(surface.get());

  Image out;
  internal::SurfaceToImage(surface.get(), &out);
  // The scene on top, pixel for pixel.
  std::memcpy(out.rgb.data(), frame.rgb.data(), frame.rgb.size());
  return out;
}

}  // namespace intentsim::render
