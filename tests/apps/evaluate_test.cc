// `intentsim evaluate` on a small generated data set: the segment metrics of every predictor in
// the JSON (objects and macro locations, only the fields that apply), their columns in the table,
// the reliability diagram among the plots, and the same bytes for one and two threads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/run_intentsim.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::HasSubstr;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectShare(const nlohmann::json& j, const std::string& key, int segments) {
  ASSERT_TRUE(j.contains(key)) << key;
  const int count = j[key]["segments"].get<int>();
  EXPECT_GE(count, 0) << key;
  EXPECT_LE(count, segments) << key;
  EXPECT_DOUBLE_EQ(j[key]["share"].get<double>(), static_cast<double>(count) / segments) << key;
}

TEST(EvaluateCommandTest, ReportsTheSegmentMetricsOfEveryPredictorWhateverTheThreads) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "evaluate_metrics_test";
  fs::remove_all(dir);
  const std::string data = (dir / "data").string();
  const auto generated =
      RunIntentsim("generate --out " + data + " --participants 1,6 --actions 4 --threads 2");
  ASSERT_EQ(generated.exit_code, 0) << generated.err;
  const std::string model = (dir / "lstm-buff.h5").string();
  const auto trained = RunIntentsim(
      "train --data " + data + " --participants 1 --variant lstm-buff --epochs 1 --out " + model);
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  const std::string evaluate = "evaluate --data " + data + " --participants 6 --models " + model;
  const auto one = RunIntentsim(evaluate + " --threads 1 --json " + (dir / "one.json").string() +
                                " --plots " + (dir / "plots").string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = RunIntentsim(evaluate + " --threads 2 --json " + (dir / "two.json").string());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string text = ReadText(dir / "one.json");
  EXPECT_EQ(text, ReadText(dir / "two.json"));  // byte for byte

  const auto j = nlohmann::json::parse(text);
  const int segments = j["segments"]["total"].get<int>();
  ASSERT_GT(segments, 0);
  ASSERT_EQ(j["objects"].size(), 17u);  // 16 baselines and the model
  for (const char* question : {"objects", "macro"}) {
    ASSERT_EQ(j[question].size(), j["objects"].size()) << question;
    for (const auto& [name, p] : j[question].items()) {
      SCOPED_TRACE(std::string(question) + " " + name);
      const bool is_model = name == "lstm-buff";
      EXPECT_EQ(p["confidence"], !is_model                          ? "none"
                                 : std::string(question) == "macro" ? "answer"
                                                                    : "per_class");
      EXPECT_EQ(p["segments"].get<int>(), segments);
      EXPECT_GT(p["ticks"].get<long long>(), 0);
      ExpectShare(p, "right_at_least_once", segments);
      ExpectShare(p, "right_at_last_tick", segments);
      const auto& stays = p["stays_right_sec"];
      EXPECT_EQ(stays["segments"], p["right_at_last_tick"]["segments"]);
      for (const char* q : {"q1", "median", "q3"}) {
        ASSERT_TRUE(stays.contains(q)) << q;
        if (stays["segments"].get<int>() == 0) {
          EXPECT_TRUE(stays[q].is_null()) << q;
        } else {
          EXPECT_GT(stays[q].get<double>(), 0.0) << q;
          EXPECT_LE(stays[q].get<double>(), 3.0) << q;
        }
      }
      if (stays["segments"].get<int>() > 0) {
        EXPECT_LE(stays["q1"].get<double>(), stays["median"].get<double>());
        EXPECT_LE(stays["median"].get<double>(), stays["q3"].get<double>());
      }
      // Only what applies: a baseline's scores are no probabilities.
      EXPECT_EQ(p.contains("threshold_curve"), is_model);
      EXPECT_EQ(p.contains("calibration"), is_model && std::string(question) == "objects");
      if (p.contains("threshold_curve")) {
        const auto& curve = p["threshold_curve"];
        ASSERT_EQ(curve.size(), 10u);
        EXPECT_DOUBLE_EQ(curve[0]["threshold"].get<double>(), 0.0);
        EXPECT_DOUBLE_EQ(curve[9]["threshold"].get<double>(), 0.9);
        EXPECT_EQ(curve[0]["answered"], p["ticks"]);
        EXPECT_DOUBLE_EQ(curve[0]["coverage"].get<double>(), 1.0);
        for (size_t t = 1; t < curve.size(); ++t) {
          EXPECT_LE(curve[t]["answered"].get<long long>(),
                    curve[t - 1]["answered"].get<long long>());
          EXPECT_TRUE(curve[t].contains("accuracy"));
        }
      }
      if (p.contains("calibration")) {
        const auto& c = p["calibration"];
        EXPECT_EQ(c["ticks"], p["ticks"]);
        EXPECT_GE(c["brier"].get<double>(), 0.0);
        EXPECT_LE(c["brier"].get<double>(), 10.0);
        EXPECT_GE(c["ece"].get<double>(), 0.0);
        EXPECT_LE(c["ece"].get<double>(), 1.0);
        ASSERT_EQ(c["bins"].size(), 10u);
        long long binned = 0;
        for (const auto& b : c["bins"]) binned += b["ticks"].get<long long>();
        EXPECT_EQ(binned, c["ticks"].get<long long>());
      }
    }
  }
  // The table's metric columns, and the reliability diagram beside the other plots.
  EXPECT_THAT(one.out, HasSubstr("stays [s]"));
  EXPECT_THAT(one.out, HasSubstr("Brier"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "reliability.png"));
  EXPECT_THAT(ReadText(dir / "plots" / "reliability.csv"),
              HasSubstr("bin_lower,bin_upper,lstm-buff_ticks,lstm-buff_confidence"));
}

}  // namespace
}  // namespace intentsim::apps
