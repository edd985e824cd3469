#include "intentsim/render/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "cairo_util.h"

namespace intentsim::render {
namespace {

using internal::DrawText;
using internal::SetColour;
using internal::TextWidth;

const Eigen::Vector3d kInk(0.1, 0.1, 0.1);
const Eigen::Vector3d kGrid(0.88, 0.88, 0.88);
const Eigen::Vector3d kGraspedGreen(0.0, 0.62, 0.15);

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// Shortest round-trip text of a double for CSV.
std::string Csv(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string Quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Tableau-10 colours for the curves.
Eigen::Vector3d CurveColour(int i) {
  static const Eigen::Vector3d kColours[] = {
      {0.122, 0.467, 0.706}, {1.0, 0.498, 0.055},   {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
      {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
      {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812}};
  return kColours[i % 10];
}

// Round tick step for a range: 1, 2 or 5 times a power of ten, about `target` ticks.
double TickStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

// A rectangle of the plot in pixels and a linear map of data coordinates into it.
struct Axes {
  double x0, y0, x1, y1;          // pixel box, y0 top
  double xmin, xmax, ymin, ymax;  // data range
  double X(double x) const { return x0 + (x - xmin) / (xmax - xmin) * (x1 - x0); }
  double Y(double y) const { return y1 - (y - ymin) / (ymax - ymin) * (y1 - y0); }
};

void DrawAxes(cairo_t* cr, const Axes& a, double font, const std::string& xlabel,
              const std::string& ylabel, int digits_x, int digits_y, bool x_ticks = true) {
  cairo_set_font_size(cr, font);
  cairo_set_line_width(cr, 1.0);
  const double xs = TickStep(a.xmax - a.xmin, 6), ys = TickStep(a.ymax - a.ymin, 5);
  for (double x = std::ceil(a.xmin / xs - 1e-9) * xs; x <= a.xmax + 1e-9; x += xs) {
    SetColour(cr, kGrid);
    cairo_move_to(cr, std::round(a.X(x)) + 0.5, a.y0);
    cairo_line_to(cr, std::round(a.X(x)) + 0.5, a.y1);
    cairo_stroke(cr);
    if (x_ticks) {
      SetColour(cr, kInk);
      const std::string t = Fixed(std::abs(x) < 1e-12 ? 0.0 : x, digits_x);
      DrawText(cr, a.X(x) - 0.5 * TextWidth(cr, t), a.y1 + 1.3 * font, t);
    }
  }
  for (double y = std::ceil(a.ymin / ys - 1e-9) * ys; y <= a.ymax + 1e-9; y += ys) {
    SetColour(cr, kGrid);
    cairo_move_to(cr, a.x0, std::round(a.Y(y)) + 0.5);
    cairo_line_to(cr, a.x1, std::round(a.Y(y)) + 0.5);
    cairo_stroke(cr);
    SetColour(cr, kInk);
    const std::string t = Fixed(std::abs(y) < 1e-12 ? 0.0 : y, digits_y);
    DrawText(cr, a.x0 - 0.4 * font - TextWidth(cr, t), a.Y(y) + 0.35 * font, t);
  }
  SetColour(cr, kInk);
  cairo_rectangle(cr, a.x0 + 0.5, a.y0 + 0.5, a.x1 - a.x0, a.y1 - a.y0);
  cairo_stroke(cr);
  if (!xlabel.empty()) {
    DrawText(cr, 0.5 * (a.x0 + a.x1) - 0.5 * TextWidth(cr, xlabel), a.y1 + 2.7 * font, xlabel);
  }
  if (!ylabel.empty()) {
    cairo_save(cr);
    cairo_translate(cr, a.x0 - 3.6 * font, 0.5 * (a.y0 + a.y1) + 0.5 * TextWidth(cr, ylabel));
    cairo_rotate(cr, -0.5 * M_PI);
    DrawText(cr, 0.0, 0.0, ylabel);
    cairo_restore(cr);
  }
}

void DrawTitle(cairo_t* cr, const std::string& title, double width, double font) {
  if (title.empty()) return;
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 1.25 * font);
  SetColour(cr, kInk);
  DrawText(cr, 0.5 * width - 0.5 * TextWidth(cr, title), 1.6 * font, title);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, font);
}

struct Canvas {
  internal::SurfacePtr surface;
  internal::ContextPtr cr;
  Canvas(const PlotOptions& o) : surface(internal::MakeSurface(o.width_px, o.height_px)) {
    cr = internal::MakeContext(surface.get());
    cairo_set_source_rgb(cr.get(), 1, 1, 1);
    cairo_paint(cr.get());
  }
  Image Finish() {
    cr.reset();
    Image image;
    internal::SurfaceToImage(surface.get(), &image);
    return image;
  }
};

void Polyline(cairo_t* cr, const Axes& a, const std::vector<double>& xs,
              const std::vector<double>& ys) {
  for (size_t i = 0; i < ys.size(); ++i) {
    if (i == 0) {
      cairo_move_to(cr, a.X(xs[i]), a.Y(ys[i]));
    } else {
      cairo_line_to(cr, a.X(xs[i]), a.Y(ys[i]));
    }
  }
  cairo_stroke(cr);
}

// The axes box of a one-panel plot over [xmin, xmax] x [ymin, ymax]: room above for the title,
// left and below for the tick and axis labels.
Axes OnePanel(const PlotOptions& o, double xmin, double xmax, double ymin, double ymax) {
  const double f = o.font_size_px;
  return {5.0 * f, 3.0 * f, o.width_px - 1.5 * f, o.height_px - 3.6 * f, xmin, xmax, ymin, ymax};
}

// Saves the state and clips drawing to the axes box (undo with cairo_restore).
void ClipToAxes(cairo_t* cr, const Axes& a) {
  cairo_save(cr);
  cairo_rectangle(cr, a.x0, a.y0, a.x1 - a.x0, a.y1 - a.y0);
  cairo_clip(cr);
}

// A legend box in the upper left of the axes: one line per text in the colour of its curve.
void DrawLegend(cairo_t* cr, const Axes& a, double f, const std::vector<std::string>& texts) {
  cairo_set_font_size(cr, f);
  double w = 0.0;
  for (const std::string& t : texts) w = std::max(w, TextWidth(cr, t));
  const double lx = a.x0 + 0.6 * f, ly = a.y0 + 0.6 * f, lh = 1.4 * f;
  cairo_rectangle(cr, lx, ly, w + 3.4 * f, lh * texts.size() + 0.6 * f);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
  cairo_fill_preserve(cr);
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  for (size_t c = 0; c < texts.size(); ++c) {
    const double y = ly + 0.3 * f + lh * (c + 0.5);
    SetColour(cr, CurveColour(static_cast<int>(c)));
    cairo_set_line_width(cr, 2.5);
    cairo_move_to(cr, lx + 0.5 * f, y);
    cairo_line_to(cr, lx + 2.4 * f, y);
    cairo_stroke(cr);
    SetColour(cr, kInk);
    DrawText(cr, lx + 2.9 * f, y + 0.35 * f, texts[c]);
  }
}

void ThrowIfNotFinite(const std::vector<double>& v, const std::string& what) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(what + "[" + std::to_string(i) + "] is not finite");
    }
  }
}

}  // namespace

