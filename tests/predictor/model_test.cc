#include "intentsim/predictor/model.h"

#include <H5Cpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>

#include "intentsim/predictor/ensemble.h"

namespace intentsim::predictor {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string TmpPath(const std::string& name) {
  return std::string(INTENTSIM_TEST_TMPDIR) + "/" + name;
}

LstmModel MakeModel(Variant variant) {
  const VariantSpec spec = DefaultVariantSpec(variant);
  LstmModel m;
  m.variant = variant;
  m.feature_names = spec.features;
  m.feature_mean = Eigen::VectorXd::LinSpaced(m.input_size(), 0.3, 1.7);
  m.weights = InitLstmWeights(m.input_size(), spec.hidden_size, 17);
  m.window_samples = spec.window_samples;
  m.sample_step_frames = spec.sample_step_frames;
  if (spec.enhanced) m.thresholds = EnhancedThresholds{0.37, 0.15};
  return m;
}

TEST(ModelIoTest, SaveLoadRoundTripGivesIdenticalScores) {
  for (Variant v : AllVariants()) {
    const LstmModel model = MakeModel(v);
    const std::string path = TmpPath("model_" + VariantName(v) + ".h5");
    SaveModel(model, path);
    const LstmModel loaded = LoadModel(path, v);
    EXPECT_EQ(loaded.feature_names, model.feature_names);
    EXPECT_EQ(loaded.feature_mean, model.feature_mean);
    EXPECT_EQ(loaded.weights.Flatten(), model.weights.Flatten());
    EXPECT_EQ(loaded.window_samples, model.window_samples);
    EXPECT_EQ(loaded.thresholds.has_value(), model.thresholds.has_value());
    if (model.thresholds) {
      EXPECT_EQ(loaded.thresholds->score_threshold, 0.37);
      EXPECT_EQ(loaded.thresholds->gaze_threshold_m, 0.15);
    }

    LstmEnsemblePredictor a(std::make_shared<LstmModel>(model));
    LstmEnsemblePredictor b(std::make_shared<LstmModel>(loaded));
    a.ResetGoals(10);
    b.ResetGoals(10);
    for (int f = 0; f < 50; ++f) {
      FeatureMatrix raw(10, kNumFeatures);
      for (int k = 0; k < raw.size(); ++k) raw.data()[k] = std::sin(0.37 * k + f);
      raw = raw.cwiseAbs();
      a.Observe(raw);
      b.Observe(raw);
      ASSERT_EQ(a.scores(), b.scores()) << VariantName(v) << " frame " << f;
      ASSERT_EQ(a.PredictedGoal(), b.PredictedGoal());
    }
  }
}

TEST(ModelIoTest, WrongVariantIsAClearError) {
  const std::string path = TmpPath("model_select.h5");
  SaveModel(MakeModel(Variant::kLstmSelect), path);
  EXPECT_THAT([&] { LoadModel(path, Variant::kEnhanced); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("is variant 'lstm-select', expected 'enhanced'")));
}

TEST(ModelIoTest, MissingOrForeignFileIsAClearError) {
  EXPECT_THAT([] { LoadModel(TmpPath("no_such_model.h5")); },
              ThrowsMessage<std::runtime_error>(HasSubstr("no_such_model.h5")));
  const std::string text = TmpPath("not_a_model.h5");
  std::ofstream(text) << "hello";
  EXPECT_THAT([&] { LoadModel(text); },
              ThrowsMessage<std::runtime_error>(HasSubstr("is not an HDF5 file")));
}

// A saved lstm-buff model with one thing changed through the HDF5 API.
std::string SavedThenEdited(const std::string& name, const std::function<void(H5::H5File&)>& edit) {
  const std::string path = TmpPath(name);
  SaveModel(MakeModel(Variant::kLstmBuff), path);
  H5::H5File file(path, H5F_ACC_RDWR);
  edit(file);
  return path;
}

TEST(ModelIoTest, RayDistanceIsStoredAndFilesWithoutItWereTrainedOnTheHalfLine) {
  LstmModel half = MakeModel(Variant::kLstmBuff);
  half.ray_distance = RayDistance::kHalfLine;
  const std::string path = TmpPath("model_half_line.h5");
  SaveModel(half, path);
  EXPECT_EQ(LoadModel(path).ray_distance, RayDistance::kHalfLine);
  SaveModel(MakeModel(Variant::kLstmBuff), path);
  EXPECT_EQ(LoadModel(path).ray_distance, RayDistance::kLine);
  const auto set_version = [](H5::Group root, long long v) {
    root.removeAttr("format_version");
    root.createAttribute("format_version", H5::PredType::STD_I64LE, H5::DataSpace())
        .write(H5::PredType::NATIVE_LLONG, &v);
  };
  // A format version 1 file has no `ray_distance`; neither has a file without a version.
  const std::string v1 = SavedThenEdited("model_v1.h5", [&](H5::H5File& f) {
    f.openGroup("/").removeAttr("ray_distance");
    set_version(f.openGroup("/"), 1);
  });
  EXPECT_EQ(LoadModel(v1).ray_distance, RayDistance::kHalfLine);
  const std::string unversioned = SavedThenEdited("model_unversioned.h5", [](H5::H5File& f) {
    f.openGroup("/").removeAttr("ray_distance");
    f.openGroup("/").removeAttr("format_version");
  });
  EXPECT_EQ(LoadModel(unversioned).ray_distance, RayDistance::kHalfLine);
  // Version 2 needs it; later versions are not known.
  const std::string v2_without = SavedThenEdited(
      "model_v2_without.h5", [](H5::H5File& f) { f.openGroup("/").removeAttr("ray_distance"); });
  EXPECT_THAT([&] { LoadModel(v2_without); },
              ThrowsMessage<std::runtime_error>(HasSubstr("without the attribute 'ray_distance'")));
  const std::string v3 =
      SavedThenEdited("model_v3.h5", [&](H5::H5File& f) { set_version(f.openGroup("/"), 3); });
  EXPECT_THAT([&] { LoadModel(v3); },
              ThrowsMessage<std::runtime_error>(HasSubstr("unsupported format_version 3")));
  const std::string bad = SavedThenEdited("model_bad_ray.h5", [](H5::H5File& f) {
    H5::Group root = f.openGroup("/");
    root.removeAttr("ray_distance");
    H5::StrType t(H5::PredType::C_S1, 3);
    root.createAttribute("ray_distance", t, H5::DataSpace()).write(t, std::string("ray"));
  });
  EXPECT_THAT([&] { LoadModel(bad); },
              ThrowsMessage<std::runtime_error>(HasSubstr("unknown ray distance 'ray'")));
}

TEST(ModelIoTest, ThePredictorComputesTheFeaturesWithTheModelsRayDistance) {
  LstmModel half = MakeModel(Variant::kLstmBuff);
  half.ray_distance = RayDistance::kHalfLine;
  FeatureOptions line;  // the default: the whole line
  const LstmEnsemblePredictor p(std::make_shared<LstmModel>(half), "", line);
  EXPECT_EQ(p.extractor().options().ray_distance, RayDistance::kHalfLine);
}

// Found by model_fuzz: an integer or string attribute stored as an array was read into a single
// value (a stack overflow); ranks above 2, NaN weights and windows beyond int were accepted.
TEST(ModelIoTest, MalformedAttributesAndDatasetsAreClearErrors) {
  const auto replace_int_attr = [](const char* name, std::vector<long long> values) {
    return [=](H5::H5File& f) {
      H5::Group root = f.openGroup("/");
      root.removeAttr(name);
      hsize_t n = values.size();
      root.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(1, &n))
          .write(H5::PredType::NATIVE_LLONG, values.data());
    };
  };
  EXPECT_THAT(
      [&] {
        LoadModel(SavedThenEdited("m_window_array.h5", replace_int_attr("window", {20, 1, 2})));
      },
      ThrowsMessage<std::runtime_error>(
          HasSubstr("m_window_array.h5: attribute 'window' holds 3 values, expected one")));
  EXPECT_THAT(
      [&] {
        LoadModel(SavedThenEdited("m_window_huge.h5", replace_int_attr("window", {4294967316LL})));
      },
      ThrowsMessage<std::runtime_error>(HasSubstr("window = 4294967316, expected 0")));
  EXPECT_THAT(
      [&] {
        LoadModel(SavedThenEdited("m_variant_array.h5", [](H5::H5File& f) {
          H5::Group root = f.openGroup("/");
          root.removeAttr("variant");
          H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
          const char* v[2] = {"lstm-buff", "lstm"};
          hsize_t n = 2;
          root.createAttribute("variant", t, H5::DataSpace(1, &n)).write(t, v);
        }));
      },
      ThrowsMessage<std::runtime_error>(HasSubstr("attribute 'variant' holds 2 values")));
  EXPECT_THAT(
      [&] {
        LoadModel(SavedThenEdited("m_rank3.h5", [](H5::H5File& f) {
          f.unlink("fc_bias");
          hsize_t d[3] = {2, 1, 1};
          const double v[2] = {0, 0};
          f.createDataSet("fc_bias", H5::PredType::IEEE_F64LE, H5::DataSpace(3, d))
              .write(v, H5::PredType::NATIVE_DOUBLE);
        }));
      },
      ThrowsMessage<std::runtime_error>(HasSubstr("dataset 'fc_bias' has rank 3, expected 1")));
  EXPECT_THAT(
      [&] {
        LoadModel(SavedThenEdited("m_nan.h5", [](H5::H5File& f) {
          f.unlink("fc_bias");
          hsize_t d[1] = {2};
          const double v[2] = {0, std::nan("")};
          f.createDataSet("fc_bias", H5::PredType::IEEE_F64LE, H5::DataSpace(1, d))
              .write(v, H5::PredType::NATIVE_DOUBLE);
        }));
      },
      ThrowsMessage<std::runtime_error>(
          HasSubstr("m_nan.h5: dataset 'fc_bias' holds NaN or infinite values")));
}

