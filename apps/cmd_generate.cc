// `intentsim generate --out DIR [--scene FILE] [--participants 1-7] [--seed N] [--threads N]
// [--shard K/N] [--actions N] [--one-session]`: synthetic MoGaze recordings of scripted humans;
// `intentsim generate --verify DIR...`: checks that the shards' folders hold the complete set.
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "command.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/sim/generator.h"
#include "output.h"

namespace intentsim::apps {
namespace {

std::pair<int, int> ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !digits(text.substr(0, slash)) ||
      !digits(text.substr(slash + 1))) {
    throw std::invalid_argument("--shard '" + text + "' is not K/N; hint: --shard 2/8");
  }
  return {std::stoi(text.substr(0, slash)), std::stoi(text.substr(slash + 1))};
}

struct GenerateArgs {
  sim::GenerateOptions options;
  std::string participants = "1-7";
  std::string shard = "1/1";
  bool one_session = false;
  std::vector<std::string> verify;  // folders to check instead of generating
};

// `--verify DIR...`: the shards' folders together hold the complete set of their manifests.
int RunVerify(const std::vector<std::string>& dirs) {
  const sim::VerifySummary s = sim::VerifyDataSet(dirs);
  if (!s.ok()) {
    std::string text =
        "--verify: the data set is not complete: " + std::to_string(s.problems.size()) +
        " problem(s):";
    constexpr size_t kShown = 20;
    for (size_t i = 0; i < s.problems.size() && i < kShown; ++i) text += "\n  " + s.problems[i];
    if (s.problems.size() > kShown) {
      text += "\n  ... and " + std::to_string(s.problems.size() - kShown) + " more";
    }
    throw std::runtime_error(text +
                             "\nhint: rerun the shards that wrote the folders named (a rerun "
                             "completes a shard's recordings)");
  }
  std::cout << "verified: " << s.complete << " of " << s.recordings << " recordings complete in "
            << s.folders << " folder(s); the manifests agree\n";
  return 0;
}

int RunGenerate(GenerateArgs& args) {
  if (!args.verify.empty()) return RunVerify(args.verify);
  sim::GenerateOptions& o = args.options;
  if (o.out_dir.empty()) {
    throw std::invalid_argument("--out is required (or --verify DIR...); hint: --out DIR");
  }
  try {
    o.participants = predictor::ParseParticipants(args.participants);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--participants: ") + e.what());
  }
  std::tie(o.shard_index, o.shard_count) = ParseShard(args.shard);
  o.mogaze_sessions = !args.one_session;
  // Interrupted, it stops taking recordings and cancels those being simulated: the complete
  // ones stay and a rerun completes the set.
  AcceptInterrupts();
  o.stop = InterruptRequested;
  const auto mine = sim::ShardRecordings(o);
  std::cerr << "intentsim generate: " << mine.size() << " recordings (shard " << o.shard_index
            << "/" << o.shard_count << ") into " << o.out_dir << " on " << o.threads
            << " threads\n";
  const sim::GenerateSummary s = sim::Generate(
      o, [](int done, int total, const std::string& name, const sim::EpisodeStats& st) {
        std::cerr << "  [" << done << "/" << total << "] " << name << ": " << st.actions
                  << " actions, " << st.frames << " frames, " << std::fixed << std::setprecision(1)
                  << st.seconds << " s\n";
      });
  if (s.stopped) {
    std::cerr << "  " << s.skipped + s.written << " of " << s.recordings
              << " recordings complete; run the same command again to complete the set\n";
    throw Interrupted();
  }
  std::cout << "generated " << s.written << " recordings (" << s.skipped << " already complete), "
            << s.actions << " actions, " << s.frames << " frames, " << std::fixed
            << std::setprecision(1) << s.seconds << " s simulated in " << s.wall_sec << " s wall ("
            << std::setprecision(0) << s.real_time_factor() << "x real time)";
  if (s.unreachable_frames > 0) std::cout << ", " << s.unreachable_frames << " unreachable frames";
  std::cout << "\n";
  return 0;
}

const CommandRegistration kGenerate(
    10, "generate",
    "Write synthetic MoGaze recordings of scripted humans (HDF5 layout, scene.xml, manifest.json)",
    [](CLI::App* sub) {
      auto a = std::make_shared<GenerateArgs>();
      sub->add_option("--out", a->options.out_dir, "output directory (required unless --verify)");
      sub->add_option("--scene", a->options.scene_file,
                      "scene JSON file (default: the embedded MoGaze room)");
      sub->add_option("--participants", a->participants, "participants, e.g. 1,3 or 1-7")
          ->capture_default_str();
      sub->add_option("--seed", a->options.seed, "data set seed")
          ->capture_default_str()
          ->check(Seed64());
      a->options.threads = std::max(1u, std::thread::hardware_concurrency());
      sub->add_option("--threads", a->options.threads, "episodes simulated in parallel")
          ->capture_default_str()
          ->check(AtLeast(1));
      sub->add_option("--shard", a->shard, "write part K of N of the data set")
          ->capture_default_str();
      sub->add_option("--actions", a->options.actions_per_recording,
                      "pick-and-place actions per recording (0 = MoGaze-sized, 148)")
          ->capture_default_str()
          ->check(Between(0, sim::kMaxActionsPerRecording, "actions per recording"));
      sub->add_flag("--force", a->options.replace,
                    "replace recordings and the manifest of other parameters in --out (without "
                    "it they are refused)");
      sub->add_flag("--one-session", a->one_session,
                    "one session per participant instead of MoGaze's 11 recordings");
      sub->add_option("--verify", a->verify,
                      "generate nothing: check that these folders (every shard's --out, or the "
                      "one they shared) hold the complete data set of their manifests")
          ->excludes("--out")
          ->expected(1, -1);
      return [a] { return RunGenerate(*a); };
    });

}  // namespace
}  // namespace intentsim::apps
