// The statistics of `intentsim stats` on recordings whose answers can be worked out by hand: a
// person translating at constant velocity, turning at a known rate, looking at a known angle from
// the head; the selection rules of the published protocols; placed objects; the folder runs.
#include "intentsim/sim/motion_stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/test_recordings.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::ContainsRegex;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kFps = 120.0;
constexpr int kFrames = 1200;
constexpr double kDeg = test::kPi / 180.0;

// 1200 frames: an approach [0, 399], a carry of cup_red [400, 799] and a last approach
// [800, 1199], which the protocols leave out.
Recording ThreeSegments(const std::string& name = "p2_1") {
  Recording rec = test::StandingLookingAtCup(kFrames, name);
  rec.segments = {{0, 399, "null"}, {400, 799, "cup_red"}, {800, 1199, "null"}};
  return rec;
}

// The person moves along world +X at `v` m/s from frame `from` on.
void Translate(Recording* rec, double v, int from = 0) {
  for (int i = from; i < rec->num_frames(); ++i) rec->joints(i, 0) = v * (i - from) / kFps;
}

// Gaze samples of frames [from, to] point `angle` radians to the left of the head's forward
// axis (world +X), at confidence `conf`.
void SetGaze(Recording* rec, int from, int to, double angle, double conf = 0.9) {
  for (int i = from; i <= to; ++i) {
    rec->gaze->samples.row(i).segment<4>(2) << 0.0, 1000.0 * std::sin(angle),
        1000.0 * std::cos(angle), conf;
  }
}

StatsParams ExactGaze() {
  StatsParams p;
  p.humoro_gaze_direction = false;
  return p;
}

MotionStats Stats(const Recording& rec, const StatsParams& params = ExactGaze()) {
  return ComputeMotionStats(HumanModel::MoGaze(), rec, params);
}

TEST(MotionStatsTest, ConstantVelocityGivesAForecastErrorLinearInTheHorizon) {
  Recording rec = ThreeSegments();
  const double v = 0.9;
  Translate(&rec, v);
  const MotionStats s = Stats(rec);
  EXPECT_EQ(s.segments, 2);
  EXPECT_EQ(s.segments_kept, 2);
  EXPECT_EQ(s.segments_s1, 2);
  // 400 frames = 100 samples at 30 Hz = 61 windows of 40 samples, in each of two segments.
  EXPECT_EQ(s.forecast_windows, 122);
  // Every joint moves v / 30 metres per 30 Hz sample: horizon k is v k / 30 away.
  for (int k = 1; k <= 30; ++k) {
    ASSERT_TRUE(s.ForecastErrorMm(k));
    EXPECT_NEAR(*s.ForecastErrorMm(k), 1000.0 * v * k / 30.0, 1e-9) << "k = " << k;
  }
  EXPECT_NEAR(*s.ForecastErrorMm(3), 90.0, 1e-9);  // 100 ms
  EXPECT_NEAR(*s.MeanForecastErrorMm(), 1000.0 * v * 15.5 / 30.0, 1e-9);
  EXPECT_FALSE(s.ForecastErrorMm(31));
}

TEST(MotionStatsTest, ShortSegmentsAreKeptButGiveNoForecastWindow) {
  Recording rec = test::StandingLookingAtCup(400);
  // 156 frames = 39 samples at 30 Hz: one short of a window; 160 frames = 40 samples: one window.
  rec.segments = {{0, 155, "null"}, {156, 315, "cup_red"}, {316, 399, "null"}};
  Translate(&rec, 1.0);
  const MotionStats s = Stats(rec);
  EXPECT_EQ(s.segments_kept, 2);
  EXPECT_EQ(s.segments_s1, 1);
  EXPECT_EQ(s.forecast_windows, 1);
}

TEST(MotionStatsTest, TheLastSegmentIsLeftOut) {
  // The person moves only in the last segment: nothing the protocols look at moves.
  Recording rec = ThreeSegments();
  Translate(&rec, 1.5, 800);
  const MotionStats s = Stats(rec);
  EXPECT_EQ(s.segments, 2);
  EXPECT_EQ(*s.ForecastErrorMm(30), 0.0);
  // The plausibility statistics look at every frame, the last segment's as well.
  EXPECT_NEAR(*s.wrist_speed_m_per_sec.max(), 1.5, 1e-9);
}

