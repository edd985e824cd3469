#include "intentsim/predictor/lstm.h"

#include <cmath>
#include <cstddef>
#include <random>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define INTENTSIM_LSTM_AVX2 1
#else
#define INTENTSIM_LSTM_AVX2 0
#endif

namespace intentsim::predictor {
namespace {

std::string Shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

void CheckShape(const char* name, const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    throw std::invalid_argument(std::string("LSTM weights: ") + name + " is " + Shape(m) +
                                ", expected " + std::to_string(rows) + "x" + std::to_string(cols));
  }
  if (!m.allFinite()) {
    throw std::invalid_argument(std::string("LSTM weights: ") + name + " holds a non-finite value");
  }
}

// Activates the pre-activations `a` (4H x B) in place: sigmoid on the i, f, o rows, tanh on the g
// rows, all through one vectorised exp using tanh(x) = 2 sigmoid(2x) - 1.
void Activate(Eigen::MatrixXd& a, int hidden) {
  a.middleRows(2 * hidden, hidden) *= 2.0;
  a.array() = (1.0 + (-a.array()).exp()).inverse();
  a.middleRows(2 * hidden, hidden).array() = 2.0 * a.middleRows(2 * hidden, hidden).array() - 1.0;
}

}  // namespace

int LstmWeights::num_parameters() const {
  return static_cast<int>(weight_ih.size() + weight_hh.size() + bias_ih.size() + bias_hh.size() +
                          fc_weight.size() + fc_bias.size());
}

LstmWeights LstmWeights::Zero(int input_size, int hidden_size) {
  if (input_size < 1 || hidden_size < 1) {
    throw std::invalid_argument("LstmWeights: input_size = " + std::to_string(input_size) +
                                ", hidden_size = " + std::to_string(hidden_size) +
                                "; violated constraint: both >= 1");
  }
  LstmWeights w;
  w.weight_ih.setZero(4 * hidden_size, input_size);
  w.weight_hh.setZero(4 * hidden_size, hidden_size);
  w.bias_ih.setZero(4 * hidden_size);
  w.bias_hh.setZero(4 * hidden_size);
  w.fc_weight.setZero(2, hidden_size);
  w.fc_bias.setZero(2);
  return w;
}

void LstmWeights::Validate() const {
  const Eigen::Index h = weight_hh.cols();
  const Eigen::Index i = weight_ih.cols();
  if (h < 1 || i < 1) {
    throw std::invalid_argument("LSTM weights: weight_ih is " + Shape(weight_ih) +
                                ", weight_hh is " + Shape(weight_hh) +
                                "; hint: both need at least one column");
  }
  CheckShape("weight_ih", weight_ih, 4 * h, i);
  CheckShape("weight_hh", weight_hh, 4 * h, h);
  CheckShape("bias_ih", bias_ih, 4 * h, 1);
  CheckShape("bias_hh", bias_hh, 4 * h, 1);
  CheckShape("fc_weight", fc_weight, 2, h);
  CheckShape("fc_bias", fc_bias, 2, 1);
}

Eigen::VectorXd LstmWeights::Flatten() const {
  Eigen::VectorXd flat(num_parameters());
  Eigen::Index k = 0;
  auto put = [&](const Eigen::MatrixXd& m) {
    flat.segment(k, m.size()) = m.reshaped();
    k += m.size();
  };
  put(weight_ih);
  put(weight_hh);
  put(bias_ih);
  put(bias_hh);
  put(fc_weight);
  put(fc_bias);
  return flat;
}

void LstmWeights::Unflatten(const Eigen::Ref<const Eigen::VectorXd>& flat) {
  if (flat.size() != num_parameters()) {
    throw std::invalid_argument("LstmWeights::Unflatten: " + std::to_string(flat.size()) +
                                " values, expected " + std::to_string(num_parameters()));
  }
  Eigen::Index k = 0;
  auto get = [&](auto& m) {
    m.reshaped() = flat.segment(k, m.size());
    k += m.size();
  };
  get(weight_ih);
  get(weight_hh);
  get(bias_ih);
  get(bias_hh);
  get(fc_weight);
  get(fc_bias);
}