void PlotOptions::Validate() const {
  if (width_px < 200 || height_px < 200 || width_px > 8192 || height_px > 8192) {
    throw std::invalid_argument("PlotOptions: width_px = " + std::to_string(width_px) +
                                ", height_px = " + std::to_string(height_px) +
                                ". Violated constraint: 200 <= width_px, height_px <= 8192");
  }
  if (!(font_size_px >= 6.0 && font_size_px <= 64.0)) {
    throw std::invalid_argument("PlotOptions::font_size_px = " + Fixed(font_size_px, 2) +
                                ". Violated constraint: 6 <= font_size_px <= 64");
  }
}

void AccuracyFigure::Validate() const {
  if (curves.empty()) throw std::invalid_argument("AccuracyFigure '" + title + "': no curves");
  if (!(step_sec > 0.0) || !std::isfinite(start_sec)) {
    throw std::invalid_argument("AccuracyFigure '" + title + "': step_sec = " + Fixed(step_sec, 6) +
                                ". Violated constraint: step_sec > 0");
  }
  for (const AccuracyCurve& c : curves) {
    if (c.accuracy.empty()) {
      throw std::invalid_argument("AccuracyFigure '" + title + "': curve '" + c.name +
                                  "' has no values");
    }
    if (c.accuracy.size() != curves[0].accuracy.size()) {
      throw std::invalid_argument("AccuracyFigure '" + title + "': curve '" + c.name + "' has " +
                                  std::to_string(c.accuracy.size()) + " values, curve '" +
                                  curves[0].name + "' has " +
                                  std::to_string(curves[0].accuracy.size()));
    }
    for (size_t i = 0; i < c.accuracy.size(); ++i) {
      if (!(c.accuracy[i] >= 0.0 && c.accuracy[i] <= 1.0)) {
        throw std::invalid_argument("AccuracyFigure '" + title + "': curve '" + c.name +
                                    "' accuracy[" + std::to_string(i) +
                                    "] = " + Fixed(c.accuracy[i], 4) + " is outside [0, 1]");
      }
    }
    if (!std::isfinite(c.auc)) {
      throw std::invalid_argument("AccuracyFigure '" + title + "': curve '" + c.name +
                                  "' AUC is not finite");
    }
  }
}

