// The synthetic humans against the real MoGaze recordings, as a user checks them: `intentsim
// stats` on the default `intentsim generate` output of several seeds (the whole MoGaze-sized data
// set each) keeps S1 and S2 inside their bands and the plausibility limits that hold today
// (docs/calibration.md, "Targets"). Minutes of motion per seed: left out of the sanitizer trees
// like the other whole-episode regressions.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_intentsim.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;

nlohmann::json StatsOfSeed(int seed) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "realism_test" / std::to_string(seed);
  fs::remove_all(dir);
  const auto gen = RunIntentsim("generate --out " + (dir / "data").string() + " --seed " +
                                std::to_string(seed) + " --threads 2");
  EXPECT_EQ(gen.exit_code, 0) << gen.err;
  const fs::path json = dir / "stats.json";
  const auto stats = RunIntentsim("stats " + (dir / "data").string() + " --json " + json.string() +
                                  " --threads 2");
  EXPECT_EQ(stats.exit_code, 0) << stats.err;
  std::ifstream in(json);
  nlohmann::json j = nlohmann::json::parse(in);
  fs::remove_all(dir / "data");
  return j;
}

TEST(RealismRegressionTest, StatisticsOfTheRealRecordingsAndPlausibilityLimitsHoldOverSeeds) {
  for (const int seed : {1, 2, 3}) {
    const nlohmann::json j = StatsOfSeed(seed);
    const nlohmann::json& all = j.at("overall");
    SCOPED_TRACE("seed " + std::to_string(seed));
    // S1 at every horizon and its mean, and S2, inside the real ranges +-15 %.
    EXPECT_TRUE(all.at("s1").at("in_band").get<bool>()) << all.at("s1").dump();
    EXPECT_TRUE(all.at("s2").at("in_band").get<bool>()) << all.at("s2").dump();
    // No head turns faster than 600 deg/s, 99.9 % of frames slower than 400 deg/s; the neck too.
    for (const char* link : {"head", "neck"}) {
      EXPECT_EQ(all.at(link).at("frames_over_limit").get<int>(), 0) << link;
      EXPECT_LE(all.at(link).at("speed_max_deg_per_sec").get<double>(), 600.0) << link;
      EXPECT_LT(all.at(link).at("speed_p999_deg_per_sec").get<double>(), 400.0) << link;
    }
    // Planted feet: the lower foot's median horizontal speed while walking under 0.1 m/s.
    EXPECT_LT(all.at("walking").at("foot_speed_median_m_per_sec").get<double>(), 0.1);
    // The elbows never close past 30 deg.
    EXPECT_GE(all.at("elbow").at("angle_min_deg").get<double>(), 30.0);
    // Placed objects lie still once settled.
    EXPECT_EQ(all.at("placed_objects").at("moved_over_limit").get<int>(), 0);
    EXPECT_LT(all.at("placed_objects").at("max_move_m").get<double>(), 0.01);
  }
}

}  // namespace
}  // namespace intentsim::apps