TEST(MotionStatsTest, HeadGazeAngleIsTheAngleOfTheGazeFromTheHeadsForwardAxis) {
  Recording rec = ThreeSegments();
  SetGaze(&rec, 0, kFrames - 1, 20 * kDeg);
  const MotionStats exact = Stats(rec);
  ASSERT_TRUE(exact.HeadGazeAngleDeg());
  EXPECT_NEAR(*exact.HeadGazeAngleDeg(), 20.0, 1e-9);
  // Each 400-frame segment is cut to its last 361 frames, every 4th: 91 samples.
  EXPECT_EQ(exact.head_gaze_samples, 2 * 91);
  // humoro's normalize(R g - p) leans the ray by the goggles' position over |g| = 1000.
  const MotionStats humoro = Stats(rec, StatsParams{});
  EXPECT_NE(*humoro.HeadGazeAngleDeg(), *exact.HeadGazeAngleDeg());
  EXPECT_NEAR(*humoro.HeadGazeAngleDeg(), 20.0, 0.15);
}

TEST(MotionStatsTest, LowConfidenceSamplesHoldThePreviousDirection) {
  Recording rec = ThreeSegments();
  SetGaze(&rec, 0, kFrames - 1, 10 * kDeg);
  // 40 bad samples looking 90 degrees away, inside the kept part of both segments.
  SetGaze(&rec, 200, 239, 90 * kDeg, 0.3);
  SetGaze(&rec, 600, 639, 90 * kDeg, 0.59);
  const MotionStats s = Stats(rec);
  EXPECT_EQ(s.segments_kept, 2);
  EXPECT_NEAR(*s.HeadGazeAngleDeg(), 10.0, 1e-9);
  // At confidence 0.6 they are good samples and count as they are.
  SetGaze(&rec, 200, 239, 90 * kDeg, 0.6);
  EXPECT_GT(*Stats(rec).HeadGazeAngleDeg(), 12.0);
}

TEST(MotionStatsTest, SegmentsAreTrimmedToTheirFirstAndLastGoodGazeSample) {
  Recording rec = ThreeSegments();
  SetGaze(&rec, 0, 9, 0.0, 0.1);
  SetGaze(&rec, 395, 399, 0.0, 0.5);
  rec.gaze->samples(500, 4) = std::nan("");  // no direction: a bad sample whatever its confidence
  const std::vector<ActionWindow> windows = SelectActionWindows(rec, StatsParams{});
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_EQ(windows[0].segment, 0);
  EXPECT_EQ(windows[0].start, 10);
  EXPECT_EQ(windows[0].end, 394);
  EXPECT_EQ(windows[1].start, 400);
  EXPECT_EQ(windows[1].end, 799);
}

TEST(MotionStatsTest, ASegmentNeedsEightyPercentGoodSamples) {
  Recording rec = ThreeSegments();
  // The carry [400, 799]: 80 bad samples of 400 leave exactly 80 % good; 81 are too many.
  SetGaze(&rec, 450, 529, 0.0, 0.2);
  EXPECT_EQ(SelectActionWindows(rec, StatsParams{}).size(), 2u);
  SetGaze(&rec, 530, 530, 0.0, 0.2);
  const auto windows = SelectActionWindows(rec, StatsParams{});
  ASSERT_EQ(windows.size(), 1u);
  EXPECT_EQ(windows[0].segment, 0);
  EXPECT_EQ(Stats(rec).segments_kept, 1);
  // Without gaze nothing is kept; the plausibility statistics still count every frame.
  rec.gaze.reset();
  const MotionStats s = Stats(rec);
  EXPECT_EQ(s.segments_kept, 0);
  EXPECT_EQ(s.forecast_windows, 0);
  EXPECT_FALSE(s.HeadGazeAngleDeg());
  EXPECT_EQ(s.frames, kFrames);
}

