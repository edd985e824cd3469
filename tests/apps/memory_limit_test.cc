// The commands under an address-space limit (`ulimit -v`, set in the shell that execs the
// command, so each run starts from a fresh process whose heap holds nothing of the test's):
// out of memory is an error naming the cause and exit 1, never a signal (docs/reliability.md,
// "Third-party allocation"). Skipped under AddressSanitizer and ThreadSanitizer: they reserve
// terabytes of shadow address space, so the sanitized command cannot start under any limit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/run_intentsim.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define INTENTSIM_MEMORY_LIMIT_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define INTENTSIM_MEMORY_LIMIT_TEST_SANITIZED 1
#endif

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::RunIntentsim;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;

// Per process: ctest runs the tests of this file in parallel processes.
fs::path MemoryLimitRoot() {
  return fs::path(INTENTSIM_TEST_TMPDIR) / "memory_limit_test" / std::to_string(::getpid());
}

#ifdef INTENTSIM_MEMORY_LIMIT_TEST_SANITIZED
#define INTENTSIM_SKIP_UNDER_SANITIZER() GTEST_SKIP() << "no address-space limit under a sanitizer"
#else
#define INTENTSIM_SKIP_UNDER_SANITIZER() (void)0
#endif

// `intentsim <args>` in a fresh process limited to `limit_kb` KB of address space (and
// `stack_kb` KB of stack per thread when given), killed after `timeout_sec`: a hang ends as
// SIGKILL (exit code 137) and fails like a crash.
CommandResult RunUnderLimit(long limit_kb, const std::string& args, int timeout_sec,
                            long stack_kb = 0) {
  std::string limits = "ulimit -v " + std::to_string(limit_kb);
  if (stack_kb > 0) limits += " && ulimit -s " + std::to_string(stack_kb);  // dash: one at a time
  return RunIntentsim(args, limits + " && exec timeout -s KILL " + std::to_string(timeout_sec));
}

// The lowest limit, in steps of 10,000 KB, under which the command starts at all: below it the
// dynamic loader cannot map the shared libraries (exit 127, "failed to map segment"), which
// depends on the machine's libraries and no code of ours.
long StartupLimitKb() {
  for (long limit_kb = 100000; limit_kb <= 1000000; limit_kb += 10000) {
    if (RunUnderLimit(limit_kb, "--version", 30).exit_code == 0) return limit_kb;
  }
  return 0;
}

// Bullet's default allocator zero-filled the null pointer malloc returned: `generate` under
// limits from 241,000 to 292,000 KB ended on SIGSEGV in btDefaultCollisionConfiguration. Swept
// from where the command starts to 150,000 KB above (about where it completes), every run either
// finishes or says it is out of memory (Bullet's allocation, a thread's stack, any other
// std::bad_alloc, ENOMEM from a write), and at least one of them does run out.
TEST(MemoryLimitTest, GenerateUnderAnAddressSpaceLimitFailsWithAMessageNeverASignal) {
  INTENTSIM_SKIP_UNDER_SANITIZER();
  const long start_kb = StartupLimitKb();
  ASSERT_GT(start_kb, 0) << "intentsim --version did not start under 1,000,000 KB";
  int out_of_memory = 0;
  int completed = 0;
  for (long limit_kb = start_kb; limit_kb <= start_kb + 150000; limit_kb += 6000) {
    const fs::path out = MemoryLimitRoot() / ("generate-" + std::to_string(limit_kb));
    const CommandResult r = RunUnderLimit(
        limit_kb,
        "generate --out " + out.string() + " --actions 2 --participants 1 --threads 2 --seed 1",
        120);
    ASSERT_LT(r.exit_code, 128) << "ulimit -v " << limit_kb << ": signal " << r.exit_code - 128
                                << "\n"
                                << r.err;
    if (r.exit_code != 0) {
      EXPECT_EQ(r.exit_code, 1) << "ulimit -v " << limit_kb << "\n" << r.err;
      EXPECT_THAT(r.err, HasSubstr("intentsim generate: ")) << "ulimit -v " << limit_kb;
      // A failed write names ENOMEM's strerror and says out of memory; a thread whose stack
      // does not fit says so.
      EXPECT_THAT(r.err, AnyOf(HasSubstr("out of memory"), HasSubstr("Cannot allocate memory"),
                               HasSubstr("limit on threads, stack or virtual memory is reached")))
          << "ulimit -v " << limit_kb;
      ++out_of_memory;
    } else {
      ++completed;
    }
  }
  EXPECT_GE(out_of_memory, 1) << "no limit from " << start_kb << " KB up made generate run out "
                              << "of memory (" << completed << " runs completed)";
  fs::remove_all(MemoryLimitRoot());
}

