#include "overlay.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "cairo_util.h"

namespace intentsim::render::internal {
namespace {

const Eigen::Vector3d kInk(0.08, 0.08, 0.1);
const Eigen::Vector3d kPaper(1.0, 1.0, 1.0);

struct GoalMark {
  int goal = 0;
  Eigen::Vector2d centre_px;
  double ring_px = 10.0;
};

struct Rect {
  double x0, y0, x1, y1;
  bool Overlaps(const Rect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

void Triangle(cairo_t* cr, double cx, double tip_y, double size) {
  cairo_move_to(cr, cx, tip_y);
  cairo_line_to(cr, cx - 0.6 * size, tip_y - size);
  cairo_line_to(cr, cx + 0.6 * size, tip_y - size);
  cairo_close_path(cr);
}

void PredictedMarker(cairo_t* cr, double cx, double tip_y, double size) {
  Triangle(cr, cx, tip_y, size);
  SetColour(cr, kPredictedColour);
  cairo_fill_preserve(cr);
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 1.2);
  cairo_stroke(cr);
}

void TrueMarker(cairo_t* cr, double cx, double cy, double half) {
  cairo_rectangle(cr, cx - half, cy - half, 2 * half, 2 * half);
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 4.5);
  cairo_stroke_preserve(cr);
  SetColour(cr, kTrueColour);
  cairo_set_line_width(cr, 2.5);
  cairo_stroke(cr);
}

void ScoreRing(cairo_t* cr, double cx, double cy, double r, double score) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, cx, cy, r, 0.0, 2.0 * M_PI);
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 5.0);
  cairo_stroke_preserve(cr);
  SetColour(cr, ScoreColour(score));
  cairo_set_line_width(cr, 3.0);
  cairo_stroke(cr);
}

std::vector<GoalMark> ProjectGoals(const Snapshot& s) {
  const sim::SceneModel& scene = *s.scene;
  std::vector<GoalMark> marks;
  const Eigen::Isometry3d X_WC = s.camera.X_CW().inverse();
  const Eigen::Vector3d right_W = X_WC.linear().col(0);
  for (int g = 0; g < scene.num_goals(); ++g) {
    const int b = scene.goal_bodies()[g];
    const Eigen::AlignedBox3d box = BodyBox(scene.body(b), BodyPose(s, b));
    const Eigen::Vector3d c = box.center();
    const double r_W = std::max(0.04, 0.5 * box.sizes().norm());
    const auto p = s.camera.Project(c, s.width_px, s.height_px);
    const auto q = s.camera.Project(c + r_W * right_W, s.width_px, s.height_px);
    if (!p || !q) continue;
    GoalMark m;
    m.goal = g;
    m.centre_px = *p;
    m.ring_px = std::clamp(0.8 * (*q - *p).norm() + 3.0, 7.0, 0.25 * s.height_px);
    marks.push_back(m);
  }
  return marks;
}

