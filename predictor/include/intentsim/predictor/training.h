#pragma once
// Training of the LSTM ensemble: sequences from pick segments, mini-batch BPTT with Adam, and the
// grid search of the enhanced rules' thresholds. The choices the paper leaves open are listed in
// docs/predictor.md.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "intentsim/predictor/features.h"
#include "intentsim/predictor/lstm.h"
#include "intentsim/predictor/model.h"
#include "intentsim/predictor/stream.h"

namespace intentsim::predictor {

/// One training sequence of one goal: normalised inputs, one sample per column (I x T), with a
/// loss weight per step (T; any non-negative scale, normalised to sum 1 per sequence).
struct TrainingSequence {
  Eigen::MatrixXd x;
  Eigen::VectorXd loss_weight;
  int label = 0;  ///< 1 = the grasped goal, 0 = another goal
};

/// Which steps of a sequence carry the cross-entropy loss.
enum class LossMode {
  kEveryStep,  ///< every sample (the streaming output must be right at every tick)
  kLastStep,   ///< only the last sample of each sequence or window
};

/// Options of TrainLstm.
struct LstmTrainOptions {
  int epochs = 5;
  int batch_size = 5;  ///< sequences per Adam step
  AdamOptions adam;
  /// Rescales the gradient to this global norm when larger; 0 disables clipping.
  double clip_norm = 0.0;
  /// Weights classes N / (2 N_class) so positives (1 in 10) and negatives count equally.
  bool balance_classes = true;
  std::uint64_t seed = 1;
  /// Throws std::invalid_argument on epochs < 1, batch_size < 1, clip_norm < 0, bad Adam options.
  void Validate() const;
};

/// Progress of training: after batch `batch` (1-based) of `batches` in epoch `epoch` (1-based)
/// of `epochs`, with the running mean loss of the epoch.
struct TrainProgress {
  int epoch = 0, epochs = 0, batch = 0, batches = 0;
  double mean_loss = 0.0;
};
using TrainProgressFn = std::function<void(const TrainProgress&)>;

/// What TrainLstm did.
struct LstmTrainSummary {
  std::vector<double> epoch_loss;  ///< mean batch loss per epoch
  int adam_steps = 0;
  int sequences = 0;
  long long samples = 0;  ///< sum of sequence lengths
};

/// Trains a network with `hidden_size` units on `sequences` (all with the same input size),
/// starting from InitLstmWeights(I, hidden_size, seed). Sequences are shuffled every epoch from
/// (seed, epoch). Same inputs and seed give the same bytes. Throws std::invalid_argument on an
/// empty set, mixed input sizes, empty sequences or bad labels.
LstmWeights TrainLstm(const std::vector<TrainingSequence>& sequences, int hidden_size,
                      const LstmTrainOptions& options, LstmTrainSummary* summary = nullptr,
                      const TrainProgressFn& progress = {});

/// Cuts the sampled inputs `x` (I x T) of one goal into training sequences. window == 0: one
/// sequence, the whole history. window > 0: windows of at most `window` samples ending every
/// `stride` samples back from the last; with kEveryStep each window's loss covers its last
/// `stride` steps (every sample is scored exactly once, from between window - stride + 1 and
/// window samples of history, or all of it near the start).
std::vector<TrainingSequence> MakeTrainingSequences(const Eigen::MatrixXd& x, int label, int window,
                                                    int stride, LossMode loss);

/// Candidate thresholds of the enhanced rules.
struct ThresholdGrid {
  std::vector<double> score_thresholds;   ///< on the goal probability
  std::vector<double> gaze_thresholds_m;  ///< on the raw gaze distance, metres
  /// Scores 0.00, 0.01, ..., 1.00 and gaze distances 0.00, 0.05, ..., 1.00 m.
  static ThresholdGrid Default();
  /// Throws std::invalid_argument when either list is empty or holds a non-finite value.
  void Validate() const;
};

/// What the enhanced rules need at one evaluated frame.
struct EnhancedSample {
  int index = 0;  ///< offset index in [0, horizon)
  int true_goal = 0;
  int best_goal = 0;      ///< argmax of the scores
  double best_score = 0;  ///< max of the scores
  int gazed_goal = 0;     ///< argmin of the gaze distances
  double min_gaze_m = 0;  ///< min of the gaze distances
};

/// Result of the grid search.
struct ThresholdSearch {
  EnhancedThresholds best;
  double best_auc = 0.0;
  /// AUC of every pair: score thresholds down, gaze thresholds across.
  Eigen::MatrixXd auc;
};

/// Evaluates every threshold pair on `samples` and returns the pair with the highest object AUC
/// (ties: the first in grid order, score thresholds outer). Throws std::invalid_argument when
/// `samples` is empty or an index is outside [0, horizon).
ThresholdSearch GridSearchThresholds(const std::vector<EnhancedSample>& samples, int horizon,
                                     const ThresholdGrid& grid);

/// The most hidden units trained (docs/reliability.md, "Limits"): a 2,048-unit LSTM with its
/// gradient and Adam moments takes about 0.5 GB; the variants use 20 or 40.
inline constexpr int kMaxHiddenUnits = 2048;

/// Options of TrainModel.
struct TrainOptions {
  Variant variant = Variant::kLstmBuff;
  /// Input features; empty = the variant's (DefaultVariantSpec).
  std::vector<std::string> features;
  /// Hidden units; 0 = the variant's.
  int hidden_size = 0;
  LstmTrainOptions lstm;
  LossMode loss = LossMode::kEveryStep;
  /// Windowed variants: a training window ends every this many samples.
  int window_stride_samples = 10;
  /// Horizon of the AUC the threshold search maximises (frames before the grasp).
  int horizon_frames = 360;
  ThresholdGrid grid = ThresholdGrid::Default();
  FeatureOptions feature_options;
  /// Recordings whose features are extracted in parallel (each thread holds one recording in
  /// memory). The model is the same for every value.
  int threads = 1;
  /// Throws std::invalid_argument on a bad value (naming it).
  void Validate() const;
};

/// What TrainModel did.
struct TrainSummary {
  int recordings = 0;          ///< recordings with pick segments used
  int skipped_recordings = 0;  ///< recordings without gaze (excluded)
  int segments = 0;            ///< pick segments
  int sequences = 0;           ///< training sequences (segments x goals, or their windows)
  long long frames = 0;
  int skipped_frames = 0;  ///< frames with non-finite poses (features held)
  int invalid_gaze_frames = 0;
  LstmTrainSummary lstm;
  /// Enhanced variant: the training-set AUC at the chosen thresholds; 0 otherwise.
  double threshold_auc = 0.0;
};

/// Trains `options.variant` on the pick segments of `sources` (the training split): features,
/// training-set means, sequences, TrainLstm, and for the enhanced variant the threshold search on
/// the same split. Recordings are opened options.threads at a time and dropped once their
/// tick-rate samples are taken, so memory holds the training sequences, not the recordings. Same
/// inputs and seed give the same model for every thread count. Throws std::invalid_argument when
/// the split is empty, opens a null source or has no pick segment; what Open throws.
LstmModel TrainModel(const FrameSourceSet& sources, const TrainOptions& options,
                     TrainSummary* summary = nullptr, const TrainProgressFn& progress = {});

/// TrainModel over sources held by the caller (FrameSourceList).
LstmModel TrainModel(const std::vector<const FrameSource*>& sources, const TrainOptions& options,
                     TrainSummary* summary = nullptr, const TrainProgressFn& progress = {});

}  // namespace intentsim::predictor