// Mesa reports no allocation failure: `render` under limits 10-70 MB above where the command
// starts ended on SIGSEGV inside libOSMesa (or hung), with llvmpipe single-threaded too. The
// renderer now checks the headroom before the context and before each new image size (and
// starts llvmpipe single-threaded when its threads would not fit), so every run either draws
// or says it is out of memory; the pixels are the same single- or multi-threaded. Stills at
// 2,000 KB steps over the 100,000 KB where Mesa failed, clips at 6,000 KB steps.
TEST(MemoryLimitTest, RenderUnderAnAddressSpaceLimitFailsWithAMessageNeverASignal) {
  INTENTSIM_SKIP_UNDER_SANITIZER();
  const fs::path data = MemoryLimitRoot() / "render-data";
  ASSERT_EQ(
      RunIntentsim("generate --out " + data.string() + " --actions 2 --participants 1 --seed 1")
          .exit_code,
      0);
  const fs::path unlimited = MemoryLimitRoot() / "unlimited.png";
  ASSERT_EQ(RunIntentsim("render --data " + data.string() + " --recording p1_1 --frame 10 --out " +
                         unlimited.string())
                .exit_code,
            0);
  const long start_kb = StartupLimitKb();
  ASSERT_GT(start_kb, 0) << "intentsim --version did not start under 1,000,000 KB";
  int out_of_memory = 0;
  int drawn = 0;
  const auto check = [&](long limit_kb, const std::string& what, const std::string& args,
                         const fs::path& out) {
    const CommandResult r = RunUnderLimit(limit_kb, args, 60);
    ASSERT_LT(r.exit_code, 128) << what << " under ulimit -v " << limit_kb << ": signal "
                                << r.exit_code - 128 << "\n"
                                << r.err;
    if (r.exit_code != 0) {
      EXPECT_EQ(r.exit_code, 1) << what << " under ulimit -v " << limit_kb << "\n" << r.err;
      EXPECT_THAT(r.err, HasSubstr("intentsim render: out of memory"))
          << what << " under ulimit -v " << limit_kb;
      EXPECT_FALSE(fs::exists(out)) << what << " under ulimit -v " << limit_kb;
      ++out_of_memory;
    } else {
      ++drawn;
      if (out.extension() == ".png") {
        EXPECT_EQ(test::ReadFileBytes(out), test::ReadFileBytes(unlimited))
            << "ulimit -v " << limit_kb << ": other pixels than without a limit";
      }
    }
  };
  const std::string source = "render --data " + data.string() + " --recording p1_1 ";
  for (long limit_kb = start_kb; limit_kb <= start_kb + 100000; limit_kb += 2000) {
    const fs::path out = MemoryLimitRoot() / ("frame-" + std::to_string(limit_kb) + ".png");
    check(limit_kb, "a still", source + "--frame 10 --out " + out.string(), out);
  }
  for (long limit_kb = start_kb; limit_kb <= start_kb + 100000; limit_kb += 6000) {
    const fs::path out = MemoryLimitRoot() / ("clip-" + std::to_string(limit_kb) + ".mp4");
    check(limit_kb, "a clip", source + "--from 0 --to 30 --video " + out.string(), out);
  }
  EXPECT_GE(out_of_memory, 1) << "no limit made render run out of memory";
  EXPECT_GE(drawn, 1) << "no limit up to " << start_kb + 100000 << " KB let render draw";
  fs::remove_all(MemoryLimitRoot());
}