TEST(MotionStatsTest, HeadTurningAtAKnownRate) {
  for (const double rate_deg : {300.0, 720.0}) {
    Recording rec = ThreeSegments();
    for (int i = 0; i < kFrames; ++i) rec.joints(i, 5) = test::kPi / 2 + rate_deg * kDeg * i / kFps;
    const MotionStats s = Stats(rec);
    EXPECT_NEAR(*s.head_speed_deg_per_sec.max(), rate_deg, 1e-6);
    EXPECT_NEAR(*s.head_speed_deg_per_sec.Quantile(0.999), rate_deg, 1e-6);
    EXPECT_NEAR(*s.neck_speed_deg_per_sec.max(), rate_deg, 1e-6);
    EXPECT_EQ(s.head_speed_deg_per_sec.count(), kFrames - 1);
    EXPECT_EQ(s.head_frames_over_limit, rate_deg > 600 ? kFrames - 1 : 0);
    // The turn is about the vertical: the head stays level and the pelvis in place.
    EXPECT_NEAR(*s.head_elevation_deg.Quantile(0.5), 0.0, 1e-6);
    EXPECT_EQ(s.walking_frames, 0);
  }
}

TEST(MotionStatsTest, GazeElevation) {
  Recording rec = ThreeSegments();
  // Tracker +x is world down: the gaze 25 degrees below the horizontal.
  for (int i = 0; i < kFrames; ++i) {
    rec.gaze->samples.row(i).segment<3>(2) << 1000.0 * std::sin(25 * kDeg), 0.0,
        1000.0 * std::cos(25 * kDeg);
  }
  const MotionStats s = Stats(rec);
  EXPECT_NEAR(*s.gaze_elevation_deg.Quantile(0.5), -25.0, 1e-6);
  EXPECT_EQ(s.gaze_elevation_deg.count(), kFrames);
}

TEST(MotionStatsTest, WalkingAndFeetSlidingWithTheBody) {
  Recording rec = ThreeSegments();
  const double v = 1.2;
  Translate(&rec, v);
  MotionStats s = Stats(rec);
  EXPECT_EQ(s.walking_frames, kFrames);
  EXPECT_NEAR(*s.walking_speed_m_per_sec.Quantile(0.5), v, 1e-9);
  // Both feet go along with the pelvis: the lower one skates at the walking speed.
  EXPECT_NEAR(*s.foot_speed_m_per_sec.Quantile(0.5), v, 1e-9);
  EXPECT_NEAR(*s.wrist_speed_m_per_sec.max(), v, 1e-9);
  EXPECT_NEAR(*s.wrist_speed_m_per_sec.Quantile(0.999), v, 1e-9);
  EXPECT_EQ(s.wrist_speed_m_per_sec.count(), 2 * (kFrames - 1));
  // One grasp (the end of the first approach): the right wrist's peak before it.
  ASSERT_EQ(s.pregrasp_peak_speed_m_per_sec.size(), 1u);
  EXPECT_NEAR(*s.MedianPregraspPeak(), v, 1e-9);
  // Slower than the threshold is not walking.
  Translate(&rec, 0.2);
  s = Stats(rec);
  EXPECT_EQ(s.walking_frames, 0);
  EXPECT_FALSE(s.foot_speed_m_per_sec.Quantile(0.5));
}

TEST(MotionStatsTest, ElbowIncludedAngle) {
  Recording rec = ThreeSegments();
  const double bend = 100 * kDeg;
  const int l_elbow_rot_z = 3 + 3 * static_cast<int>(HumanJoint::kLElbow) + 2;
  for (int i = 600; i < kFrames; ++i) rec.joints(i, l_elbow_rot_z) = bend;
  // The upper arm points back from the elbow along -t_elbow, the forearm along R_z t_wrist.
  const BoneOffsets t = HumanModel::MoGaze().default_offsets();
  const Eigen::Vector3d upper = -t.col(static_cast<int>(HumanJoint::kLElbow));
  const Eigen::Vector3d fore = Eigen::AngleAxisd(bend, Eigen::Vector3d::UnitZ()) *
                               t.col(static_cast<int>(HumanJoint::kLWrist));
  const double expected = std::acos(upper.normalized().dot(fore.normalized())) / kDeg;
  const MotionStats s = Stats(rec);
  EXPECT_NEAR(expected, 80.0, 0.5);
  EXPECT_NEAR(*s.elbow_angle_deg.min(), expected, 1e-6);
  EXPECT_NEAR(*s.elbow_angle_deg.Quantile(0.001), expected, 1e-6);
  EXPECT_EQ(s.elbow_angle_deg.count(), 2 * kFrames);
  EXPECT_GT(*s.elbow_angle_deg.max(), 179.0);  // the straight right arm
}

