#include "intentsim/render/plots.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace intentsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

// A flat curve at `level` and one rising from 0 to 1.
AccuracyFigure TwoCurves(double level) {
  AccuracyFigure fig;
  fig.title = "objects";
  AccuracyCurve flat{"flat", 360.0 * level, std::vector<double>(360, level)};
  AccuracyCurve rising{"rising", 180.0, std::vector<double>(360)};
  for (int i = 0; i < 360; ++i) rising.accuracy[i] = i / 359.0;
  fig.curves = {flat, rising};
  return fig;
}

// Column x of the image: the rows whose pixel has the given colour (within tolerance).
std::vector<int> RowsOfColour(const Image& image, int x, const Eigen::Vector3i& colour) {
  std::vector<int> rows;
  for (int y = 0; y < image.height_px; ++y) {
    if ((image.Pixel(x, y) - colour).cwiseAbs().maxCoeff() <= 40) rows.push_back(y);
  }
  return rows;
}

TEST(PlotsTest, FlatCurveIsDrawnAtItsAccuracyLevel) {
  PlotOptions options;
  const Image low = PlotAccuracy(TwoCurves(0.25), options);
  const Image high = PlotAccuracy(TwoCurves(0.75), options);
  ASSERT_EQ(low.width_px, options.width_px);
  ASSERT_EQ(low.height_px, options.height_px);
  // The first curve is blue (31, 119, 180); look right of the legend, at 80% of the width.
  const Eigen::Vector3i blue(31, 119, 180);
  const int x = static_cast<int>(0.8 * options.width_px);
  const std::vector<int> rows_low = RowsOfColour(low, x, blue);
  const std::vector<int> rows_high = RowsOfColour(high, x, blue);
  ASSERT_FALSE(rows_low.empty());
  ASSERT_FALSE(rows_high.empty());
  // y of accuracy a: between the axes box top (a = 1) and bottom (a = 0), linear.
  const double y_low = 0.5 * (rows_low.front() + rows_low.back());
  const double y_high = 0.5 * (rows_high.front() + rows_high.back());
  // From 0.25 to 0.75 the curve moves up by half the plot height.
  const double f = options.font_size_px;
  const double plot_h = (options.height_px - 3.6 * f) - 3.0 * f;
  EXPECT_NEAR(y_low - y_high, 0.5 * plot_h, 2.0);
  EXPECT_NEAR(y_low, options.height_px - 3.6 * f - 0.25 * plot_h, 2.0);
}

TEST(PlotsTest, AccuracyCsvHasTimesValuesAndAuc) {
  const std::string csv = AccuracyCsv(TwoCurves(0.5));
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_to_grasp_sec,flat,rising");
  std::getline(in, line);
  EXPECT_EQ(line, "-3,0.5,0");
  int rows = 1;
  std::string last;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(rows, 361);  // 360 values + the AUC row
  EXPECT_EQ(last, "auc,180,180");
}