LstmWeights InitLstmWeights(int input_size, int hidden_size, std::uint64_t seed) {
  LstmWeights w = LstmWeights::Zero(input_size, hidden_size);
  std::mt19937_64 rng(seed);
  const double bound = 1.0 / std::sqrt(static_cast<double>(hidden_size));
  Eigen::VectorXd flat(w.num_parameters());
  for (Eigen::Index k = 0; k < flat.size(); ++k) {
    // 53 random bits -> [0, 1); portable, unlike std::uniform_real_distribution.
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    flat(k) = (2.0 * u - 1.0) * bound;
  }
  w.Unflatten(flat);
  return w;
}

void LstmState::Resize(int hidden_size, int batch) {
  h.resize(hidden_size, batch);
  c.resize(hidden_size, batch);
  gates.resize(4 * hidden_size, batch);
  logits.resize(2, batch);
  SetZero();
}

void LstmState::SetZero() {
  h.setZero();
  c.setZero();
}

namespace {

// The portable step: Eigen products and Eigen's vectorised exp at the build's SIMD width.
void PortableStep(const LstmWeights& w, const Eigen::Ref<const Eigen::MatrixXd>& x,
                  LstmState* state) {
  const int hidden = w.hidden_size();
  Eigen::MatrixXd& a = state->gates;
  a.noalias() = w.weight_ih * x;
  a.noalias() += w.weight_hh * state->h;
  for (Eigen::Index b = 0; b < a.cols(); ++b) a.col(b) += w.bias_ih + w.bias_hh;
  Activate(a, hidden);
  auto i = a.topRows(hidden).array();
  auto f = a.middleRows(hidden, hidden).array();
  auto g = a.middleRows(2 * hidden, hidden).array();
  auto o = a.bottomRows(hidden).array();
  state->c.array() = f * state->c.array() + i * g;
  state->h.array() = o * (2.0 * (1.0 + (-2.0 * state->c.array()).exp()).inverse() - 1.0);
}

#if INTENTSIM_LSTM_AVX2
// The AVX2 + FMA step, compiled for those instructions only here (the rest of the build stays at
// the portable baseline) and chosen at run time. Every output element is computed by the same
// sequence of operations whatever its position, so results do not depend on the batch size or on
// the blocking; they differ from PortableStep only by rounding (about 1e-16 relative).
#define INTENTSIM_AVX2_FN __attribute__((target("avx2,fma"), always_inline)) inline

// sigmoid(x) = 1 / (1 + exp(-x)) with one division: t = -x (clamped to |t| <= 708) = n ln2 + r,
// |r| <= ln2 / 2 (Cody-Waite split of ln2, n ln2_hi exact), exp(r) = N / D with Cephes' rational
// form N, D = Q(r^2) +- r P(r^2) (the one Eigen's exp uses, about 1 ulp), so that
// sigmoid = D / (D + 2^n N), 2^n built in the exponent bits.
INTENTSIM_AVX2_FN __m256d Sigmoid4(__m256d x) {
  __m256d t = _mm256_sub_pd(_mm256_setzero_pd(), x);
  t = _mm256_min_pd(_mm256_max_pd(t, _mm256_set1_pd(-708.0)), _mm256_set1_pd(708.0));
  const __m256d n = _mm256_round_pd(_mm256_mul_pd(t, _mm256_set1_pd(1.4426950408889634)),
                                    _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256d r = _mm256_fnmadd_pd(n, _mm256_set1_pd(6.93147180369123816490e-01), t);
  r = _mm256_fnmadd_pd(n, _mm256_set1_pd(1.90821492927058770002e-10), r);
  const __m256d r2 = _mm256_mul_pd(r, r);
  __m256d p = _mm256_fmadd_pd(_mm256_set1_pd(1.26177193074810590878e-4), r2,
                              _mm256_set1_pd(3.02994407707441961300e-2));
  p = _mm256_mul_pd(_mm256_fmadd_pd(p, r2, _mm256_set1_pd(9.99999999999999999910e-1)), r);
  __m256d q = _mm256_fmadd_pd(_mm256_set1_pd(3.00198505138664455042e-6), r2,
                              _mm256_set1_pd(2.52448340349684104192e-3));
  q = _mm256_fmadd_pd(q, r2, _mm256_set1_pd(2.27265548208155028766e-1));
  q = _mm256_fmadd_pd(q, r2, _mm256_set1_pd(2.00000000000000000009e0));
  const __m256d num = _mm256_add_pd(q, p);
  const __m256d den = _mm256_sub_pd(q, p);
  // n + 1.5 * 2^52 + 1023 holds n + 1023 in its low mantissa bits; shifted into the exponent field
  // they give 2^n (n in [-1022, 1022] here).
  const __m256d biased = _mm256_add_pd(n, _mm256_set1_pd(0x1.8p52 + 1023.0));
  const __m256d scale = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_castpd_si256(biased), 52));
  return _mm256_div_pd(den, _mm256_fmadd_pd(scale, num, den));
}

