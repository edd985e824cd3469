// FormatStatsTable: the text table of `intentsim stats`.
#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "intentsim/sim/motion_stats.h"

namespace intentsim::sim {
namespace {

constexpr int kLabelWidth = 46;
constexpr int kCellWidth = 12;

std::string Fixed(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

// A figure right-aligned with its mark: "  61.2 ok  ", " 812.0 OUT ", "  17.1     " (no limit),
// "      -     " (nothing measured).
std::string Cell(std::optional<double> value, int precision, std::optional<bool> ok) {
  std::string mark = "    ";
  if (value && ok) mark = *ok ? " ok " : " OUT";
  std::ostringstream s;
  s << std::setw(kCellWidth - 4) << (value ? Fixed(*value, precision) : "-") << mark;
  return s.str();
}

std::string Left(const std::string& text, int width) {
  std::ostringstream s;
  s << std::left << std::setw(width) << text;
  return s.str();
}

std::string Right(const std::string& text, int width) {
  std::ostringstream s;
  s << std::setw(width) << text;
  return s.str();
}

std::optional<double> ForecastColumn(const MotionStats& s, int c) {
  return c < static_cast<int>(kForecastHorizons.size()) ? s.ForecastErrorMm(kForecastHorizons[c])
                                                        : s.MeanForecastErrorMm();
}

void ForecastRow(std::ostream& out, const std::string& label, const MotionStats& s) {
  out << Left(label, 14) << Right(std::to_string(s.forecast_windows), 9);
  for (int c = 0; c < 7; ++c) {
    const auto v = ForecastColumn(s, c);
    const auto [lo, hi] = RealForecastRangeMm(c);
    out << Cell(v, 1, v ? std::optional<bool>(InRealBand(*v, lo, hi)) : std::nullopt);
  }
  out << "\n";
}

void HeadGazeRow(std::ostream& out, const std::string& label, const MotionStats& s,
                 const std::string& reference) {
  const auto v = s.HeadGazeAngleDeg();
  const auto [lo, hi] = RealHeadGazeRangeDeg();
  out << Left(label, 14) << Right(std::to_string(s.head_gaze_samples), 9)
      << Cell(v, 1, v ? std::optional<bool>(InRealBand(*v, lo, hi)) : std::nullopt)
      << (reference.empty() ? "" : " " + reference) << "\n";
}

// One row of the plausibility table: a figure of MotionStats, its limit as text and as a check
// (none for the informative figures).
struct PlausibilityRow {
  std::string label;
  std::string limit;
  int precision;
  std::function<std::optional<double>(const MotionStats&)> value;
  std::function<bool(double)> within;  // empty: informative
};

std::optional<double> Count(std::int64_t n) { return static_cast<double>(n); }

std::optional<double> Share(std::int64_t part, std::int64_t whole) {
  if (whole == 0) return std::nullopt;
  return 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

std::vector<PlausibilityRow> PlausibilityRows(const StatsParams& params, bool contacts) {
  const double head_limit = params.head_speed_limit_deg_per_sec;
  const std::string over = "frames over " + Fixed(head_limit, 0) + " deg/s";
  std::vector<PlausibilityRow> rows = {
      {"head angular speed max, deg/s", "<= 600", 1,
       [](const MotionStats& s) { return s.head_speed_deg_per_sec.max(); },
       [](double v) { return v <= 600.0; }},
      {"head angular speed p99.9, deg/s", "< 400", 1,
       [](const MotionStats& s) { return s.head_speed_deg_per_sec.Quantile(0.999); },
       [](double v) { return v < 400.0; }},
      {"head " + over, "0", 0, [](const MotionStats& s) { return Count(s.head_frames_over_limit); },
       [](double v) { return v == 0; }},
      {"neck angular speed max, deg/s", "<= 600", 1,
       [](const MotionStats& s) { return s.neck_speed_deg_per_sec.max(); },
       [](double v) { return v <= 600.0; }},
      {"neck angular speed p99.9, deg/s", "< 400", 1,
       [](const MotionStats& s) { return s.neck_speed_deg_per_sec.Quantile(0.999); },
       [](double v) { return v < 400.0; }},
      {"neck " + over, "0", 0, [](const MotionStats& s) { return Count(s.neck_frames_over_limit); },
       [](double v) { return v == 0; }},
      {"head forward elevation median, deg",
       "informative",
       1,
       [](const MotionStats& s) { return s.head_elevation_deg.Quantile(0.5); },
       {}},
      {"gaze elevation median, deg",
       "informative",
       1,
       [](const MotionStats& s) { return s.gaze_elevation_deg.Quantile(0.5); },
       {}},
      {"wrist speed max, m/s", "< 4", 2,
       [](const MotionStats& s) { return s.wrist_speed_m_per_sec.max(); },
       [](double v) { return v < 4.0; }},
      {"wrist speed p99.9, m/s", "< 4", 2,
       [](const MotionStats& s) { return s.wrist_speed_m_per_sec.Quantile(0.999); },
       [](double v) { return v < 4.0; }},
      {"pre-grasp peak right wrist speed median, m/s", "~1-2", 2,
       [](const MotionStats& s) { return s.MedianPregraspPeak(); },
       [](double v) { return v >= 1.0 && v <= 2.0; }},
      {"walking frames, %",
       "informative",
       1,
       [](const MotionStats& s) { return Share(s.walking_frames, s.frames); },
       {}},
      {"walking speed median, m/s",
       "informative",
       2,
       [](const MotionStats& s) { return s.walking_speed_m_per_sec.Quantile(0.5); },
       {}},
      {"lower foot speed median when walking, m/s", "< 0.1", 3,
       [](const MotionStats& s) { return s.foot_speed_m_per_sec.Quantile(0.5); },
       [](double v) { return v < 0.1; }},
      {"elbow included angle min, deg", ">= 30", 1,
       [](const MotionStats& s) { return s.elbow_angle_deg.min(); },
       [](double v) { return v >= 30.0; }},
      {"elbow included angle p0.1, deg", ">= 30", 1,
       [](const MotionStats& s) { return s.elbow_angle_deg.Quantile(0.001); },
       [](double v) { return v >= 30.0; }},
      {"placed objects: releases",
       "informative",
       0,
       [](const MotionStats& s) { return Count(s.releases); },
       {}},
      {"placed objects: max move after settling, m", "< 0.01", 3,
       [](const MotionStats& s) {
         return s.releases ? std::optional<double>(s.placed_max_move_m) : std::nullopt;
       },
       [](double v) { return v < 0.01; }},
      {"placed objects: moved > " + Fixed(100 * params.placed_move_limit_m, 0) + " cm", "0", 0,
       [](const MotionStats& s) { return Count(s.releases_moved); },
       [](double v) { return v == 0; }},
      {"placed objects: max settling move, m",
       "informative",
       3,
       [](const MotionStats& s) {
         return s.releases ? std::optional<double>(s.settling_max_m) : std::nullopt;
       },
       {}},
      {"gaze on the grasped object " + Fixed(1000 * params.gaze_lead_sec, 0) + " ms before, %",
       "informative",
       1,
       [](const MotionStats& s) { return Share(s.grasps_gaze_on_target, s.grasps_with_gaze); },
       {}},
  };
  if (contacts) {
    rows.push_back({"furniture: deepest penetration, m", "<= 0.02", 3,
                    [](const MotionStats& s) -> std::optional<double> {
                      if (!s.contacts) return std::nullopt;
                      return s.contacts->deepest ? s.contacts->deepest->depth_m : 0.0;
                    },
                    [](double v) { return v <= 0.02; }});
    rows.push_back({"furniture: frames deeper than 2 cm", "0", 0,
                    [](const MotionStats& s) -> std::optional<double> {
                      if (!s.contacts) return std::nullopt;
                      return s.contacts->frames_over_2cm;
                    },
                    [](double v) { return v == 0; }});
  }
  return rows;
}

}  // namespace

std::string FormatStatsTable(const StatsSummary& summary, const StatsParams& params) {
  std::ostringstream out;
  const MotionStats& all = summary.overall;
  out << summary.folder << ": " << summary.recordings.size() << " recordings of participants ";
  for (size_t i = 0; i < summary.participants.size(); ++i) {
    out << (i ? ", " : "") << summary.participants[i].first;
  }
  if (!summary.skipped.empty()) {
    out << " (skipped:";
    for (const std::string& s : summary.skipped) out << " " << s;
    out << ")";
  }
  out << "\ncommon selection: " << all.segments << " segments (all but each recording's last), "
      << all.segments_kept << " kept by the gaze-confidence rules, " << all.segments_s1
      << " of them at least " << params.observed_samples + params.predicted_samples
      << " samples long (S1)\n\n";

  // S1.
  out << "S1 zero-velocity forecast error, mm (band: real range of the test participants "
         "+-15%)\n";
  out << Left("", 14) << Right("windows", 9);
  for (int k : kForecastHorizons) {
    out << Right(std::to_string(k * 1000 / 30) + " ms", kCellWidth - 4) << "    ";
  }
  out << Right("mean 1-30", kCellWidth - 4) << "\n";
  // Reference figures end where the measured ones do; a wide one takes the space of the mark
  // before it.
  auto reference_row = [&](const std::string& label, auto cell) {
    std::string line = Left(label, 23);
    for (int c = 0; c < 7; ++c) {
      const std::string text = cell(c);
      const int end = 23 + kCellWidth * c + kCellWidth - 4;
      const int pad = std::max<int>(1, end - static_cast<int>(line.size() + text.size()));
      line += std::string(pad, ' ') + text;
    }
    out << line << "\n";
  };
  for (const auto& [p, stats] : summary.participants) {
    for (const RecordingStats& r : summary.recordings) {
      if (r.participant == p) ForecastRow(out, r.name, r.stats);
    }
    ForecastRow(out, "p" + std::to_string(p), stats);
    for (const ForecastReference& ref : kRealZeroVelocityErrorMm) {
      if (ref.participant != p) continue;
      reference_row("  real p" + std::to_string(p),
                    [&](int c) { return Fixed(ref.error_mm[c], 1); });
    }
  }
  ForecastRow(out, "all", all);
  reference_row("real range", [](int c) {
    const auto [lo, hi] = RealForecastRangeMm(c);
    return Fixed(lo, 1) + "-" + Fixed(hi, 1);
  });
  reference_row("band", [](int c) {
    const auto [lo, hi] = RealForecastRangeMm(c);
    return Fixed(lo * (1 - kRealBandMargin), 1) + "-" + Fixed(hi * (1 + kRealBandMargin), 1);
  });

  // S2.
  const auto [lo, hi] = RealHeadGazeRangeDeg();
  out << "\nS2 mean head-gaze angle, deg (band: real range " << Fixed(lo, 1) << "-" << Fixed(hi, 1)
      << " +-15% = " << Fixed(lo * (1 - kRealBandMargin), 1) << "-"
      << Fixed(hi * (1 + kRealBandMargin), 1) << ")\n";
  out << Left("", 14) << Right("samples", 9) << Right("angle", kCellWidth - 4) << "    "
      << "real: test participant / the others\n";
  for (const auto& [p, stats] : summary.participants) {
    for (const RecordingStats& r : summary.recordings) {
      if (r.participant == p) HeadGazeRow(out, r.name, r.stats, "");
    }
    std::string reference;
    for (const HeadGazeReference& ref : kRealHeadGazeAngleDeg) {
      if (ref.participant == p)
        reference = Fixed(ref.test_deg, 1) + " / " + Fixed(ref.other_deg, 1);
    }
    HeadGazeRow(out, "p" + std::to_string(p), stats, reference);
  }
  HeadGazeRow(out, "all", all, "");

  // Plausibility.
  out << "\nPlausibility, all frames at 120 Hz\n" << Left("", kLabelWidth);
  for (const auto& [p, stats] : summary.participants) {
    out << Right("p" + std::to_string(p), kCellWidth - 4) << "    ";
  }
  out << Right("all", kCellWidth - 4) << "    "
      << "limit\n";
  for (const PlausibilityRow& row : PlausibilityRows(params, all.contacts.has_value())) {
    out << Left(row.label, kLabelWidth);
    auto cell = [&](const MotionStats& s) {
      const auto v = row.value(s);
      std::optional<bool> ok;
      if (v && row.within) ok = row.within(*v);
      return Cell(v, row.precision, ok);
    };
    for (const auto& [p, stats] : summary.participants) out << cell(stats);
    out << cell(all) << " " << row.limit << "\n";
  }
  return out.str();
}

}  // namespace intentsim::sim
