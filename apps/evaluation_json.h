#pragma once
// The JSON form of evaluation results, shared by `evaluate` and `demo`:
// {"objects": {"<predictor>": {"auc": …, "accuracy": [360 values]}, …}, "macro": {…},
//  "segments": {"total": N, "per_offset": [...]}, …}

#include <nlohmann/json.hpp>
#include <string>

#include "intentsim/predictor/evaluation.h"

namespace intentsim::apps {

nlohmann::json EvaluationJson(const predictor::EvaluationResult& result);

}  // namespace intentsim::apps