// tanh(x) = 2 sigmoid(2x) - 1, as in Activate.
INTENTSIM_AVX2_FN __m256d Tanh4(__m256d x) {
  const __m256d two = _mm256_set1_pd(2.0);
  return _mm256_fmsub_pd(two, Sigmoid4(_mm256_mul_pd(two, x)), _mm256_set1_pd(1.0));
}

// Pre-activations of rows [r0, r0 + 16) and columns [b0, b0 + NB):
//   a = (b_ih + b_hh) + sum_k W_ih(:, k) x(k, :) + sum_k W_hh(:, k) h(k, :),
// accumulated in k order with one FMA per term.
template <int NB>
INTENTSIM_AVX2_FN void GateBlock(const LstmWeights& w, const double* x, std::ptrdiff_t x_stride,
                                 const double* h, double* a, int r0, int b0) {
  const int rows = static_cast<int>(w.weight_ih.rows());
  const int inputs = static_cast<int>(w.weight_ih.cols());
  const int hidden = static_cast<int>(w.weight_hh.cols());
  __m256d acc[NB][4];
  for (int v = 0; v < 4; ++v) {
    const __m256d bias = _mm256_add_pd(_mm256_loadu_pd(w.bias_ih.data() + r0 + 4 * v),
                                       _mm256_loadu_pd(w.bias_hh.data() + r0 + 4 * v));
    for (int j = 0; j < NB; ++j) acc[j][v] = bias;
  }
  const double* w_ih = w.weight_ih.data() + r0;
  for (int k = 0; k < inputs; ++k) {
    __m256d xb[NB];
    for (int j = 0; j < NB; ++j) xb[j] = _mm256_broadcast_sd(x + (b0 + j) * x_stride + k);
    for (int v = 0; v < 4; ++v) {
      const __m256d wv = _mm256_loadu_pd(w_ih + static_cast<std::ptrdiff_t>(k) * rows + 4 * v);
      for (int j = 0; j < NB; ++j) acc[j][v] = _mm256_fmadd_pd(wv, xb[j], acc[j][v]);
    }
  }
  const double* w_hh = w.weight_hh.data() + r0;
  for (int k = 0; k < hidden; ++k) {
    __m256d hb[NB];
    for (int j = 0; j < NB; ++j) hb[j] = _mm256_broadcast_sd(h + (b0 + j) * hidden + k);
    for (int v = 0; v < 4; ++v) {
      const __m256d wv = _mm256_loadu_pd(w_hh + static_cast<std::ptrdiff_t>(k) * rows + 4 * v);
      for (int j = 0; j < NB; ++j) acc[j][v] = _mm256_fmadd_pd(wv, hb[j], acc[j][v]);
    }
  }
  for (int j = 0; j < NB; ++j) {
    for (int v = 0; v < 4; ++v) {
      _mm256_storeu_pd(a + static_cast<std::ptrdiff_t>(b0 + j) * rows + r0 + 4 * v, acc[j][v]);
    }
  }
}

