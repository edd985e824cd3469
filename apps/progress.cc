#include "progress.h"

#include <unistd.h>

#include <iostream>

namespace intentsim::apps {

ProgressLine::ProgressLine() : ProgressLine(std::cerr, ::isatty(STDERR_FILENO) == 1) {}

ProgressLine::ProgressLine(std::ostream& out, bool terminal) : out_(&out), terminal_(terminal) {}

void ProgressLine::Update(int percent, const std::string& text) {
  if (percent == last_percent_) return;
  const bool done = percent >= 100;
  const int tenth = percent / 10;
  if (terminal_) {
    // Trailing blanks wipe what a longer previous text left on the line.
    *out_ << "\r" << text << "   " << (done ? "\n" : "") << std::flush;
  } else if (tenth != last_tenth_ || done) {
    *out_ << text << "\n" << std::flush;
    last_tenth_ = tenth;
  }
  last_percent_ = percent;
}

void ProgressLine::Milestone(const std::string& text) {
  *out_ << (terminal_ ? "\r" : "") << text << (terminal_ ? "   \n" : "\n") << std::flush;
  // The next Update in the same tenth would only repeat what this line says.
  last_tenth_ = last_percent_ / 10;
}

}  // namespace intentsim::apps