TEST(MotionStatsTest, PlacedObjectsMovingAfterTheyHaveSettled) {
  Recording rec = test::StandingLookingAtCup(kFrames);
  rec.segments = {{0, 399, "null"},
                  {400, 599, "cup_red"},
                  {600, 899, "null"},
                  {900, 1099, "cup_red"},
                  {1100, 1199, "null"}};
  BodyTrajectory& cup = rec.bodies[1].poses;
  ASSERT_EQ(rec.bodies[1].name, "cup_red");
  // Released at 599; settles 4 mm away by frame 620 (before 0.5 s have passed, frame 659);
  // slides 2.5 cm further at 700; is carried 0.5 m from frame 900 on, after its next grasp.
  for (int i = 620; i < kFrames; ++i) cup(i, 0) += 0.004;
  for (int i = 700; i < kFrames; ++i) cup(i, 0) += 0.025;
  for (int i = 900; i < kFrames; ++i) cup(i, 1) += 0.5;
  const MotionStats s = Stats(rec);
  EXPECT_EQ(s.releases, 2);
  EXPECT_NEAR(s.placed_max_move_m, 0.025, 1e-12);
  EXPECT_EQ(s.releases_moved, 1);
  EXPECT_NEAR(s.settling_max_m, 0.004, 1e-12);
  // A release too close to the end for a settled pose does not count.
  rec.segments[3].end = 1160;
  rec.segments.back().start = 1161;
  EXPECT_EQ(Stats(rec).releases, 1);
}

TEST(MotionStatsTest, GazeOnTheGraspedObjectBeforeTheGrasp) {
  Recording rec = ThreeSegments();
  test::AddStillBody(&rec, "cup_green", {1.6, 1.3, 1.55});
  MotionStats s = Stats(rec);  // straight ahead, at cup_red, which is grasped at frame 399
  EXPECT_EQ(s.grasps_with_gaze, 1);
  EXPECT_EQ(s.grasps_gaze_on_target, 1);
  // At cup_green 0.5 m to the left at frame 399 - 42 (350 ms before the grasp) only.
  SetGaze(&rec, 357, 357, std::atan2(0.5, 1.5));
  s = Stats(rec);
  EXPECT_EQ(s.grasps_with_gaze, 1);
  EXPECT_EQ(s.grasps_gaze_on_target, 0);
  SetGaze(&rec, 357, 357, 0.0, 0.1);
  EXPECT_EQ(Stats(rec).grasps_with_gaze, 0);
}

TEST(MotionStatsTest, ContactsNeedASceneAndCountFramesInTheFurniture) {
  Recording rec = ThreeSegments();
  // The last 200 frames stand in the middle of the table, whose top cuts through the thighs.
  for (int i = 1000; i < kFrames; ++i) {
    rec.joints(i, 0) = 0.6;
    rec.joints(i, 1) = 2.2;
  }
  StatsParams params = ExactGaze();
  params.contacts = true;
  params.contact_step = 10;
  EXPECT_THAT([&] { ComputeMotionStats(HumanModel::MoGaze(), rec, params); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("needs a scene")));
  const SceneModel scene = SceneModel::Default();
  const MotionStats s = ComputeMotionStats(HumanModel::MoGaze(), rec, params, &scene);
  ASSERT_TRUE(s.contacts);
  EXPECT_EQ(s.contacts->frames_checked, kFrames / 10);
  EXPECT_EQ(s.contacts->frames_over_2cm, 20);
  ASSERT_TRUE(s.contacts->deepest);
  EXPECT_EQ(s.contacts->deepest->body, "table");
  EXPECT_GE(s.contacts->deepest->frame, 1000);
  EXPECT_FALSE(Stats(rec).contacts);
}

TEST(MotionStatsTest, ParamsAreValidated) {
  StatsParams p;
  p.min_good_share = 1.5;
  EXPECT_THAT([&] { p.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("StatsParams::min_good_share = 1.5")));
  p = StatsParams{};
  p.predicted_samples = 20;
  EXPECT_THAT([&] { p.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("predicted_samples >= 30")));
}