void CorrelationFigure::Validate() const {
  const auto n = static_cast<Eigen::Index>(names.size());
  if (n == 0 || correlation.rows() != n || correlation.cols() != n) {
    throw std::invalid_argument("CorrelationFigure '" + title + "': the matrix is " +
                                std::to_string(correlation.rows()) + "x" +
                                std::to_string(correlation.cols()) + " for " + std::to_string(n) +
                                " names; it must be n x n with n >= 1");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v = correlation(i, j);
      if (!std::isfinite(v) || std::abs(v) > 1.0 + 1e-9) {
        throw std::invalid_argument("CorrelationFigure '" + title + "': correlation(" + names[i] +
                                    ", " + names[j] + ") = " + Fixed(v, 4) + " is outside [-1, 1]");
      }
    }
  }
}

void SegmentFigure::Validate() const {
  if (times_sec.empty() || goals.empty()) {
    throw std::invalid_argument("SegmentFigure '" + title +
                                "': " + std::to_string(times_sec.size()) + " times and " +
                                std::to_string(goals.size()) + " goals; both must be non-empty");
  }
  ThrowIfNotFinite(times_sec, "SegmentFigure '" + title + "': times_sec");
  for (size_t i = 1; i < times_sec.size(); ++i) {
    if (!(times_sec[i] > times_sec[i - 1])) {
      throw std::invalid_argument("SegmentFigure '" + title + "': times_sec[" + std::to_string(i) +
                                  "] = " + Fixed(times_sec[i], 4) + " does not increase");
    }
  }
  for (const GoalSeries& g : goals) {
    if (g.feature.size() != times_sec.size() || g.score.size() != times_sec.size()) {
      throw std::invalid_argument("SegmentFigure '" + title + "': goal '" + g.name + "' has " +
                                  std::to_string(g.feature.size()) + " feature and " +
                                  std::to_string(g.score.size()) + " score values for " +
                                  std::to_string(times_sec.size()) + " times");
    }
    ThrowIfNotFinite(g.feature, "SegmentFigure '" + title + "': goal '" + g.name + "' feature");
    ThrowIfNotFinite(g.score, "SegmentFigure '" + title + "': goal '" + g.name + "' score");
  }
}