TEST(PlotsTest, InvalidFiguresAreRejectedWithTheCurveName) {
  AccuracyFigure fig = TwoCurves(0.5);
  fig.curves[1].accuracy[7] = 1.5;
  EXPECT_THAT([&] { PlotAccuracy(fig); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("curve 'rising' accuracy[7] = 1.5000 is outside [0, 1]")));
  fig = TwoCurves(0.5);
  fig.curves[0].accuracy.pop_back();
  EXPECT_THAT([&] { PlotAccuracy(fig); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("curve 'rising' has 360 values")));
  CorrelationFigure corr;
  corr.names = {"a", "b"};
  corr.correlation = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THAT([&] { PlotCorrelation(corr); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the matrix is 3x3 for 2 names")));
}

CorrelationFigure ThreeFeatures() {
  CorrelationFigure fig;
  fig.title = "features";
  fig.names = {"gaze", "head", "hand"};
  fig.correlation.resize(3, 3);
  fig.correlation << 1.0, -1.0, 0.0, -1.0, 1.0, 0.5, 0.0, 0.5, 1.0;
  return fig;
}

TEST(PlotsTest, CorrelationCellsTakeTheDivergingColours) {
  const CorrelationFigure fig = ThreeFeatures();
  const Image image = PlotCorrelation(fig);
  // Count strongly red (+1) and strongly blue (-1) pixels: the diagonal has 3 red cells, the
  // (gaze, head) pair 2 blue cells, so red covers about 1.5 times the area of blue.
  int red = 0, blue = 0;
  for (int y = 0; y < image.height_px; ++y) {
    for (int x = 0; x < image.width_px; ++x) {
      const Eigen::Vector3i c = image.Pixel(x, y);
      red += (c - Eigen::Vector3i(181, 5, 38)).cwiseAbs().maxCoeff() <= 3;
      blue += (c - Eigen::Vector3i(59, 77, 191)).cwiseAbs().maxCoeff() <= 3;
    }
  }
  ASSERT_GT(blue, 100);
  EXPECT_NEAR(static_cast<double>(red) / blue, 1.5, 0.2);
  EXPECT_EQ(CorrelationCsv(fig), ",gaze,head,hand\ngaze,1,-1,0\nhead,-1,1,0.5\nhand,0,0.5,1\n");
}

SegmentFigure TwoGoals() {
  SegmentFigure fig;
  fig.title = "segment";
  fig.feature_name = "gaze distance [m]";
  fig.score_name = "score";
  for (int i = 0; i < 100; ++i) fig.times_sec.push_back(-3.0 + 0.03 * i);
  GoalSeries grasped{"cup_red", true, {}, {}};
  GoalSeries other{"plate_blue", false, {}, {}};
  for (int i = 0; i < 100; ++i) {
    grasped.feature.push_back(1.0 - 0.01 * i);
    grasped.score.push_back(0.01 * i);
    other.feature.push_back(0.8);
    other.score.push_back(0.2);
  }
  fig.goals = {grasped, other};
  return fig;
}

TEST(PlotsTest, SegmentFigureDrawsTheGraspedGoalInGreen) {
  const SegmentFigure fig = TwoGoals();
  const Image image = PlotSegment(fig);
  int green = 0;
  for (int y = 0; y < image.height_px; ++y) {
    for (int x = 0; x < image.width_px; ++x) {
      const Eigen::Vector3i c = image.Pixel(x, y);
      green += c.y() > 120 && c.x() < 60 && c.z() < 80;
    }
  }
  EXPECT_GT(green, 500);  // two green polylines plus the legend swatch
  SegmentFigure no_grasp = fig;
  no_grasp.goals[0].grasped = false;
  const Image black = PlotSegment(no_grasp);
  int green_left = 0;
  for (int y = 0; y < black.height_px; ++y) {
    for (int x = 0; x < black.width_px; ++x) {
      const Eigen::Vector3i c = black.Pixel(x, y);
      green_left += c.y() > 120 && c.x() < 60 && c.z() < 80;
    }
  }
  EXPECT_LT(green_left, 60);  // only the legend swatch
  EXPECT_THAT(SegmentCsv(fig), StartsWith("time_to_grasp_sec,cup_red_feature*,cup_red_score*,"
                                          "plate_blue_feature,plate_blue_score\n-3,1,0,0.8,0.2\n"));
}

// Figures shaped like the paper's (synthetic numbers): docs/rendering.md shows these.
AccuracyFigure ExampleAccuracy() {
  AccuracyFigure fig;
  fig.title = "Object prediction (synthetic example)";
  const std::vector<std::pair<std::string, double>> shapes = {
      {"gaze", 1.2}, {"head", 0.7}, {"lstm-buff", 1.6}};
  for (const auto& [name, rate] : shapes) {
    AccuracyCurve c{name, 0.0, std::vector<double>(360)};
    for (int i = 0; i < 360; ++i) {
      const double t = -3.0 + i / 120.0;
      c.accuracy[i] = 0.1 + 0.85 / (1.0 + std::exp(-rate * 3.0 * (t + 1.5 - 0.3 * rate)));
      c.auc += c.accuracy[i];
    }
    fig.curves.push_back(c);
  }
  return fig;
}

CorrelationFigure ExampleCorrelation() {
  CorrelationFigure fig;
  fig.title = "Feature correlation (synthetic example)";
  fig.names = {"gaze_dist", "gaze_cum", "head_dist", "hand_dist", "hand_vel", "torso_dist"};
  fig.correlation.resize(6, 6);
  fig.correlation << 1, -0.62, 0.71, 0.45, 0.1, 0.38,  //
      -0.62, 1, -0.55, -0.3, -0.05, -0.2,              //
      0.71, -0.55, 1, 0.52, 0.08, 0.6,                 //
      0.45, -0.3, 0.52, 1, 0.33, 0.81,                 //
      0.1, -0.05, 0.08, 0.33, 1, 0.12,                 //
      0.38, -0.2, 0.6, 0.81, 0.12, 1;
  return fig;
}

SegmentFigure ExampleSegment() {
  SegmentFigure fig;
  fig.title = "One segment: gaze distance and score per goal (synthetic example)";
  fig.feature_name = "gaze distance [m]";
  fig.score_name = "score";
  for (int i = 0; i < 36; ++i) fig.times_sec.push_back(-3.0 + i / 12.0);
  for (int g = 0; g < 6; ++g) {
    GoalSeries s{"goal_" + std::to_string(g), g == 2, {}, {}};
    for (double t : fig.times_sec) {
      const double approach = 1.0 / (1.0 + std::exp(-4.0 * (t + 1.2)));
      const double d = 0.3 + 0.12 * g + 0.1 * std::sin(3.0 * t + g);
      s.feature.push_back(s.grasped ? d * (1.0 - 0.9 * approach) : d);
      s.score.push_back(s.grasped ? 0.15 + 0.8 * approach : 0.15 + 0.05 * std::cos(2.0 * t + g));
    }
    fig.goals.push_back(s);
  }
  return fig;
}

// Two predictors over ten bins: "calibrated" on the diagonal, "overconfident" below it.
ReliabilityFigure TwoReliabilities() {
  ReliabilityFigure fig;
  fig.title = "Calibration, objects (synthetic example)";
  for (int b = 0; b <= 10; ++b) fig.bin_edges.push_back(b / 10.0);
  ReliabilityCurve calibrated{"calibrated", 0.0, {}, {}, {}};
  ReliabilityCurve overconfident{"overconfident", 0.2, {}, {}, {}};
  for (int b = 0; b < 10; ++b) {
    const double mid = (b + 0.5) / 10.0;
    calibrated.ticks.push_back(b == 3 ? 0 : 100);  // bin 3 empty: skipped
    calibrated.mean_confidence.push_back(b == 3 ? 0.0 : mid);
    calibrated.accuracy.push_back(b == 3 ? 0.0 : mid);
    overconfident.ticks.push_back(50);
    overconfident.mean_confidence.push_back(mid);
    overconfident.accuracy.push_back(0.6 * mid);
  }
  fig.curves = {calibrated, overconfident};
  return fig;
}

TEST(PlotsTest, ReliabilityPointsAreDrawnAtTheirAccuracy) {
  PlotOptions options;
  const Image image = PlotReliability(TwoReliabilities(), options);
  const double f = options.font_size_px;
  const double x0 = 5.0 * f, x1 = options.width_px - 1.5 * f;
  const double y0 = 3.0 * f, y1 = options.height_px - 3.6 * f;
  // Bin 8 (mean confidence 0.85): blue (first curve) at accuracy 0.85, orange (second) at 0.51.
  const int x = static_cast<int>(std::round(x0 + 0.85 * (x1 - x0)));
  const std::vector<int> blue = RowsOfColour(image, x, {31, 119, 180});
  const std::vector<int> orange = RowsOfColour(image, x, {255, 127, 14});
  ASSERT_FALSE(blue.empty());
  ASSERT_FALSE(orange.empty());
  EXPECT_NEAR(0.5 * (blue.front() + blue.back()), y1 - 0.85 * (y1 - y0), 3.0);
  EXPECT_NEAR(0.5 * (orange.front() + orange.back()), y1 - 0.51 * (y1 - y0), 3.0);
  const std::string csv = ReliabilityCsv(TwoReliabilities());
  EXPECT_THAT(csv, StartsWith("bin_lower,bin_upper,calibrated_ticks,calibrated_confidence,"
                              "calibrated_accuracy,overconfident_ticks,"));
  EXPECT_THAT(csv, HasSubstr("\n0.3,0.4,0,,,50,0.35,0.21\n"));  // the empty bin has no values
  EXPECT_THAT(csv, HasSubstr("\nece,,0,,,0.2,,\n"));
}

TEST(PlotsTest, InvalidReliabilityFiguresNameTheCurve) {
  ReliabilityFigure fig = TwoReliabilities();
  fig.curves[1].accuracy[4] = 1.5;
  EXPECT_THAT([&] { fig.Validate(); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("curve 'overconfident' bin 4 value 1.5000 is outside [0, 1]")));
  fig = TwoReliabilities();
  fig.curves[0].ticks.pop_back();
  EXPECT_THAT([&] { fig.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("curve 'calibrated' has 9 ticks")));
  fig = TwoReliabilities();
  fig.curves[0].accuracy[3] = 7.0;  // an empty bin's values are not read
  EXPECT_NO_THROW(fig.Validate());
  fig.bin_edges = {0.0};
  EXPECT_THAT([&] { fig.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("1 bin edges")));
}

TEST(PlotsTest, ExampleFiguresForTheDocs) {
  const std::string dir = std::string(INTENTSIM_TEST_TMPDIR) + "/render_plot_examples";
  PaperPlots plots;
  plots.options.width_px = 640;
  plots.options.height_px = 420;
  plots.accuracy.emplace_back("accuracy_objects", ExampleAccuracy());
  plots.correlation.emplace_back("feature_correlation", ExampleCorrelation());
  plots.segments.emplace_back("segment_example", ExampleSegment());
  plots.reliability.emplace_back("reliability_example", TwoReliabilities());
  const std::vector<std::string> written = WritePaperPlots(plots, dir);
  ASSERT_EQ(written.size(), 8u);
  const Image image = ReadPng(dir + "/feature_correlation.png");
  EXPECT_EQ(image.width_px, 640);
  EXPECT_EQ(image.height_px, 420);
  std::ifstream csv(dir + "/accuracy_objects.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 362);  // header, 360 values, AUC
}

TEST(PlotsTest, WritePaperPlotsWritesPngAndCsvPairs) {
  const std::string dir = std::string(INTENTSIM_TEST_TMPDIR) + "/render_plots";
  std::filesystem::remove_all(dir);
  PaperPlots plots;
  plots.accuracy.emplace_back("objects", TwoCurves(0.5));
  plots.correlation.emplace_back("feature_correlation", ThreeFeatures());
  plots.segments.emplace_back("segment_p1_1_0", TwoGoals());
  const std::vector<std::string> written = WritePaperPlots(plots, dir);
  ASSERT_EQ(written.size(), 6u);
  EXPECT_EQ(written[0], dir + "/objects.png");
  EXPECT_EQ(written[5], dir + "/segment_p1_1_0.csv");
  const Image back = ReadPng(dir + "/objects.png");
  EXPECT_EQ(EncodePng(back), EncodePng(PlotAccuracy(TwoCurves(0.5))));
  std::ifstream csv(dir + "/feature_correlation.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, ",gaze,head,hand");
  plots.segments[0].first = "a/b";
  EXPECT_THAT([&] { WritePaperPlots(plots, dir); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("file stem 'a/b'")));
}

}  // namespace
}  // namespace intentsim::render
