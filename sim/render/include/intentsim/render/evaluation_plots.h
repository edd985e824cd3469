#pragma once
// The paper's figures from evaluation results: converts what the predictor library reports
// (predictor::EvaluationResult, predictor::SegmentPrediction) into the plain figures of plots.h.

#include <string>
#include <vector>

#include "intentsim/predictor/evaluation.h"
#include "intentsim/render/plots.h"

namespace intentsim::render {

/// The figures of one evaluation: stems and contents
///   "baselines"           object accuracy of every single-cue baseline (paper Fig. 4),
///   "objects"             object accuracy of the models beside the three best baselines (Fig. 5),
///   "macro"               macro-location accuracy of the models and the gaze baseline (Fig. 7),
///   "nogaze"              models without gaze beside the best baselines without gaze (Fig. 7),
///                         only when a model's name contains "nogaze",
///   "feature_correlation" the Pearson correlations of the features (Fig. 3),
///   "reliability"         the reliability diagram of the object probabilities of every
///                         predictor that has them (the models), only when one has.
/// `split` names the test split in titles (e.g. "participants 6, 7").
PaperPlots EvaluationPlots(const predictor::EvaluationResult& result, const std::string& split);

/// Fig. 6 for one segment: every goal's feature `feature` (a FeatureNames() column, normalised as
/// the model sees it) and its score at each model tick, the grasped goal marked. Time runs from
/// the segment start to the grasp (negative seconds). Throws std::invalid_argument when the model
/// has no such input or the prediction has no tick.
SegmentFigure SegmentPlot(const predictor::SegmentPrediction& prediction,
                          const predictor::GoalSet& goals, const predictor::LstmModel& model,
                          const std::string& feature, const std::string& title, double fps = 120);

}  // namespace intentsim::render