void DrawLegend(cairo_t* cr, const Snapshot& s, double font_px) {
  const sim::SceneModel& scene = *s.scene;
  std::vector<std::string> lines;
  if (!s.title.empty()) lines.push_back(s.title);
  if (!s.predictor_name.empty()) lines.push_back("predictor: " + s.predictor_name);
  if (s.time_to_grasp_sec)
    lines.push_back("time to grasp: " + Fixed(*s.time_to_grasp_sec, 2) + " s");
  const bool has_scores = s.goal_scores.size() > 0;
  const double line_h = 1.35 * font_px;
  const double pad = 0.5 * font_px;
  std::vector<std::pair<int, std::string>> items;  // symbol kind, text
  if (s.predicted_goal) {
    std::string text = "predicted: " + scene.goal_set().names[*s.predicted_goal];
    if (has_scores) text += " (" + Fixed(s.goal_scores[*s.predicted_goal], 2) + ")";
    items.emplace_back(0, text);
  }
  if (s.true_goal) items.emplace_back(1, "true: " + scene.goal_set().names[*s.true_goal]);
  if (s.gaze) items.emplace_back(2, s.gaze->hit_W ? "gaze and its hit" : "gaze (no hit)");
  if (lines.empty() && items.empty() && !has_scores) return;

  cairo_set_font_size(cr, font_px);
  double width = 0.0;
  for (const auto& l : lines) width = std::max(width, TextWidth(cr, l));
  for (const auto& it : items) width = std::max(width, 1.8 * font_px + TextWidth(cr, it.second));
  if (has_scores) width = std::max(width, 9.0 * font_px);
  const double rows = lines.size() + items.size() + (has_scores ? 1.6 : 0.0);
  // Top right: the overview and eye cameras put the room's furniture and goals low and left.
  const double x0 = std::max(6.0, s.width_px - 6.0 - (width + 2 * pad)), y0 = 6.0;
  cairo_rectangle(cr, x0, y0, width + 2 * pad, rows * line_h + 2 * pad);
  SetColour(cr, kPaper, 0.82);
  cairo_fill_preserve(cr);
  SetColour(cr, kInk, 0.5);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);

  double y = y0 + pad;
  SetColour(cr, kInk);
  for (size_t i = 0; i < lines.size(); ++i) {
    cairo_select_font_face(
        cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
        i == 0 && !s.title.empty() ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    DrawText(cr, x0 + pad, y + 0.95 * font_px, lines[i]);
    y += line_h;
  }
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  for (const auto& [kind, text] : items) {
    const double cx = x0 + pad + 0.6 * font_px;
    const double cy = y + 0.6 * font_px;
    if (kind == 0) {
      PredictedMarker(cr, cx, cy + 0.45 * font_px, 0.9 * font_px);
    } else if (kind == 1) {
      TrueMarker(cr, cx, cy, 0.4 * font_px);
    } else {
      cairo_move_to(cr, cx - 0.6 * font_px, cy);
      cairo_line_to(cr, cx + 0.6 * font_px, cy);
      SetColour(cr, kGazeColour);
      cairo_set_line_width(cr, 3.0);
      cairo_stroke(cr);
    }
    SetColour(cr, kInk);
    DrawText(cr, x0 + pad + 1.8 * font_px, y + 0.95 * font_px, text);
    y += line_h;
  }
  if (has_scores) {
    // Colour bar of the score scale.
    const double bar_x = x0 + pad + 3.2 * font_px;
    const double bar_w = width - 4.6 * font_px;
    const double bar_h = 0.7 * font_px;
    DrawText(cr, x0 + pad, y + 0.95 * font_px, "score");
    for (int i = 0; i < 32; ++i) {
      cairo_rectangle(cr, bar_x + bar_w * i / 32.0, y + 0.25 * font_px, bar_w / 32.0 + 0.5, bar_h);
      SetColour(cr, ScoreColour((i + 0.5) / 32.0));
      cairo_fill(cr);
    }
    SetColour(cr, kInk);
    cairo_set_font_size(cr, 0.8 * font_px);
    DrawText(cr, bar_x - 0.1 * font_px, y + 1.95 * font_px, "0");
    DrawText(cr, bar_x + bar_w - 0.5 * font_px, y + 1.95 * font_px, "1");
    cairo_set_font_size(cr, font_px);
  }
}

}  // namespace

const Eigen::Isometry3d& BodyPose(const Snapshot& s, int body) {
  return s.X_WB.empty() ? s.scene->body(body).X_WB : s.X_WB[body];
}

Eigen::AlignedBox3d BodyBox(const sim::SceneBody& body, const Eigen::Isometry3d& X_WB) {
  Eigen::AlignedBox3d box;
  for (const sim::SceneShape& shape : body.shapes) {
    const Eigen::Vector3d half =
        shape.type == sim::SceneShape::Type::kBox
            ? Eigen::Vector3d(0.5 * shape.size)
            : Eigen::Vector3d(shape.size.x(), shape.size.x(), 0.5 * shape.size.y());
    const Eigen::Isometry3d X_WS = X_WB * shape.X_BS;
    for (int i = 0; i < 8; ++i) {
      box.extend(X_WS * Eigen::Vector3d((i & 1) ? half.x() : -half.x(),
                                        (i & 2) ? half.y() : -half.y(),
                                        (i & 4) ? half.z() : -half.z()));
    }
  }
  if (box.isEmpty()) box.extend(X_WB.translation());
  return box;
}

