// `intentsim generate --verify DIR...` as the cluster jobs run it: exit 0 and a summary on a
// complete set, non-zero with the problems named on an incomplete one.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "common/run_intentsim.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::HasSubstr;

TEST(GenerateVerifyCommandTest, ChecksTheShardsFolders) {
  const fs::path root = fs::path(INTENTSIM_TEST_TMPDIR) / "generate_verify_command";
  fs::remove_all(root);
  const std::string a = (root / "a").string(), b = (root / "b").string();
  for (const auto& [dir, shard] : {std::pair{a, "1/2"}, std::pair{b, "2/2"}}) {
    const auto r = RunIntentsim("generate --out " + dir +
                                " --participants 1,2 --one-session --actions 2 --threads 1 "
                                "--seed 3 --shard " +
                                shard);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto r = RunIntentsim("generate --verify " + a + " " + b);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("verified: 2 of 2 recordings complete in 2 folder(s)"));

  r = RunIntentsim("generate --verify " + a);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("intentsim generate: --verify: the data set is not complete: 1 "
                               "problem(s):\n  recording p2_1: missing"));
  EXPECT_THAT(r.err, HasSubstr("hint: rerun the shards"));

  r = RunIntentsim("generate --verify " + a + " --out " + b);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("excludes"));
  r = RunIntentsim("generate --participants 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("--out is required (or --verify DIR...)"));
}

}  // namespace
}  // namespace intentsim::apps