void ReliabilityFigure::Validate() const {
  const std::string where = "ReliabilityFigure '" + title + "'";
  if (curves.empty()) throw std::invalid_argument(where + ": no curves");
  if (bin_edges.size() < 2) {
    throw std::invalid_argument(where + ": " + std::to_string(bin_edges.size()) +
                                " bin edges; violated constraint: at least 2");
  }
  ThrowIfNotFinite(bin_edges, where + ": bin_edges");
  for (size_t i = 1; i < bin_edges.size(); ++i) {
    if (!(bin_edges[i] > bin_edges[i - 1])) {
      throw std::invalid_argument(where + ": bin_edges[" + std::to_string(i) +
                                  "] = " + Fixed(bin_edges[i], 4) + " does not increase");
    }
  }
  const size_t bins = bin_edges.size() - 1;
  for (const ReliabilityCurve& c : curves) {
    const std::string curve = where + ": curve '" + c.name + "'";
    if (c.ticks.size() != bins || c.mean_confidence.size() != bins || c.accuracy.size() != bins) {
      throw std::invalid_argument(curve + " has " + std::to_string(c.ticks.size()) + " ticks, " +
                                  std::to_string(c.mean_confidence.size()) + " confidence and " +
                                  std::to_string(c.accuracy.size()) + " accuracy values for " +
                                  std::to_string(bins) + " bins");
    }
    if (!(c.ece >= 0.0 && c.ece <= 1.0)) {
      throw std::invalid_argument(curve + " ECE = " + Fixed(c.ece, 4) + " is outside [0, 1]");
    }
    for (size_t b = 0; b < bins; ++b) {
      if (c.ticks[b] < 0) {
        throw std::invalid_argument(curve + " ticks[" + std::to_string(b) + "] is negative");
      }
      if (c.ticks[b] == 0) continue;
      for (const double v : {c.mean_confidence[b], c.accuracy[b]}) {
        if (!(v >= 0.0 && v <= 1.0)) {
          throw std::invalid_argument(curve + " bin " + std::to_string(b) + " value " +
                                      Fixed(v, 4) + " is outside [0, 1]");
        }
      }
    }
  }
}

Image PlotAccuracy(const AccuracyFigure& figure, const PlotOptions& options) {
  options.Validate();
  figure.Validate();
  Canvas canvas(options);
  cairo_t* cr = canvas.cr.get();
  const double f = options.font_size_px;
  DrawTitle(cr, figure.title, options.width_px, f);
  const size_t n = figure.curves[0].accuracy.size();
  std::vector<double> xs(n);
  for (size_t i = 0; i < n; ++i) xs[i] = figure.start_sec + i * figure.step_sec;
  const Axes a = OnePanel(options, std::min(xs.front(), 0.0),
                          std::max(xs.back() + figure.step_sec, 0.0), 0.0, 1.0);
  DrawAxes(cr, a, f, "time to grasp [s]", "accuracy", 1, 1);
  ClipToAxes(cr, a);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (size_t c = 0; c < figure.curves.size(); ++c) {
    SetColour(cr, CurveColour(static_cast<int>(c)));
    Polyline(cr, a, xs, figure.curves[c].accuracy);
  }
  cairo_restore(cr);
  // Legend in the upper left of the plot area (accuracy rises towards the grasp on the right).
  std::vector<std::string> texts;
  for (const AccuracyCurve& c : figure.curves)
    texts.push_back(c.name + " (AUC " + Fixed(c.auc, 1) + ")");
  DrawLegend(cr, a, f, texts);
  return canvas.Finish();
}

