#pragma once
// The JSON form of evaluation results, shared by `evaluate`, `demo` and Python's evaluate:
// {"objects": {"<predictor>": {"auc": …, "accuracy": [360 values], <segment metrics>}, …},
//  "macro": {…}, "segments": {"total": N, "per_offset": [...]}, …}
// The segment metrics of a predictor (predictor/metrics.h; docs/predictor.md, "Segment metrics"):
//   "confidence": "none" | "answer" | "per_class", "segments", "ticks",
//   "right_at_least_once" and "right_at_last_tick": {"segments", "share"},
//   "stays_right_sec": {"segments", "q1", "median", "q3"} (null without such a segment),
//   "threshold_curve": [{"threshold", "answered", "correct", "coverage", "accuracy"}] unless
//     "none", and "calibration": {"ticks", "brier", "ece", "bins": [{"lower", "upper", "ticks",
//     "mean_confidence", "accuracy"}]} for "per_class" only; a missing value is null.

#include <nlohmann/json.hpp>
#include <string>

#include "intentsim/predictor/evaluation.h"

namespace intentsim::apps {

nlohmann::json EvaluationJson(const predictor::EvaluationResult& result);

}  // namespace intentsim::apps
