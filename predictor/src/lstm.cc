#include "intentsim/predictor/lstm.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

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

void LstmStep(const LstmWeights& w, const Eigen::Ref<const Eigen::MatrixXd>& x, LstmState* state) {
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

void LstmGoalProbability(const LstmWeights& w, LstmState* state,
                         Eigen::Ref<Eigen::VectorXd> p_goal) {
  state->logits.noalias() = w.fc_weight * state->h;
  for (Eigen::Index b = 0; b < state->logits.cols(); ++b) {
    // softmax over two classes = sigmoid of the logit difference
    const double d = state->logits(1, b) + w.fc_bias(1) - state->logits(0, b) - w.fc_bias(0);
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