void DrawOverlays(cairo_t* cr, const Snapshot& s, const RenderOptions& options) {
  const sim::SceneModel& scene = *s.scene;
  const bool has_scores = s.goal_scores.size() > 0;
  const double font_px = std::clamp(s.height_px / 36.0, 9.0, 28.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  std::vector<GoalMark> marks = ProjectGoals(s);

  // Rings first, so markers and labels lie on top.
  if (has_scores) {
    for (const GoalMark& m : marks) {
      ScoreRing(cr, m.centre_px.x(), m.centre_px.y(), m.ring_px, s.goal_scores[m.goal]);
    }
  }
  for (const GoalMark& m : marks) {
    if (s.true_goal && *s.true_goal == m.goal) {
      TrueMarker(cr, m.centre_px.x(), m.centre_px.y(), m.ring_px + 4.0);
    }
  }
  for (const GoalMark& m : marks) {
    if (s.predicted_goal && *s.predicted_goal == m.goal) {
      const double size = std::clamp(0.9 * m.ring_px, 10.0, 28.0);
      PredictedMarker(cr, m.centre_px.x(), m.centre_px.y() - m.ring_px - 6.0, size);
    }
  }

  if (!options.draw_labels) return;
  // Labels: highest scores first; a label that would overlap a placed one is dropped, except for
  // the predicted and true goals.
  std::vector<int> order(marks.size());
  std::iota(order.begin(), order.end(), 0);
  auto priority = [&](const GoalMark& m) {
    double p = has_scores ? s.goal_scores[m.goal] : 0.0;
    if (s.predicted_goal && *s.predicted_goal == m.goal) p += 10.0;
    if (s.true_goal && *s.true_goal == m.goal) p += 5.0;
    return p;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return priority(marks[a]) > priority(marks[b]); });
  const double label_px = 0.85 * font_px;
  cairo_set_font_size(cr, label_px);
  // Rings are obstacles too, so a label never sits beside a neighbour's ring.
  std::vector<Rect> placed;
  for (const GoalMark& m : marks) {
    placed.push_back({m.centre_px.x() - m.ring_px, m.centre_px.y() - m.ring_px,
                      m.centre_px.x() + m.ring_px, m.centre_px.y() + m.ring_px});
  }
  for (int k : order) {
    const GoalMark& m = marks[k];
    std::string text = scene.goal_set().names[m.goal];
    if (has_scores) text += " " + Fixed(s.goal_scores[m.goal], 2);
    const double w = TextWidth(cr, text);
    const double off = m.ring_px + 4.0;
    const double cx = m.centre_px.x(), cy = m.centre_px.y();
    const std::array<Eigen::Vector2d, 6> candidates = {
        Eigen::Vector2d(cx + off, cy + 0.35 * label_px),
        Eigen::Vector2d(cx - off - w, cy + 0.35 * label_px),
        Eigen::Vector2d(cx - 0.5 * w, cy + off + label_px),
        Eigen::Vector2d(cx - 0.5 * w, cy - off - 0.3 * label_px),
        Eigen::Vector2d(cx + 0.7 * off, cy + 0.7 * off + label_px),
        Eigen::Vector2d(cx - 0.7 * off - w, cy + 0.7 * off + label_px)};
    const bool must = priority(m) >= 5.0;
    const Rect own{cx - m.ring_px, cy - m.ring_px, cx + m.ring_px, cy + m.ring_px};
    bool done = false;
    for (const Eigen::Vector2d& c : candidates) {
      const Rect r{c.x() - 2, c.y() - label_px - 1, c.x() + w + 2, c.y() + 0.3 * label_px};
      const bool inside = r.x0 >= 0 && r.y0 >= 0 && r.x1 <= s.width_px && r.y1 <= s.height_px;
      const bool free = inside && std::none_of(placed.begin(), placed.end(), [&](const Rect& o) {
                          const bool is_own = o.x0 == own.x0 && o.y0 == own.y0 && o.x1 == own.x1;
                          return !is_own && o.Overlaps(r);
                        });
      if (free) {
        placed.push_back(r);
        DrawHaloText(cr, c.x(), c.y(), text, kInk, kPaper);
        done = true;
        break;
      }
    }
    // No free place: the predicted and true goals are labelled anyway, to the right.
    if (!done && must) DrawHaloText(cr, candidates[0].x(), candidates[0].y(), text, kInk, kPaper);
  }
  DrawLegend(cr, s, font_px);
}

}  // namespace intentsim::render::internal