Image PlotCorrelation(const CorrelationFigure& figure, const PlotOptions& options) {
  options.Validate();
  figure.Validate();
  Canvas canvas(options);
  cairo_t* cr = canvas.cr.get();
  const double f = options.font_size_px;
  DrawTitle(cr, figure.title, options.width_px, f);
  const int n = static_cast<int>(figure.names.size());
  cairo_set_font_size(cr, f);
  double name_w = 0.0;
  for (const auto& name : figure.names) name_w = std::max(name_w, TextWidth(cr, name));
  const double top = 3.0 * f, left = name_w + 1.0 * f;
  const double bar_w = 5.0 * f;
  const double side = std::min(options.width_px - left - bar_w - 1.0 * f,
                               options.height_px - top - name_w - 1.5 * f);
  if (side < n) {
    throw std::invalid_argument("PlotCorrelation: " + std::to_string(n) +
                                " features do not fit a " + std::to_string(options.width_px) + "x" +
                                std::to_string(options.height_px) +
                                " plot; make it larger or the font smaller");
  }
  const double cell = side / n;
  auto colour = [](double v) {
    // Diverging: blue (-1), white (0), red (+1).
    const double t = std::clamp(v, -1.0, 1.0);
    const Eigen::Vector3d blue(0.23, 0.30, 0.75), red(0.71, 0.02, 0.15), white(1, 1, 1);
    return t < 0 ? Eigen::Vector3d(white + (-t) * (blue - white))
                 : Eigen::Vector3d(white + t * (red - white));
  };
  const double value_font = std::clamp(0.32 * cell, 6.0, f);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double v = figure.correlation(i, j);
      cairo_rectangle(cr, left + j * cell, top + i * cell, cell, cell);
      SetColour(cr, colour(v));
      cairo_fill(cr);
      if (cell >= 18.0) {
        cairo_set_font_size(cr, value_font);
        const std::string t = Fixed(v, 2);
        SetColour(cr, std::abs(v) > 0.6 ? Eigen::Vector3d(1, 1, 1) : kInk);
        DrawText(cr, left + (j + 0.5) * cell - 0.5 * TextWidth(cr, t),
                 top + (i + 0.5) * cell + 0.35 * value_font, t);
      }
    }
  }
  cairo_set_font_size(cr, f);
  SetColour(cr, kInk);
  for (int i = 0; i < n; ++i) {
    DrawText(cr, left - 0.4 * f - TextWidth(cr, figure.names[i]), top + (i + 0.5) * cell + 0.35 * f,
             figure.names[i]);
    cairo_save(cr);
    cairo_translate(cr, left + (i + 0.5) * cell + 0.35 * f, top + n * cell + 0.4 * f);
    cairo_rotate(cr, 0.5 * M_PI);
    DrawText(cr, 0.0, 0.0, figure.names[i]);
    cairo_restore(cr);
  }
  // Colour bar.
  const double bx = left + n * cell + 1.2 * f, bw = 1.2 * f;
  for (int k = 0; k < 64; ++k) {
    const double v = 1.0 - 2.0 * (k + 0.5) / 64.0;
    cairo_rectangle(cr, bx, top + side * k / 64.0, bw, side / 64.0 + 0.5);
    SetColour(cr, colour(v));
    cairo_fill(cr);
  }
  SetColour(cr, kInk);
  cairo_set_line_width(cr, 0.8);
  cairo_rectangle(cr, bx, top, bw, side);
  cairo_stroke(cr);
  for (double v : {1.0, 0.5, 0.0, -0.5, -1.0}) {
    DrawText(cr, bx + bw + 0.3 * f, top + (1.0 - v) / 2.0 * side + 0.35 * f, Fixed(v, 1));
  }
  return canvas.Finish();
}

