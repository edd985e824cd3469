#include "intentsim/predictor/lstm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "lstm_naive.h"

namespace intentsim::predictor {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Eigen::MatrixXd Uniform(int rows, int cols, std::mt19937_64& rng, double scale) {
  Eigen::MatrixXd m(rows, cols);
  for (int k = 0; k < m.size(); ++k) {
    m.data()[k] = (static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0) * scale;
  }
  return m;
}

// Two sequences of lengths 5 and 3 (the second padded), labels 1 and 0, uneven loss weights.
LstmBatch ToyBatch(int inputs, std::mt19937_64& rng) {
  LstmBatch batch;
  for (int t = 0; t < 5; ++t) batch.x.push_back(Uniform(inputs, 2, rng, 1.5));
  batch.loss_weight.setZero(5, 2);
  batch.loss_weight.col(0) << 0.1, 0.3, 0.0, 0.5, 1.0;
  batch.loss_weight.col(1).head(3) << 0.2, 0.7, 0.4;
  batch.label.resize(2);
  batch.label << 1, 0;
  return batch;
}

TEST(LstmTest, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(42);
  LstmWeights w = InitLstmWeights(3, 4, 3);
  Eigen::VectorXd flat = w.Flatten();
  flat = Uniform(static_cast<int>(flat.size()), 1, rng, 0.8);  // beyond the init range
  w.Unflatten(flat);
  const LstmBatch batch = ToyBatch(3, rng);

  LstmWorkspace ws;
  LstmWeights grad;
  const double loss = LstmLossAndGradient(w, batch, &ws, &grad);
  EXPECT_NEAR(loss, LstmLoss(w, batch), 1e-12);
  const Eigen::VectorXd analytic = grad.Flatten();

  const double eps = 1e-6;
  Eigen::VectorXd numeric(flat.size());
  for (int k = 0; k < flat.size(); ++k) {
    LstmWeights plus = w, minus = w;
    Eigen::VectorXd p = flat, m = flat;
    p(k) += eps;
    m(k) -= eps;
    plus.Unflatten(p);
    minus.Unflatten(m);
    numeric(k) = (LstmLoss(plus, batch) - LstmLoss(minus, batch)) / (2 * eps);
  }
  ASSERT_GT(analytic.norm(), 1e-3);
  for (int k = 0; k < flat.size(); ++k) {
    EXPECT_NEAR(analytic(k), numeric(k), 1e-7 + 1e-6 * std::abs(numeric(k))) << "parameter " << k;
  }
  // The padded steps of sequence 1 carry no loss, so a padded input has no influence.
  LstmBatch changed = batch;
  changed.x[4](0, 1) += 10.0;
  LstmWeights grad2;
  EXPECT_NEAR(LstmLossAndGradient(w, changed, &ws, &grad2), loss, 1e-12);
}

TEST(LstmTest, StepMatchesScalarReference) {
  std::mt19937_64 rng(5);
  const LstmWeights w = InitLstmWeights(4, 6, 11);
  const Eigen::MatrixXd x = Uniform(4, 7, rng, 2.0);
  LstmState state;
  state.Resize(6, 1);
  Eigen::VectorXd p(1);
  for (int t = 0; t < 7; ++t) {
    LstmStep(w, x.col(t), &state);
    LstmGoalProbability(w, &state, p);
    EXPECT_NEAR(p(0), testing::NaiveGoalProbability(w, x.leftCols(t + 1)), 1e-13) << "step " << t;
  }
}

// H = 20 (a multiple of 4) takes the AVX2 + FMA kernel where the CPU has it; it must agree with
// the portable kernel and the scalar reference, for an odd batch (blocking tails), and repeat
// bit for bit.
TEST(LstmTest, SimdKernelMatchesPortableKernelAndReference) {
  std::mt19937_64 rng(8);
  LstmWeights w = InitLstmWeights(5, 20, 4);
  Eigen::VectorXd flat = w.Flatten();
  flat = Uniform(static_cast<int>(flat.size()), 1, rng, 0.6);  // saturate some gates
  w.Unflatten(flat);
  constexpr int kBatch = 7, kSteps = 25;
  std::vector<Eigen::MatrixXd> x;
  for (int t = 0; t < kSteps; ++t) x.push_back(Uniform(5, kBatch, rng, 3.0));
  auto run = [&](LstmKernel kernel) {
    LstmState state;
    state.Resize(20, kBatch);
    state.kernel = kernel;
    Eigen::VectorXd p(kBatch);
    for (int t = 0; t < kSteps; ++t) LstmStep(w, x[t], &state);
    LstmGoalProbability(w, &state, p);
    return std::make_pair(state, p);
  };
  const auto [simd, p_simd] = run(LstmKernel::kAuto);
  const auto [portable, p_portable] = run(LstmKernel::kPortable);
  EXPECT_LT((simd.h - portable.h).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((simd.c - portable.c).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((simd.gates - portable.gates).cwiseAbs().maxCoeff(), 1e-13);
  for (int b = 0; b < kBatch; ++b) {
    Eigen::MatrixXd xb(5, kSteps);
    for (int t = 0; t < kSteps; ++t) xb.col(t) = x[t].col(b);
    EXPECT_NEAR(p_simd(b), testing::NaiveGoalProbability(w, xb), 1e-13) << "column " << b;
    EXPECT_NEAR(p_portable(b), p_simd(b), 1e-13) << "column " << b;
  }
  const auto [avx2, p_avx2] = run(LstmKernel::kAvx2);  // 256-bit products: the same bytes
  EXPECT_EQ(avx2.h, simd.h);
  EXPECT_EQ(avx2.c, simd.c);
  EXPECT_EQ(p_avx2, p_simd);
  const auto again = run(LstmKernel::kAuto);
  EXPECT_EQ(again.first.h, simd.h);
  EXPECT_EQ(again.second, p_simd);
}

TEST(LstmTest, InitIsDeterministicAndInPyTorchRange) {
  const LstmWeights a = InitLstmWeights(5, 20, 9);
  const LstmWeights b = InitLstmWeights(5, 20, 9);
  const LstmWeights c = InitLstmWeights(5, 20, 10);
  EXPECT_EQ(a.Flatten(), b.Flatten());
  EXPECT_NE(a.Flatten(), c.Flatten());
  const double bound = 1.0 / std::sqrt(20.0);
  EXPECT_LE(a.Flatten().cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(a.Flatten().cwiseAbs().maxCoeff(), 0.9 * bound);
  EXPECT_EQ(a.num_parameters(), 80 * 5 + 80 * 20 + 80 + 80 + 2 * 20 + 2);
}

TEST(LstmTest, ValidateNamesTheBadArray) {
  LstmWeights w = LstmWeights::Zero(3, 4);
  w.fc_weight.resize(2, 5);
  EXPECT_THAT([&] { w.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("fc_weight is 2x5, expected 2x4")));
  LstmBatch batch;
  batch.x.push_back(Eigen::MatrixXd::Zero(2, 1));
  batch.loss_weight.setZero(1, 1);
  batch.label.setConstant(1, 2);
  EXPECT_THAT([&] { batch.Validate(2); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("labels must be 0 or 1")));
}

TEST(AdamTest, FirstStepIsLearningRateTimesSign) {
  Adam adam(3, AdamOptions{});
  Eigen::VectorXd x(3);
  x << 1.0, 1.0, 1.0;
  Eigen::VectorXd g(3);
  g << 4.0, -0.01, 0.0;
  adam.Step(x, g);
  EXPECT_NEAR(x(0), 1.0 - 1e-3, 1e-9);
  EXPECT_NEAR(x(1), 1.0 + 1e-3, 1e-7);
  EXPECT_EQ(x(2), 1.0);
}

TEST(AdamTest, MinimisesAQuadratic) {
  // f(x) = sum_k s_k (x_k - a_k)^2 with badly scaled curvatures.
  Eigen::VectorXd a(3), s(3);
  a << 1.0, -2.0, 0.5;
  s << 100.0, 1.0, 0.01;
  AdamOptions options;
  options.learning_rate = 0.05;
  Adam adam(3, options);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  for (int k = 0; k < 3000; ++k) {
    const Eigen::VectorXd grad = 2.0 * s.cwiseProduct(x - a);
    adam.Step(x, grad);
  }
  EXPECT_NEAR(x(0), a(0), 1e-3);
  EXPECT_NEAR(x(1), a(1), 1e-3);
  EXPECT_NEAR(x(2), a(2), 1e-2);
  EXPECT_EQ(adam.steps(), 3000);
  AdamOptions bad;
  bad.beta1 = 1.0;
  EXPECT_THAT([&] { bad.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("beta1")));
}

}  // namespace
}  // namespace intentsim::predictor
