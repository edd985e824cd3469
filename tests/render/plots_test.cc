#include "intentsim/render/plots.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