Image PlotSegment(const SegmentFigure& figure, const PlotOptions& options) {
  options.Validate();
  figure.Validate();
  Canvas canvas(options);
  cairo_t* cr = canvas.cr.get();
  const double f = options.font_size_px;
  DrawTitle(cr, figure.title, options.width_px, f);
  const double xmin = figure.times_sec.front(), xmax = figure.times_sec.back();
  const double x_range = xmax > xmin ? xmax - xmin : 1.0;
  auto range_of = [&](bool feature) {
    double lo = INFINITY, hi = -INFINITY;
    for (const GoalSeries& g : figure.goals) {
      for (double v : feature ? g.feature : g.score) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (hi - lo < 1e-9) {
      lo -= 0.5;
      hi += 0.5;
    }
    const double pad = 0.05 * (hi - lo);
    return std::pair{lo - pad, hi + pad};
  };
  const double mid = 0.5 * options.height_px;
  const auto [flo, fhi] = range_of(true);
  const auto [slo, shi] = range_of(false);
  const Axes top{5.5 * f, 3.0 * f, options.width_px - 1.5 * f, mid - 1.0 * f, xmin, xmin + x_range,
                 flo,     fhi};
  const Axes bottom{5.5 * f,
                    mid + 1.0 * f,
                    options.width_px - 1.5 * f,
                    options.height_px - 3.6 * f,
                    xmin,
                    xmin + x_range,
                    slo,
                    shi};
  DrawAxes(cr, top, f, "", figure.feature_name, 1, 2, false);
  DrawAxes(cr, bottom, f, "time to grasp [s]", figure.score_name, 1, 2);
  for (const Axes* a : {&top, &bottom}) {
    ClipToAxes(cr, *a);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    // Others in black first, the grasped goal in green on top.
    for (int pass = 0; pass < 2; ++pass) {
      for (const GoalSeries& g : figure.goals) {
        if (g.grasped != (pass == 1)) continue;
        SetColour(cr, g.grasped ? kGraspedGreen : kInk, g.grasped ? 1.0 : 0.75);
        cairo_set_line_width(cr, g.grasped ? 2.5 : 1.2);
        Polyline(cr, *a, figure.times_sec, a == &top ? g.feature : g.score);
      }
    }
    cairo_restore(cr);
  }
  // Legend: grasped goal name in green, "others" in black.
  std::string grasped = "grasped";
  for (const GoalSeries& g : figure.goals) {
    if (g.grasped) grasped = "grasped: " + g.name;
  }
  const double lx =
      top.x1 - 0.6 * f - 3.0 * f - std::max(TextWidth(cr, grasped), TextWidth(cr, "other goals"));
  const double ly = top.y0 + 1.4 * f;
  const std::pair<Eigen::Vector3d, std::string> items[] = {{kGraspedGreen, grasped},
                                                           {kInk, "other goals"}};
  for (int i = 0; i < 2; ++i) {
    const double y = ly + 1.4 * f * i;
    SetColour(cr, items[i].first);
    cairo_set_line_width(cr, 2.5);
    cairo_move_to(cr, lx, y);
    cairo_line_to(cr, lx + 2.0 * f, y);
    cairo_stroke(cr);
    SetColour(cr, kInk);
    DrawText(cr, lx + 2.5 * f, y + 0.35 * f, items[i].second);
  }
  return canvas.Finish();
}

Image PlotReliability(const ReliabilityFigure& figure, const PlotOptions& options) {
  options.Validate();
  figure.Validate();
  Canvas canvas(options);
  cairo_t* cr = canvas.cr.get();
  const double f = options.font_size_px;
  DrawTitle(cr, figure.title, options.width_px, f);
  const Axes a = OnePanel(options, 0.0, 1.0, 0.0, 1.0);
  DrawAxes(cr, a, f, "confidence", "accuracy", 1, 1);
  ClipToAxes(cr, a);
  // Perfect calibration: accuracy = confidence.
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0.0);
  SetColour(cr, kInk, 0.5);
  cairo_set_line_width(cr, 1.2);
  Polyline(cr, a, {0.0, 1.0}, {0.0, 1.0});
  cairo_restore(cr);
  // Lines and markers unclipped: every point is inside [0, 1]^2, and a marker at accuracy 1 or
  // confidence 1 stays whole.
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (size_t c = 0; c < figure.curves.size(); ++c) {
    const ReliabilityCurve& curve = figure.curves[c];
    std::vector<double> xs, ys;
    for (size_t b = 0; b < curve.ticks.size(); ++b) {
      if (curve.ticks[b] == 0) continue;
      xs.push_back(curve.mean_confidence[b]);
      ys.push_back(curve.accuracy[b]);
    }
    SetColour(cr, CurveColour(static_cast<int>(c)));
    Polyline(cr, a, xs, ys);
    for (size_t i = 0; i < xs.size(); ++i) {
      cairo_arc(cr, a.X(xs[i]), a.Y(ys[i]), 0.3 * f, 0.0, 2.0 * M_PI);
      cairo_fill(cr);
    }
  }
  std::vector<std::string> texts;
  for (const ReliabilityCurve& c : figure.curves) {
    texts.push_back(c.name + " (ECE " + Fixed(c.ece, 3) + ")");
  }
  DrawLegend(cr, a, f, texts);
  return canvas.Finish();
}

std::string AccuracyCsv(const AccuracyFigure& figure) {
  figure.Validate();
  std::ostringstream out;
  out << "time_to_grasp_sec";
  for (const auto& c : figure.curves) out << "," << Quote(c.name);
  out << "\n";
  for (size_t i = 0; i < figure.curves[0].accuracy.size(); ++i) {
    out << Csv(figure.start_sec + i * figure.step_sec);
    for (const auto& c : figure.curves) out << "," << Csv(c.accuracy[i]);
    out << "\n";
  }
  out << "auc";
  for (const auto& c : figure.curves) out << "," << Csv(c.auc);
  out << "\n";
  return out.str();
}