// GateBlock with 512-bit vectors (two per 16 rows) and NB columns. The same FMA sequence per
// element, so the gates are bit-identical to GateBlock's.
template <int NB>
__attribute__((target("avx512f"), always_inline)) inline void GateBlock512(
    const LstmWeights& w, const double* x, std::ptrdiff_t x_stride, const double* h, double* a,
    int r0, int b0) {
  const int rows = static_cast<int>(w.weight_ih.rows());
  const int inputs = static_cast<int>(w.weight_ih.cols());
  const int hidden = static_cast<int>(w.weight_hh.cols());
  __m512d acc[NB][2];
  for (int v = 0; v < 2; ++v) {
    const __m512d bias = _mm512_add_pd(_mm512_loadu_pd(w.bias_ih.data() + r0 + 8 * v),
                                       _mm512_loadu_pd(w.bias_hh.data() + r0 + 8 * v));
    for (int j = 0; j < NB; ++j) acc[j][v] = bias;
  }
  const double* w_ih = w.weight_ih.data() + r0;
  for (int k = 0; k < inputs; ++k) {
    const __m512d w0 = _mm512_loadu_pd(w_ih + static_cast<std::ptrdiff_t>(k) * rows);
    const __m512d w1 = _mm512_loadu_pd(w_ih + static_cast<std::ptrdiff_t>(k) * rows + 8);
    for (int j = 0; j < NB; ++j) {
      const __m512d xb = _mm512_set1_pd(x[(b0 + j) * x_stride + k]);
      acc[j][0] = _mm512_fmadd_pd(w0, xb, acc[j][0]);
      acc[j][1] = _mm512_fmadd_pd(w1, xb, acc[j][1]);
    }
  }
  const double* w_hh = w.weight_hh.data() + r0;
  for (int k = 0; k < hidden; ++k) {
    const __m512d w0 = _mm512_loadu_pd(w_hh + static_cast<std::ptrdiff_t>(k) * rows);
    const __m512d w1 = _mm512_loadu_pd(w_hh + static_cast<std::ptrdiff_t>(k) * rows + 8);
    for (int j = 0; j < NB; ++j) {
      const __m512d hb = _mm512_set1_pd(h[(b0 + j) * hidden + k]);
      acc[j][0] = _mm512_fmadd_pd(w0, hb, acc[j][0]);
      acc[j][1] = _mm512_fmadd_pd(w1, hb, acc[j][1]);
    }
  }
  for (int j = 0; j < NB; ++j) {
    double* out = a + static_cast<std::ptrdiff_t>(b0 + j) * rows + r0;
    _mm512_storeu_pd(out, acc[j][0]);
    _mm512_storeu_pd(out + 8, acc[j][1]);
  }
}

// Pre-activations of all gates, 512-bit wide (CPUs with AVX-512F).
__attribute__((target("avx512f"))) void Gates512(const LstmWeights& w, const double* x,
                                                 std::ptrdiff_t x_stride, const double* h,
                                                 double* a, int batch) {
  const int rows = static_cast<int>(w.weight_ih.rows());
  for (int r0 = 0; r0 < rows; r0 += 16) {
    int b0 = 0;
    for (; b0 + 5 <= batch; b0 += 5) GateBlock512<5>(w, x, x_stride, h, a, r0, b0);
    switch (batch - b0) {
      case 4:
        GateBlock512<4>(w, x, x_stride, h, a, r0, b0);
        break;
      case 3:
        GateBlock512<3>(w, x, x_stride, h, a, r0, b0);
        break;
      case 2:
        GateBlock512<2>(w, x, x_stride, h, a, r0, b0);
        break;
      case 1:
        GateBlock512<1>(w, x, x_stride, h, a, r0, b0);
        break;
      default:
        break;
    }
  }
}

// Pre-activations of all gates, 256-bit wide.
__attribute__((target("avx2,fma"))) void Gates256(const LstmWeights& w, const double* x,
                                                  std::ptrdiff_t x_stride, const double* h,
                                                  double* a, int batch) {
  const int rows = static_cast<int>(w.weight_ih.rows());
  for (int r0 = 0; r0 < rows; r0 += 16) {
    int b0 = 0;
    for (; b0 + 3 <= batch; b0 += 3) GateBlock<3>(w, x, x_stride, h, a, r0, b0);
    if (batch - b0 == 2) GateBlock<2>(w, x, x_stride, h, a, r0, b0);
    if (batch - b0 == 1) GateBlock<1>(w, x, x_stride, h, a, r0, b0);
  }
}

bool CpuHasAvx512() {
  static const bool kHas = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") != 0;
  }();
  return kHas;
}

