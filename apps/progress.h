#pragma once
// Progress of long work on stderr. On a terminal one line is rewritten in place (carriage
// return) at every new percent; elsewhere (a log file, a pipe, CI) whole lines are printed,
// rarely: at every tenth of the work and at its end, so a log holds at most 11 such lines.

#include <iosfwd>
#include <string>

namespace intentsim::apps {

class ProgressLine {
 public:
  /// Writes to std::cerr; rewrites in place when stderr is a terminal.
  ProgressLine();
  /// Writes to `out`; `terminal` chooses in-place updates or whole lines.
  ProgressLine(std::ostream& out, bool terminal);

  /// Reports `text` (e.g. "intentsim evaluate: 12/40 pick segments (30%)") at `percent`
  /// (0-100). Prints only when the percent changed (terminal) or reached a new tenth or 100
  /// (elsewhere); the line ends at 100.
  void Update(int percent, const std::string& text);
  /// Prints `text` as a line of its own that stays (a terminal's line in place is replaced by
  /// it): for the end of a stage, e.g. an epoch's loss.
  void Milestone(const std::string& text);

 private:
  std::ostream* out_;
  bool terminal_;
  int last_percent_ = -1;
  int last_tenth_ = -1;
};

}  // namespace intentsim::apps
