#pragma once
// Subcommand registration for the `intentsim` command. Each cmd_<name>.cc registers one
// subcommand: it declares its options on the CLI11 subcommand and returns the function that runs
// it. main() catches what the run throws and prints `intentsim <sub>: <message>`.

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <limits>
#include <string>

namespace intentsim::apps {

/// Runs a parsed subcommand; returns the process exit code.
using CommandRun = std::function<int()>;
/// Declares options on `sub` (whose description is set) and returns the run function.
using CommandSetup = std::function<CommandRun(CLI::App* sub)>;

/// Registers a subcommand at static-initialisation time. `order` sorts the help listing.
struct CommandRegistration {
  CommandRegistration(int order, std::string name, std::string description, CommandSetup setup);
};

/// Adds `--ray-distance line|half-line` (what the orientation and gaze distances measure to,
/// docs/predictor.md) to `sub`, stored in `value`.
inline void AddRayDistanceOption(CLI::App* sub, std::string* value, const std::string& what) {
  sub->add_option(
         "--ray-distance", *value,
         "orientation and gaze distances to the ray's whole line or to its half-line " + what)
      ->check(CLI::IsMember({"line", "half-line"}))
      ->capture_default_str();
}

/// A whole-number option's check: `text` is a whole number in [min, max], else the message
/// `need`, the text echoed.
inline CLI::Validator WholeNumberIn(long min, long max, const std::string& need,
                                    const std::string& description) {
  return CLI::Validator(
      [min, max, need](std::string& text) -> std::string {
        std::size_t used = 0;
        long value = 0;
        try {
          value = std::stol(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (text.empty() || used != text.size() || value < min || value > max)
          return need + ", got '" + text + "'";
        return {};
      },
      description);
}

/// Check of a whole-number option: at least `min`. Its message reads "--threads: must be a whole
/// number of at least 1, got 0" (CLI11's PositiveNumber said "Value 0 not in range 0.000000 to
/// 1.797...e+308").
inline CLI::Validator AtLeast(long min) {
  return WholeNumberIn(min, std::numeric_limits<long>::max(),
                       "must be a whole number of at least " + std::to_string(min),
                       ">= " + std::to_string(min));
}

/// Check of a whole-number option with a limit: from `min` to `max` (docs/reliability.md,
/// "Limits"); "--hidden: must be a whole number from 0 to 2048 (hidden units), got '1000000'".
inline CLI::Validator Between(long min, long max, const std::string& unit) {
  return WholeNumberIn(min, max,
                       "must be a whole number from " + std::to_string(min) + " to " +
                           std::to_string(max) + " (" + unit + ")",
                       std::to_string(min) + ".." + std::to_string(max));
}

/// Check of a seed option: decimal digits that fit in 64 bits. CLI11 alone turned `-1` and
/// `18446744073709551616` into 2^64-1.
inline CLI::Validator Seed64() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string need =
            "must be a whole number from 0 to 18446744073709551615, got '" + text + "'";
        if (text.empty() || text.size() > 20 ||
            text.find_first_not_of("0123456789") != std::string::npos) {
          return need;
        }
        if (text.size() == 20 && text > "18446744073709551615") return need;
        return {};
      },
      "0..2^64-1");
}

/// Exit code for a user error (bad arguments or input).
inline constexpr int kExitUserError = 1;
/// Exit code for a usage error reported by the argument parser.
inline constexpr int kExitUsage = 2;

}  // namespace intentsim::apps