// evaluate streams recordings through HDF5, which writes through a failed allocation while it
// opens a file (SIGSEGV in H5AC_create under H5Fopen at 360,000 and 362,000 KB); a read that
// failed for memory said "HDF5 error (H5Dread failed)"; a second recording thread that could
// not start ended the process in std::terminate. Now: files are opened with headroom to spare,
// HDF5's allocation failures and refused threads are named, and every run completes or says so.
TEST(MemoryLimitTest, EvaluateUnderAnAddressSpaceLimitFailsWithAMessageNeverASignal) {
  INTENTSIM_SKIP_UNDER_SANITIZER();
  const fs::path data = MemoryLimitRoot() / "evaluate-data";
  ASSERT_EQ(
      RunIntentsim("generate --out " + data.string() + " --actions 2 --participants 1 --seed 1")
          .exit_code,
      0);
  const long start_kb = StartupLimitKb();
  ASSERT_GT(start_kb, 0) << "intentsim --version did not start under 1,000,000 KB";
  int failed = 0;
  int completed = 0;
  for (long limit_kb = start_kb; limit_kb <= start_kb + 90000; limit_kb += 3000) {
    const fs::path out = MemoryLimitRoot() / ("evaluate-" + std::to_string(limit_kb) + ".json");
    const CommandResult r = RunUnderLimit(
        limit_kb,
        "evaluate --data " + data.string() + " --participants 1 --threads 2 --json " + out.string(),
        60);
    ASSERT_LT(r.exit_code, 128) << "ulimit -v " << limit_kb << ": signal " << r.exit_code - 128
                                << "\n"
                                << r.err;
    if (r.exit_code != 0) {
      EXPECT_EQ(r.exit_code, 1) << "ulimit -v " << limit_kb << "\n" << r.err;
      EXPECT_THAT(r.err, AnyOf(HasSubstr("intentsim evaluate: out of memory"),
                               HasSubstr("intentsim evaluate: cannot start 2 recording threads")))
          << "ulimit -v " << limit_kb;
      EXPECT_THAT(r.err, Not(HasSubstr("H5Dread failed"))) << "ulimit -v " << limit_kb;
      ++failed;
    } else {
      ++completed;
    }
  }
  EXPECT_GE(failed, 1) << "no limit made evaluate run out of memory";
  EXPECT_GE(completed, 1) << "no limit up to " << start_kb + 90000 << " KB let evaluate finish";
  fs::remove_all(MemoryLimitRoot());
}

// A thread's stack is mapped whole when it starts: with 1 GB stacks under a 700 MB limit the
// worker threads cannot start (std::system_error "Resource temporarily unavailable"), which is
// an error naming the threads and the hint, not a bare system error.
TEST(MemoryLimitTest, GenerateThatCannotStartItsThreadsSaysSoAndHowToRunWithFewer) {
  INTENTSIM_SKIP_UNDER_SANITIZER();
  const fs::path out = MemoryLimitRoot() / "threads";
  const CommandResult r = RunUnderLimit(
      700000, "generate --out " + out.string() + " --actions 2 --participants 1 --threads 2", 120,
      1000000);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("intentsim generate: cannot start generation thread"));
  EXPECT_THAT(r.err, HasSubstr("Resource temporarily unavailable"));
  EXPECT_THAT(r.err, HasSubstr("hint: use fewer --threads"));
  fs::remove_all(MemoryLimitRoot());
}

}  // namespace
}  // namespace intentsim::apps