TEST(HistogramTest, QuantilesWithinABinAndExactForAConstant) {
  Histogram h(0.0, 1000.0, 0.01);
  for (int i = 0; i < 1000; ++i) h.Add(i);
  EXPECT_NEAR(*h.Quantile(0.5), 499.5, 0.01);
  EXPECT_NEAR(*h.Quantile(0.999), 998.0, 0.01);
  EXPECT_EQ(*h.Quantile(0.0), 0.0);
  EXPECT_EQ(*h.Quantile(1.0), 999.0);
  EXPECT_EQ(*h.max(), 999.0);
  Histogram c(0.0, 10.0, 0.5);
  for (int i = 0; i < 7; ++i) c.Add(1.2345);
  EXPECT_EQ(*c.Quantile(0.3), 1.2345);
  // Values beyond the range land in the end bins; min and max stay exact.
  c.Add(-3.0);
  c.Add(25.0);
  EXPECT_EQ(*c.min(), -3.0);
  EXPECT_EQ(*c.max(), 25.0);
  EXPECT_EQ(c.count(), 9);
  Histogram merged(0.0, 10.0, 0.5);
  merged.Merge(c);
  merged.Merge(c);
  EXPECT_EQ(merged.count(), 18);
  EXPECT_EQ(*merged.min(), -3.0);
  EXPECT_FALSE(Histogram(0.0, 1.0, 0.1).Quantile(0.5));
  EXPECT_THROW(merged.Merge(Histogram(0.0, 10.0, 0.25)), std::invalid_argument);
  EXPECT_THROW(Histogram(1.0, 1.0, 0.1), std::invalid_argument);
}

// A folder of three recordings: p1_1 moving at 0.5 m/s, p3_1 without gaze and p7_2 at 1 m/s.
fs::path WriteFolder(const std::string& name) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "motion_stats_test" / name;
  fs::remove_all(dir);
  Recording a = ThreeSegments("p1_1");
  Translate(&a, 0.5);
  test::WriteInto(dir, a);
  Recording b = ThreeSegments("p3_1");
  b.gaze.reset();
  test::WriteInto(dir, b);
  Recording c = ThreeSegments("p7_2");
  Translate(&c, 1.0);
  SetGaze(&c, 0, kFrames - 1, 15 * kDeg);
  test::WriteInto(dir, c);
  return dir;
}

TEST(FolderStatsTest, TheProtocolsLeaveOutP31AndP72) {
  const fs::path dir = WriteFolder("skip");
  const StatsSummary s = ComputeFolderStats(dir.string(), {}, ExactGaze());
  EXPECT_THAT(s.skipped, ElementsAre("p3_1", "p7_2"));
  ASSERT_EQ(s.recordings.size(), 1u);
  EXPECT_EQ(s.recordings[0].name, "p1_1");
  EXPECT_NEAR(*s.overall.ForecastErrorMm(30), 500.0, 1e-9);

  StatsParams all = ExactGaze();
  all.skip_recordings.clear();
  const StatsSummary t = ComputeFolderStats(dir.string(), {}, all);
  EXPECT_TRUE(t.skipped.empty());
  ASSERT_EQ(t.recordings.size(), 3u);
  ASSERT_EQ(t.participants.size(), 3u);
  EXPECT_EQ(t.participants[1].first, 3);
  EXPECT_EQ(t.participants[1].second.segments_kept, 0);  // no gaze
  // Overall: the windows of p1_1 and p7_2, half of them at each speed.
  EXPECT_EQ(t.overall.forecast_windows, 2 * 122);
  EXPECT_NEAR(*t.overall.ForecastErrorMm(30), 750.0, 1e-9);
  EXPECT_NEAR(*t.overall.HeadGazeAngleDeg(), 7.5, 1e-9);
  EXPECT_EQ(t.overall.frames, 3 * kFrames);
  // One participant only.
  const StatsSummary u = ComputeFolderStats(dir.string(), {7}, all);
  ASSERT_EQ(u.recordings.size(), 1u);
  EXPECT_EQ(u.recordings[0].name, "p7_2");
}