TEST(ModelTest, ValidateCatchesFeatureCountAndThresholdMismatch) {
  LstmModel m = MakeModel(Variant::kLstmBuff);
  m.weights = InitLstmWeights(16, 20, 1);  // weights of the all-features variant
  m.feature_mean = Eigen::VectorXd::Ones(5);
  EXPECT_THAT([&] { m.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("weight_ih has 16 input columns")));
  EXPECT_THAT([&] { SaveModel(m, TmpPath("bad.h5")); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("another feature set")));
  LstmModel e = MakeModel(Variant::kEnhanced);
  e.thresholds.reset();
  EXPECT_THAT([&] { e.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("enhanced rules need thresholds")));
  LstmModel u = MakeModel(Variant::kLstm);
  u.feature_names[0] = "elbow_euc";
  EXPECT_THAT([&] { u.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("unknown feature 'elbow_euc'")));
}

TEST(VariantTest, NamesAndPaperSettings) {
  EXPECT_EQ(ParseVariant("lstm-nogaze"), Variant::kLstmNoGaze);
  EXPECT_THAT([] { ParseVariant("gru"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("unknown variant 'gru'")));
  EXPECT_EQ(DefaultVariantSpec(Variant::kLstm).features.size(), 16u);
  EXPECT_EQ(DefaultVariantSpec(Variant::kLstm).window_samples, 0);
  EXPECT_EQ(DefaultVariantSpec(Variant::kLstmBuff).window_samples, 20);
  EXPECT_EQ(DefaultVariantSpec(Variant::kLstmNoGaze).hidden_size, 40);
  EXPECT_TRUE(DefaultVariantSpec(Variant::kEnhanced).enhanced);
}

}  // namespace
}  // namespace intentsim::predictor
