#pragma once
// A single-layer LSTM classifier on Eigen: forward step, backpropagation through time and Adam.
//
// Layout and gate order follow PyTorch's nn.LSTM + nn.Linear so that weights load there directly:
// gate rows are stacked (i, f, g, o), each `hidden` rows tall. The classifier maps the hidden
// state to two logits {not the goal, the goal}; softmax gives the goal probability.
//
//   a_t = W_ih x_t + b_ih + W_hh h_{t-1} + b_hh          (4H x B)
//   i, f, o = sigmoid(a_i, a_f, a_o),  g = tanh(a_g)
//   c_t = f .* c_{t-1} + i .* g,       h_t = o .* tanh(c_t)
//   z_t = W_fc h_t + b_fc,             p_t = softmax(z_t)
//
// Columns are independent sequences ("batch" B): the goals of an ensemble, or a training batch.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace intentsim::predictor {

/// Immutable network parameters (PyTorch names).
struct LstmWeights {
  Eigen::MatrixXd weight_ih;  ///< 4H x I, gate rows (i, f, g, o)
  Eigen::MatrixXd weight_hh;  ///< 4H x H
  Eigen::VectorXd bias_ih;    ///< 4H
  Eigen::VectorXd bias_hh;    ///< 4H
  Eigen::MatrixXd fc_weight;  ///< 2 x H, row 0 "not the goal", row 1 "the goal"
  Eigen::VectorXd fc_bias;    ///< 2

  int input_size() const { return static_cast<int>(weight_ih.cols()); }
  int hidden_size() const { return static_cast<int>(weight_hh.cols()); }
  /// Total number of scalars.
  int num_parameters() const;
  /// All parameters zero, sized for `input_size` inputs and `hidden_size` units.
  static LstmWeights Zero(int input_size, int hidden_size);
  /// Throws std::invalid_argument naming the array whose shape is inconsistent or that holds a
  /// non-finite value.
  void Validate() const;
  /// Parameters as one vector, in the order weight_ih, weight_hh, bias_ih, bias_hh, fc_weight,
  /// fc_bias (each column-major).
  Eigen::VectorXd Flatten() const;
  /// Inverse of Flatten. Throws std::invalid_argument when `flat` has the wrong size.
  void Unflatten(const Eigen::Ref<const Eigen::VectorXd>& flat);
};

/// PyTorch's default initialisation: every parameter uniform in [-1/sqrt(H), 1/sqrt(H)], drawn
/// from std::mt19937_64 seeded with `seed` (same seed, same bytes on every platform).
LstmWeights InitLstmWeights(int input_size, int hidden_size, std::uint64_t seed);

/// Implementation of LstmStep.
enum class LstmKernel {
  /// The AVX2 + FMA kernel when LstmSimdStepAvailable(H) (its products 512 bits wide on CPUs with
  /// AVX-512F, bit-identical to the 256-bit ones), else kPortable.
  kAuto,
  /// Eigen products and activations at the build's SIMD width (any x86-64 or other CPU).
  kPortable,
  /// As kAuto but never 512 bits wide (for tests and benchmarks of the 256-bit products).
  kAvx2,
};

/// Whether this CPU runs the AVX2 + FMA step for `hidden_size` units (needs hidden_size % 4 == 0).
/// The two kernels agree to about 1e-16 relative; each is deterministic (same inputs, same bytes).
bool LstmSimdStepAvailable(int hidden_size);

/// Mutable state of B sequences stepped together; buffers sized once by Resize.
struct LstmState {
  Eigen::MatrixXd h;                      ///< H x B hidden state
  Eigen::MatrixXd c;                      ///< H x B cell state
  Eigen::MatrixXd gates;                  ///< 4H x B scratch: activated gates of the last step
  Eigen::MatrixXd logits;                 ///< 2 x B scratch
  LstmKernel kernel = LstmKernel::kAuto;  ///< implementation used by LstmStep
  /// Sizes for `hidden_size` units and `batch` columns and zeroes the state.
  void Resize(int hidden_size, int batch);
  /// Zeroes h and c (start of a sequence).
  void SetZero();
  int batch() const { return static_cast<int>(h.cols()); }
};

/// One step: reads x (I x B) and state->h, c; writes the new h, c. No allocation.
void LstmStep(const LstmWeights& w, const Eigen::Ref<const Eigen::MatrixXd>& x, LstmState* state);
/// Goal probability p = softmax(W_fc h + b_fc)[1] of each column (B), written into `p_goal`.
void LstmGoalProbability(const LstmWeights& w, LstmState* state,
                         Eigen::Ref<Eigen::VectorXd> p_goal);

/// A padded mini-batch of B sequences of at most T steps.
struct LstmBatch {
  std::vector<Eigen::MatrixXd> x;  ///< T matrices, each I x B (padding columns are ignored)
  Eigen::MatrixXd loss_weight;     ///< T x B: weight of each step's cross-entropy (0 = no loss)
  Eigen::VectorXi label;           ///< B labels: 1 = the goal, 0 = not the goal
  int steps() const { return static_cast<int>(x.size()); }
  /// Throws std::invalid_argument on inconsistent shapes, labels outside {0, 1} or weights < 0.
  void Validate(int input_size) const;
};

/// Scratch memory of LstmLossAndGradient; grows to the longest batch, then is reused.
struct LstmWorkspace {
  std::vector<Eigen::MatrixXd> gates, c, tanh_c, h;  // per step
  Eigen::MatrixXd dh, dc, da, dz, probs;
};

/// Weighted cross-entropy loss  L = sum_{t,b} loss_weight(t,b) * -log p_t,b[label_b]  of `batch`
/// and its gradient with respect to every parameter (BPTT), written into `grad` (resized to w).
double LstmLossAndGradient(const LstmWeights& w, const LstmBatch& batch, LstmWorkspace* workspace,
                           LstmWeights* grad);
/// The loss alone (same definition), without the gradient.
double LstmLoss(const LstmWeights& w, const LstmBatch& batch);

/// Options of the Adam optimiser (Kingma & Ba 2015); defaults are MATLAB's and PyTorch's.
struct AdamOptions {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  /// Throws std::invalid_argument unless rate > 0, betas in [0, 1), epsilon > 0.
  void Validate() const;
};

/// Adam over a flat parameter vector.
class Adam {
 public:
  Adam(int num_parameters, AdamOptions options);
  /// One update of `params` with gradient `grad` (both num_parameters).
  void Step(Eigen::Ref<Eigen::VectorXd> params, const Eigen::Ref<const Eigen::VectorXd>& grad);
  int steps() const { return t_; }

 private:
  AdamOptions options_;
  Eigen::VectorXd m_, v_;
  int t_ = 0;
};

}  // namespace intentsim::predictor