TEST(FolderStatsTest, ResultsDoNotDependOnTheThreadCount) {
  const fs::path dir = WriteFolder("threads");
  StatsParams params;
  params.skip_recordings.clear();
  const StatsSummary one = ComputeFolderStats(dir.string(), {}, params, 1);
  const StatsSummary three = ComputeFolderStats(dir.string(), {}, params, 3);
  ASSERT_EQ(one.recordings.size(), three.recordings.size());
  for (size_t r = 0; r < one.recordings.size(); ++r) {
    EXPECT_EQ(one.recordings[r].name, three.recordings[r].name);
  }
  EXPECT_EQ(one.overall.forecast_error_sum_m, three.overall.forecast_error_sum_m);
  EXPECT_EQ(one.overall.head_gaze_sum_deg, three.overall.head_gaze_sum_deg);
  EXPECT_EQ(one.overall.wrist_speed_m_per_sec.Quantile(0.999),
            three.overall.wrist_speed_m_per_sec.Quantile(0.999));
  EXPECT_EQ(FormatStatsTable(one, params), FormatStatsTable(three, params));
}

TEST(FolderStatsTest, ErrorsNameTheFolderOrTheParticipant) {
  EXPECT_THAT([] { ComputeFolderStats("/nonexistent/stats", {}, StatsParams{}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("/nonexistent/stats: not a folder")));
  const fs::path empty = fs::path(INTENTSIM_TEST_TMPDIR) / "motion_stats_test" / "empty";
  fs::create_directories(empty);
  EXPECT_THAT([&] { ComputeFolderStats(empty.string(), {}, StatsParams{}); },
              ThrowsMessage<std::runtime_error>(HasSubstr("no recordings")));
  const fs::path dir = WriteFolder("errors");
  EXPECT_THAT(
      [&] {
        ComputeFolderStats(dir.string(), {1, 9}, StatsParams{});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("participant 9 has no recording")));
  EXPECT_THAT(
      [&] { ComputeFolderStats(dir.string(), {3}, StatsParams{}); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("every selected recording is skipped")));
}

TEST(FolderStatsTest, TheTableMarksFiguresInsideAndOutsideTheirBands) {
  const fs::path dir = WriteFolder("table");
  const StatsSummary s = ComputeFolderStats(dir.string(), {}, ExactGaze());
  const std::string table = FormatStatsTable(s, ExactGaze());
  // p1_1 at 0.5 m/s: 16.7 mm per sample, 50.0 at 100 ms (band 51.2-78.1: out) and 500.0 at
  // 1000 ms (band 505.9-790.0: out); 333.3 at 600 ms is not reported, 250.0 at 500 ms is out.
  EXPECT_THAT(table, HasSubstr("S1 zero-velocity forecast error"));
  EXPECT_THAT(table, HasSubstr("    50.0 OUT"));
  EXPECT_THAT(table, ContainsRegex("\n  real p1 +64\\.9 +130\\.7 "));
  EXPECT_THAT(table, ContainsRegex("\nreal range +60\\.2-67\\.9 +121\\.1-137\\.7 "));
  // S2: the gaze straight ahead, 0 degrees, out of the band 11.0-25.8.
  EXPECT_THAT(table, HasSubstr("band: real range 13.0-22.4 +-15% = 11.0-25.8"));
  EXPECT_THAT(table, ContainsRegex("\np1_1 +[0-9]+ +0\\.0 OUT"));
  EXPECT_THAT(table, HasSubstr("13.9 / 17.7"));
  // The wrists at 0.5 m/s are within their limit.
  EXPECT_THAT(table, HasSubstr("wrist speed max, m/s"));
  EXPECT_THAT(table, ContainsRegex("wrist speed max, m/s +0\\.50 ok "));
  EXPECT_THAT(table, ContainsRegex("elbow included angle min, deg +1[0-9][0-9]\\.[0-9] ok "));
  // The band: 15 % below the real range's low end to 15 % above its high end.
  EXPECT_TRUE(InRealBand(51.18, 60.2, 67.9));
  EXPECT_FALSE(InRealBand(51.16, 60.2, 67.9));
  EXPECT_TRUE(InRealBand(78.08, 60.2, 67.9));
  EXPECT_FALSE(InRealBand(78.09, 60.2, 67.9));
}

}  // namespace
}  // namespace intentsim::sim
