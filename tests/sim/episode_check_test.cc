#include "intentsim/sim/episode_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "intentsim/predictor/features.h"

namespace intentsim::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr const char* kGazeLed = R"({
  "name": "gaze-led reach", "participant": 1, "seed": 11,
  "actions": [{"object": "cup_red", "placement": "table_cup1", "gaze_lead_sec": 1.2, "idle_sec": 1.1}],
  "expect": [
    {"predictor": "gaze", "predicts": "cup_red", "from_sec": -1.0, "to_sec": 0.0},
    {"predictor": "gaze", "macro": "laiva_shelf", "at_sec": -0.5},
    {"gaze_hits": "cup_red"}
  ]
})";

// A deliberately broken predictor: the wrapped predictor's scores moved one goal on, so it names
// the wrong goal whenever the wrapped one is sure.
class ShuffledPredictor : public predictor::Predictor {
 public:
  explicit ShuffledPredictor(std::unique_ptr<predictor::Predictor> inner)
      : inner_(std::move(inner)) {}
  const std::string& name() const override { return inner_->name(); }
  void Reset(const predictor::GoalSet& goals) override {
    inner_->Reset(goals);
    scores_.resize(goals.size());
  }
  void Update(const predictor::Frame& frame) override {
    inner_->Update(frame);
    const Eigen::VectorXd& s = inner_->scores();
    for (Eigen::Index g = 0; g < s.size(); ++g) scores_[(g + 1) % s.size()] = s[g];
  }
  const Eigen::VectorXd& scores() const override { return scores_; }

 private:
  std::unique_ptr<predictor::Predictor> inner_;
  Eigen::VectorXd scores_;
};

TEST(EpisodeCheckTest, GazeLedReachPassesWithTheRealPredictors) {
  const Episode e = Episode::Parse(kGazeLed, "inline.json", ".");
  ASSERT_EQ(e.spec.script.size(), 1u);
  EXPECT_EQ(e.spec.script[0].gaze_lead_sec, 1.2);
  const EpisodeResult r = RunEpisode(e, DefaultPredictors(e));
  ASSERT_EQ(r.results.size(), 3u);
  for (const auto& x : r.results) EXPECT_TRUE(x.passed) << x.expectation.text << ": " << x.observed;
  EXPECT_TRUE(r.passed());
  EXPECT_THAT(FormatEpisodeResult(r), HasSubstr("PASS gaze-led reach"));
}

TEST(EpisodeCheckTest, ABrokenPredictorFailsTheSameEpisode) {
  const Episode e = Episode::Parse(kGazeLed, "inline.json", ".");
  const PredictorFactory real = DefaultPredictors(e);
  const PredictorFactory broken = [&](const std::string& name) {
    return std::make_unique<ShuffledPredictor>(real(name));
  };
  const EpisodeResult r = RunEpisode(e, broken);
  EXPECT_FALSE(r.passed());
  EXPECT_FALSE(r.results[0].passed);
  EXPECT_THAT(r.results[0].observed, HasSubstr("first miss at -1.00 s"));
  EXPECT_TRUE(r.results[2].passed);  // the gaze hits do not depend on the predictor
  EXPECT_THAT(FormatEpisodeResult(r), HasSubstr("FAIL  gaze predicts cup_red"));
}

TEST(EpisodeCheckTest, SameEpisodeTwiceGivesTheSameObservations) {
  const Episode e = Episode::Parse(kGazeLed, "inline.json", ".");
  const EpisodeResult a = RunEpisode(e, DefaultPredictors(e));
  const EpisodeResult b = RunEpisode(e, DefaultPredictors(e));
  ASSERT_EQ(a.results.size(), b.results.size());
  EXPECT_EQ(a.frames, b.frames);
  for (size_t i = 0; i < a.results.size(); ++i)
    EXPECT_EQ(a.results[i].observed, b.results[i].observed);
}