// Needs hidden % 4 == 0 (so 4H is a multiple of 16 and every gate block starts on a vector).
__attribute__((target("avx2,fma"))) void Avx2Step(const LstmWeights& w,
                                                  const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                  LstmState* state) {
  const int hidden = w.hidden_size();
  const int rows = 4 * hidden;
  const int batch = state->batch();
  double* a = state->gates.data();
  const double* h_old = state->h.data();
  if (state->kernel == LstmKernel::kAuto && CpuHasAvx512()) {
    Gates512(w, x.data(), x.outerStride(), h_old, a, batch);
  } else {
    Gates256(w, x.data(), x.outerStride(), h_old, a, batch);
  }
  // All gates are computed from the old h; now activate and update the state column by column.
  for (int b = 0; b < batch; ++b) {
    double* ab = a + static_cast<std::ptrdiff_t>(b) * rows;
    double* cb = state->c.data() + static_cast<std::ptrdiff_t>(b) * hidden;
    double* hb = state->h.data() + static_cast<std::ptrdiff_t>(b) * hidden;
    for (int k = 0; k < hidden; k += 4) {
      const __m256d i = Sigmoid4(_mm256_loadu_pd(ab + k));
      const __m256d f = Sigmoid4(_mm256_loadu_pd(ab + hidden + k));
      const __m256d g = Tanh4(_mm256_loadu_pd(ab + 2 * hidden + k));
      const __m256d o = Sigmoid4(_mm256_loadu_pd(ab + 3 * hidden + k));
      _mm256_storeu_pd(ab + k, i);
      _mm256_storeu_pd(ab + hidden + k, f);
      _mm256_storeu_pd(ab + 2 * hidden + k, g);
      _mm256_storeu_pd(ab + 3 * hidden + k, o);
      const __m256d c = _mm256_fmadd_pd(f, _mm256_loadu_pd(cb + k), _mm256_mul_pd(i, g));
      _mm256_storeu_pd(cb + k, c);
      _mm256_storeu_pd(hb + k, _mm256_mul_pd(o, Tanh4(c)));
    }
  }
}

bool CpuHasAvx2Fma() {
  static const bool kHas = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return kHas;
}
#endif  // INTENTSIM_LSTM_AVX2

}  // namespace

bool LstmSimdStepAvailable(int hidden_size) {
#if INTENTSIM_LSTM_AVX2
  return hidden_size % 4 == 0 && CpuHasAvx2Fma();
#else
  (void)hidden_size;
  return false;
#endif
}

void LstmStep(const LstmWeights& w, const Eigen::Ref<const Eigen::MatrixXd>& x, LstmState* state) {
#if INTENTSIM_LSTM_AVX2
  if (state->kernel != LstmKernel::kPortable && LstmSimdStepAvailable(w.hidden_size())) {
    Avx2Step(w, x, state);
    return;
  }
#endif
  PortableStep(w, x, state);
}

void LstmGoalProbability(const LstmWeights& w, LstmState* state,
                         Eigen::Ref<Eigen::VectorXd> p_goal) {
  // softmax over two classes = sigmoid of the logit difference; plain loops in a fixed order
  // (a general product costs more than the arithmetic at 2 x H x B).
  const int hidden = w.hidden_size();
  for (Eigen::Index b = 0; b < state->h.cols(); ++b) {
    double z0 = 0.0, z1 = 0.0;
    for (int k = 0; k < hidden; ++k) {
      z0 += w.fc_weight(0, k) * state->h(k, b);
      z1 += w.fc_weight(1, k) * state->h(k, b);
    }
    state->logits(0, b) = z0;
    state->logits(1, b) = z1;
    const double d = z1 + w.fc_bias(1) - z0 - w.fc_bias(0);
    p_goal(b) = 1.0 / (1.0 + std::exp(-d));
  }
}

void LstmBatch::Validate(int input_size) const {
  const Eigen::Index batch = label.size();
  if (x.empty() || batch == 0) {
    throw std::invalid_argument("LstmBatch: empty batch (" + std::to_string(x.size()) + " steps, " +
                                std::to_string(batch) + " sequences)");
  }
  for (size_t t = 0; t < x.size(); ++t) {
    if (x[t].rows() != input_size || x[t].cols() != batch) {
      throw std::invalid_argument("LstmBatch: x[" + std::to_string(t) + "] is " + Shape(x[t]) +
                                  ", expected " + std::to_string(input_size) + "x" +
                                  std::to_string(batch));
    }
  }
  if (loss_weight.rows() != steps() || loss_weight.cols() != batch) {
    throw std::invalid_argument("LstmBatch: loss_weight is " + Shape(loss_weight) + ", expected " +
                                std::to_string(steps()) + "x" + std::to_string(batch));
  }
  if ((loss_weight.array() < 0.0).any() || !loss_weight.allFinite()) {
    throw std::invalid_argument("LstmBatch: loss weights must be finite and >= 0");
  }
  if ((label.array() < 0).any() || (label.array() > 1).any()) {
    throw std::invalid_argument("LstmBatch: labels must be 0 or 1");
  }
}