std::string CorrelationCsv(const CorrelationFigure& figure) {
  figure.Validate();
  std::ostringstream out;
  for (const auto& name : figure.names) out << "," << Quote(name);
  out << "\n";
  for (size_t i = 0; i < figure.names.size(); ++i) {
    out << Quote(figure.names[i]);
    for (size_t j = 0; j < figure.names.size(); ++j) out << "," << Csv(figure.correlation(i, j));
    out << "\n";
  }
  return out.str();
}

std::string SegmentCsv(const SegmentFigure& figure) {
  figure.Validate();
  std::ostringstream out;
  out << "time_to_grasp_sec";
  for (const auto& g : figure.goals) {
    const std::string mark = g.grasped ? "*" : "";
    out << "," << Quote(g.name + "_feature" + mark) << "," << Quote(g.name + "_score" + mark);
  }
  out << "\n";
  for (size_t i = 0; i < figure.times_sec.size(); ++i) {
    out << Csv(figure.times_sec[i]);
    for (const auto& g : figure.goals) out << "," << Csv(g.feature[i]) << "," << Csv(g.score[i]);
    out << "\n";
  }
  return out.str();
}

std::string ReliabilityCsv(const ReliabilityFigure& figure) {
  figure.Validate();
  std::ostringstream out;
  out << "bin_lower,bin_upper";
  for (const auto& c : figure.curves) {
    out << "," << Quote(c.name + "_ticks") << "," << Quote(c.name + "_confidence") << ","
        << Quote(c.name + "_accuracy");
  }
  out << "\n";
  for (size_t b = 0; b + 1 < figure.bin_edges.size(); ++b) {
    out << Csv(figure.bin_edges[b]) << "," << Csv(figure.bin_edges[b + 1]);
    for (const auto& c : figure.curves) {
      out << "," << c.ticks[b] << ",";
      if (c.ticks[b] > 0)
        out << Csv(c.mean_confidence[b]) << "," << Csv(c.accuracy[b]);
      else
        out << ",";
    }
    out << "\n";
  }
  out << "ece,";
  for (const auto& c : figure.curves) out << "," << Csv(c.ece) << ",,";
  out << "\n";
  return out.str();
}

namespace {

void WriteText(const std::string& text, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("WritePaperPlots: cannot write " + path);
}

void CheckStem(const std::string& stem) {
  if (stem.empty() || stem.find('/') != std::string::npos || stem == "." || stem == "..") {
    throw std::invalid_argument("WritePaperPlots: file stem '" + stem +
                                "' must be a non-empty name without '/'");
  }
}

}  // namespace

std::vector<std::string> WritePaperPlots(const PaperPlots& plots, const std::string& dir) {
  plots.options.Validate();
  // Check everything before writing anything, so a bad figure leaves no partial output.
  for (const auto& [stem, fig] : plots.accuracy) CheckStem(stem), fig.Validate();
  for (const auto& [stem, fig] : plots.correlation) CheckStem(stem), fig.Validate();
  for (const auto& [stem, fig] : plots.segments) CheckStem(stem), fig.Validate();
  for (const auto& [stem, fig] : plots.reliability) CheckStem(stem), fig.Validate();
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    throw std::runtime_error("WritePaperPlots: cannot create folder " + dir + ": " +
                             error.message());
  }
  std::vector<std::string> written;
  auto emit = [&](const std::string& stem, const Image& image, const std::string& csv) {
    const std::string base = (std::filesystem::path(dir) / stem).string();
    WritePng(image, base + ".png");
    WriteText(csv, base + ".csv");
    written.push_back(base + ".png");
    written.push_back(base + ".csv");
  };
  for (const auto& [stem, fig] : plots.accuracy) {
    emit(stem, PlotAccuracy(fig, plots.options), AccuracyCsv(fig));
  }
  for (const auto& [stem, fig] : plots.correlation) {
    emit(stem, PlotCorrelation(fig, plots.options), CorrelationCsv(fig));
  }
  for (const auto& [stem, fig] : plots.segments) {
    emit(stem, PlotSegment(fig, plots.options), SegmentCsv(fig));
  }
  for (const auto& [stem, fig] : plots.reliability) {
    emit(stem, PlotReliability(fig, plots.options), ReliabilityCsv(fig));
  }
  return written;
}

}  // namespace intentsim::render
