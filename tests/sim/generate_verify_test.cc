// VerifyDataSet: the shards' folders of one data set, complete or with a shard, a recording, a
// file or the parameters wrong, each problem named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "intentsim/sim/generator.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Three one-session recordings (p1_1, p2_1, p3_1: p3 has no gaze) of 2 actions in `shards`
// folders <root>/shard-K, every shard into its own folder as the cluster jobs write them.
std::vector<std::string> WriteShards(const fs::path& root, int shards, std::uint64_t seed = 4) {
  fs::remove_all(root);
  std::vector<std::string> dirs;
  for (int k = 1; k <= shards; ++k) {
    GenerateOptions o;
    o.out_dir = (root / ("shard-" + std::to_string(k))).string();
    o.participants = {1, 2, 3};
    o.mogaze_sessions = false;
    o.actions_per_recording = 2;
    o.seed = seed;
    o.shard_index = k;
    o.shard_count = shards;
    Generate(o);
    dirs.push_back(o.out_dir);
  }
  return dirs;
}

fs::path Root(const std::string& name) {
  return fs::path(INTENTSIM_TEST_TMPDIR) / "generate_verify" / name;
}

TEST(GenerateVerifyTest, CompleteShardsPass) {
  const std::vector<std::string> dirs = WriteShards(Root("complete"), 2);
  const VerifySummary s = VerifyDataSet(dirs);
  EXPECT_TRUE(s.ok()) << (s.problems.empty() ? "" : s.problems.front());
  EXPECT_EQ(s.folders, 2);
  EXPECT_EQ(s.recordings, 3);
  EXPECT_EQ(s.complete, 3);
  // One folder alone lacks the other shard's recording (shard 2 of 2 holds p2_1 only).
  const VerifySummary half = VerifyDataSet({dirs[1]});
  EXPECT_THAT(half.problems, ElementsAre(HasSubstr("recording p1_1: missing (in none of the 1"),
                                         HasSubstr("recording p3_1: missing")));
  EXPECT_THAT([] { VerifyDataSet({}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no folder")));
}

TEST(GenerateVerifyTest, AMissingShardIsNamed) {
  const fs::path root = Root("missing_shard");
  std::vector<std::string> dirs = WriteShards(root, 2);
  fs::remove_all(dirs[1]);
  const VerifySummary s = VerifyDataSet(dirs);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.problems, ElementsAre(HasSubstr(dirs[1] + ": not a folder"),
                                      HasSubstr("recording p2_1: missing")));
  // The shard's folder there but its run never wrote: its manifest is named.
  fs::create_directories(dirs[1]);
  EXPECT_THAT(VerifyDataSet(dirs).problems,
              testing::Contains(HasSubstr(dirs[1] + "/manifest.json: missing")));
}

TEST(GenerateVerifyTest, AManifestOfOtherParametersIsNamed) {
  const fs::path root = Root("other_seed");
  std::vector<std::string> dirs = WriteShards(root, 2);
  // Shard 2 rerun into another folder with another seed.
  const std::vector<std::string> other = WriteShards(Root("other_seed_b"), 2, /*seed=*/5);
  dirs[1] = other[1];
  const VerifySummary s = VerifyDataSet(dirs);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.problems,
              testing::Contains(AllOf(HasSubstr(other[1] + "/manifest.json: other parameters"),
                                      HasSubstr("seed 5 (the reference: 4)"))));
  // Its recording has the manifest's seed 5, not the reference's 4.
  EXPECT_THAT(s.problems, testing::Contains(AllOf(HasSubstr("recording p2_1: incomplete"),
                                                  HasSubstr("seed 5 (the manifest: 4)"))));
}

TEST(GenerateVerifyTest, AMissingRecordingOrFileIsNamed) {
  const std::vector<std::string> dirs = WriteShards(Root("missing_recording"), 2);
  // Shard 1 of 2 holds p1_1 and p3_1.
  fs::remove(fs::path(dirs[0]) / "p3_1_human_data.hdf5");
  fs::remove(fs::path(dirs[0]) / "p1_1_gaze_data.hdf5");
  const VerifySummary s = VerifyDataSet(dirs);
  EXPECT_EQ(s.complete, 1);
  EXPECT_THAT(s.problems,
              ElementsAre(AllOf(HasSubstr("recording p1_1: incomplete"),
                                HasSubstr("lacks " + dirs[0] + "/p1_1_gaze_data.hdf5")),
                          HasSubstr("recording p3_1: missing (in none of the 2 folders)")));
  // A recording the manifest does not list.
  fs::copy_file(fs::path(dirs[1]) / "p2_1_human_data.hdf5",
                fs::path(dirs[1]) / "p9_1_human_data.hdf5");
  EXPECT_THAT(VerifyDataSet(dirs).problems,
              testing::Contains(HasSubstr(dirs[1] + ": holds recordings the manifest does not "
                                                    "list: p9_1")));
}

}  // namespace
}  // namespace intentsim::sim