namespace {

// Forward pass over the batch, caching what backpropagation needs.
void Forward(const LstmWeights& w, const LstmBatch& batch, LstmWorkspace* ws) {
  const int hidden = w.hidden_size();
  const int steps = batch.steps();
  const Eigen::Index cols = batch.label.size();
  if (static_cast<int>(ws->gates.size()) < steps) {
    ws->gates.resize(steps);
    ws->c.resize(steps);
    ws->tanh_c.resize(steps);
    ws->h.resize(steps);
  }
  for (int t = 0; t < steps; ++t) {
    Eigen::MatrixXd& a = ws->gates[t];
    a.resize(4 * hidden, cols);
    a.noalias() = w.weight_ih * batch.x[t];
    if (t > 0) a.noalias() += w.weight_hh * ws->h[t - 1];
    for (Eigen::Index b = 0; b < cols; ++b) a.col(b) += w.bias_ih + w.bias_hh;
    Activate(a, hidden);
    auto i = a.topRows(hidden).array();
    auto f = a.middleRows(hidden, hidden).array();
    auto g = a.middleRows(2 * hidden, hidden).array();
    auto o = a.bottomRows(hidden).array();
    Eigen::MatrixXd& c = ws->c[t];
    c.resize(hidden, cols);
    if (t > 0) {
      c.array() = f * ws->c[t - 1].array() + i * g;
    } else {
      c.array() = i * g;
    }
    ws->tanh_c[t].resize(hidden, cols);
    ws->tanh_c[t].array() = 2.0 * (1.0 + (-2.0 * c.array()).exp()).inverse() - 1.0;
    ws->h[t].resize(hidden, cols);
    ws->h[t].array() = o * ws->tanh_c[t].array();
  }
}

// Softmax probabilities of step t (2 x B) into ws->probs; returns the weighted loss of the step.
double StepLoss(const LstmWeights& w, const LstmBatch& batch, int t, LstmWorkspace* ws) {
  ws->probs.noalias() = w.fc_weight * ws->h[t];
  double loss = 0.0;
  for (Eigen::Index b = 0; b < ws->probs.cols(); ++b) {
    const double z0 = ws->probs(0, b) + w.fc_bias(0);
    const double z1 = ws->probs(1, b) + w.fc_bias(1);
    const double m = std::max(z0, z1);
    const double log_sum = m + std::log(std::exp(z0 - m) + std::exp(z1 - m));
    const double weight = batch.loss_weight(t, b);
    const double z_label = batch.label(b) == 1 ? z1 : z0;
    if (weight > 0.0) loss += weight * (log_sum - z_label);
    ws->probs(0, b) = std::exp(z0 - log_sum);
    ws->probs(1, b) = std::exp(z1 - log_sum);
  }
  return loss;
}

}  // namespace

double LstmLoss(const LstmWeights& w, const LstmBatch& batch) {
  batch.Validate(w.input_size());
  LstmWorkspace ws;
  Forward(w, batch, &ws);
  double loss = 0.0;
  for (int t = 0; t < batch.steps(); ++t) loss += StepLoss(w, batch, t, &ws);
  return loss;
}