TEST(EpisodeCheckTest, ErrorsNameTheFieldAndTheReason) {
  auto parse = [](const std::string& text) { Episode::Parse(text, "bad.json", "."); };
  EXPECT_THAT(
      [&] { parse(R"({"name": "x", "colour": 1})"); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("episode bad.json: colour: unknown field")));
  EXPECT_THAT(
      [&] {
        parse(
            R"({"name": "x", "actions": [{"object": "cup_purple", "placement": "table_cup1"}], "expect": [{"gaze_hits": "jug"}]})");
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("actions[0].object: 'cup_purple' is not a goal of scene")));
  EXPECT_THAT(
      [&] {
        parse(
            R"({"name": "x", "actions": [{"object": "jug", "placement": "nowhere"}], "expect": [{"gaze_hits": "jug"}]})");
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("actions[0].placement: 'nowhere' is not a placement")));
  EXPECT_THAT(
      [&] {
        parse(
            R"({"name": "x", "actions": [{"object": "jug", "placement": "table_centre"}], "expect": [{"predictor": "gazz", "predicts": "jug"}]})");
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("expect[0].predictor: 'gazz' is neither a baseline")));
  EXPECT_THAT(
      [&] {
        parse(
            R"({"name": "x", "actions": [{"object": "jug", "placement": "table_centre"}], "expect": [{"predictor": "gaze", "predicts": "jug", "from_sec": -1, "to_sec": 0.5}]})");
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("must be non-empty, end at or before the grasp")));
  EXPECT_THAT(
      [&] {
        parse(
            R"({"name": "x", "actions": [{"object": "jug", "placement": "table_centre"}], "expect": [{"predictor": "gaze", "predicts": "jug", "macro": "table"}]})");
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("needs exactly one of predicts")));
  EXPECT_THAT(
      [&] {
        parse(
            R"({"name": "x", "actions": [{"object": "jug", "placement": "table_centre"}], "expect": [{"action": 3, "gaze_hits": "jug"}]})");
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("expect[0].action: 3 is not an action index")));
  EXPECT_THAT(
      [] { Episode::Load("/nonexistent/episode.json"); },
      ThrowsMessage<std::runtime_error>(HasSubstr("/nonexistent/episode.json: cannot open")));
}

// Found by episode_fuzz (tests/fuzz/regressions/episode_fuzz/): a number beyond double escaped as
// the JSON library's out_of_range, and a float or too large integer where a whole number belongs
// was converted with a plain cast (undefined behaviour, or a silent wrap).
TEST(EpisodeCheckTest, RejectsNumbersTheFieldsCannotHold) {
  auto parse = [](const std::string& fields, const std::string& expect) {
    Episode::Parse(R"({"name": "x", )" + fields +
                       R"(, "actions": [{"object": "jug", "placement": "table_centre"}], )" +
                       R"("expect": [)" + expect + "]}",
                   "bad.json", ".");
  };
  const std::string hit = R"({"gaze_hits": "jug"})";
  EXPECT_THAT([&] { parse(R"("seed": 1e400)", hit); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("episode bad.json: (file): not valid JSON: ")));
  EXPECT_THAT([&] { parse(R"("seed": 8.9e34)", hit); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("seed: expected an integer from 0 to 18446744073709551615")));
  EXPECT_THAT([&] { parse(R"("seed": -1)", hit); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("seed: expected an integer")));
  EXPECT_THAT([&] { parse(R"("participant": 4294967297)", hit); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("participant: expected an integer from -2147483648 to 2147483647")));
  EXPECT_THAT(
      [&] { parse(R"("seed": 2)", R"({"action": 0.5, "gaze_hits": "jug"})"); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("expect[0].action: expected an integer")));
  // Found in review: a window far before the grasp overflowed the frame arithmetic.
  EXPECT_THAT(
      [&] {
        parse(R"("seed": 2)", R"({"predictor": "gaze", "predicts": "jug", "from_sec": -1e300})");
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("window [-1e+300, 0) s must be non-empty, end at or before the grasp (to_sec "
                    "<= 0) and start at most 600 s before it")));
  EXPECT_NO_THROW(parse(R"("seed": 18446744073709551615, "participant": 7)",
                        R"({"predictor": "gaze", "predicts": "jug", "from_sec": -600})"));
}

TEST(EpisodeCheckTest, TheShippedSuiteCoversTheRequiredSituations) {
  // At least 12 episodes; among them a second scene and a participant without gaze.
  const std::filesystem::path dir = std::filesystem::path(INTENTSIM_SOURCE_DIR) / "scenes/episodes";
  int episodes = 0, other_scene = 0, without_gaze = 0, with_distractor = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const Episode e = Episode::Load(entry.path().string());
    ++episodes;
    other_scene += e.scene.name() != "mogaze";
    without_gaze += !e.participant.has_gaze;
    for (const auto& a : e.spec.script) with_distractor += !a.distractors.empty();
  }
  EXPECT_GE(episodes, 12);
  EXPECT_GE(other_scene, 1);
  EXPECT_GE(without_gaze, 1);
  EXPECT_GE(with_distractor, 1);
}

}  // namespace
}  // namespace intentsim::sim
