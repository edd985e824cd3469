#pragma once
// A scalar reference LSTM (plain loops, std::exp and std::tanh) used to check the vectorised one.

#include <cmath>
#include <vector>

#include "intentsim/predictor/lstm.h"

namespace intentsim::predictor::testing {

/// Goal probability after running `w` from a zero state over the columns of `x` (I x T).
inline double NaiveGoalProbability(const LstmWeights& w, const Eigen::MatrixXd& x) {
  const int H = w.hidden_size();
  std::vector<double> h(H, 0.0), c(H, 0.0), a(4 * H);
  auto sigmoid = [](double v) { return 1.0 / (1.0 + std::exp(-v)); };
  for (int t = 0; t < x.cols(); ++t) {
    for (int r = 0; r < 4 * H; ++r) {
      double s = w.bias_ih(r) + w.bias_hh(r);
      for (int k = 0; k < x.rows(); ++k) s += w.weight_ih(r, k) * x(k, t);
      for (int k = 0; k < H; ++k) s += w.weight_hh(r, k) * h[k];
      a[r] = s;
    }
    for (int k = 0; k < H; ++k) {
      const double i = sigmoid(a[k]), f = sigmoid(a[H + k]), g = std::tanh(a[2 * H + k]),
                   o = sigmoid(a[3 * H + k]);
      c[k] = f * c[k] + i * g;
      h[k] = o * std::tanh(c[k]);
    }
  }
  double z0 = w.fc_bias(0), z1 = w.fc_bias(1);
  for (int k = 0; k < H; ++k) {
    z0 += w.fc_weight(0, k) * h[k];
    z1 += w.fc_weight(1, k) * h[k];
  }
  return std::exp(z1) / (std::exp(z0) + std::exp(z1));
}

}  // namespace intentsim::predictor::testing