double LstmLossAndGradient(const LstmWeights& w, const LstmBatch& batch, LstmWorkspace* ws,
                           LstmWeights* grad) {
  batch.Validate(w.input_size());
  const int hidden = w.hidden_size();
  const Eigen::Index cols = batch.label.size();
  Forward(w, batch, ws);
  if (grad->input_size() != w.input_size() || grad->hidden_size() != hidden ||
      grad->bias_ih.size() != 4 * hidden) {
    *grad = LstmWeights::Zero(w.input_size(), hidden);
  } else {
    grad->weight_ih.setZero();
    grad->weight_hh.setZero();
    grad->bias_ih.setZero();
    grad->bias_hh.setZero();
    grad->fc_weight.setZero();
    grad->fc_bias.setZero();
  }
  ws->dh.setZero(hidden, cols);  // dL/dh_t flowing from step t+1
  ws->dc.setZero(hidden, cols);  // dL/dc_t flowing from step t+1
  ws->da.resize(4 * hidden, cols);
  ws->dz.resize(2, cols);
  double loss = 0.0;
  for (int t = batch.steps() - 1; t >= 0; --t) {
    loss += StepLoss(w, batch, t, ws);
    for (Eigen::Index b = 0; b < cols; ++b) {
      const double weight = batch.loss_weight(t, b);
      ws->dz(0, b) = weight * (ws->probs(0, b) - (batch.label(b) == 0 ? 1.0 : 0.0));
      ws->dz(1, b) = weight * (ws->probs(1, b) - (batch.label(b) == 1 ? 1.0 : 0.0));
    }
    grad->fc_weight.noalias() += ws->dz * ws->h[t].transpose();
    grad->fc_bias += ws->dz.rowwise().sum();
    ws->dh.noalias() += w.fc_weight.transpose() * ws->dz;

    const Eigen::MatrixXd& a = ws->gates[t];
    auto i = a.topRows(hidden).array();
    auto f = a.middleRows(hidden, hidden).array();
    auto g = a.middleRows(2 * hidden, hidden).array();
    auto o = a.bottomRows(hidden).array();
    auto tc = ws->tanh_c[t].array();
    // dc_t = dh_t .* o .* (1 - tanh^2 c_t) + (carried dc)
    ws->dc.array() += ws->dh.array() * o * (1.0 - tc * tc);
    ws->da.bottomRows(hidden).array() = ws->dh.array() * tc * o * (1.0 - o);
    ws->da.topRows(hidden).array() = ws->dc.array() * g * i * (1.0 - i);
    if (t > 0) {
      ws->da.middleRows(hidden, hidden).array() =
          ws->dc.array() * ws->c[t - 1].array() * f * (1.0 - f);
    } else {
      ws->da.middleRows(hidden, hidden).setZero();
    }
    ws->da.middleRows(2 * hidden, hidden).array() = ws->dc.array() * i * (1.0 - g * g);
    ws->dc.array() *= f;

    grad->weight_ih.noalias() += ws->da * batch.x[t].transpose();
    if (t > 0) grad->weight_hh.noalias() += ws->da * ws->h[t - 1].transpose();
    grad->bias_ih += ws->da.rowwise().sum();
    ws->dh.noalias() = w.weight_hh.transpose() * ws->da;
  }
  grad->bias_hh = grad->bias_ih;
  return loss;
}

void AdamOptions::Validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("AdamOptions::" + what); };
  if (!(learning_rate > 0.0) || !std::isfinite(learning_rate)) {
    fail("learning_rate = " + std::to_string(learning_rate) + "; violated constraint: > 0");
  }
  if (!(beta1 >= 0.0 && beta1 < 1.0)) {
    fail("beta1 = " + std::to_string(beta1) + "; violated constraint: in [0, 1)");
  }
  if (!(beta2 >= 0.0 && beta2 < 1.0)) {
    fail("beta2 = " + std::to_string(beta2) + "; violated constraint: in [0, 1)");
  }
  if (!(epsilon > 0.0)) fail("epsilon = " + std::to_string(epsilon) + "; violated constraint: > 0");
}

Adam::Adam(int num_parameters, AdamOptions options) : options_(options) {
  options_.Validate();
  m_.setZero(num_parameters);
  v_.setZero(num_parameters);
}

void Adam::Step(Eigen::Ref<Eigen::VectorXd> params, const Eigen::Ref<const Eigen::VectorXd>& grad) {
  if (params.size() != m_.size() || grad.size() != m_.size()) {
    throw std::invalid_argument("Adam::Step: " + std::to_string(params.size()) +
                                " parameters and " + std::to_string(grad.size()) +
                                " gradients, expected " + std::to_string(m_.size()));
  }
  ++t_;
  m_ = options_.beta1 * m_ + (1.0 - options_.beta1) * grad;
  v_ = options_.beta2 * v_ + (1.0 - options_.beta2) * grad.cwiseAbs2();
  const double c1 = 1.0 - std::pow(options_.beta1, t_);
  const double c2 = 1.0 - std::pow(options_.beta2, t_);
  params.array() -=
      options_.learning_rate * (m_.array() / c1) / ((v_.array() / c2).sqrt() + options_.epsilon);
}

}  // namespace intentsim::predictor
