// Patch features against hand-computed values, logistic-regression training
// on a toy set, and the weights file format (patch_features.h,
// patch_lr_model.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "libs/ocr/patch_features.h"
#include "libs/ocr/patch_lr_model.h"

namespace signmap::ocr {
namespace {

using ::testing::HasSubstr;

// A 20x20 frame: columns 0-9 black, 10-19 white (a vertical step between
// columns 9 and 10, uniform along y).
cv::Mat StepImage() {
  cv::Mat grey = cv::Mat::zeros(20, 20, CV_8U);
  grey.colRange(10, 20).setTo(255);
  return grey;
}

TEST(PatchFeaturesTest, DiskOfRadiusOneIsACross) {
  // The hand computation below relies on S being the 5-pixel cross.
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  EXPECT_EQ(cv::countNonZero(k), 5);
  EXPECT_EQ(k.at<uint8_t>(0, 0), 0);
}

TEST(PatchFeaturesTest, StepEdgeMatchesHandComputedValues) {
  PatchFeatureOptions options;
  options.disk_radius_px = 1;  // S = cross of 5 pixels, weight 1/5 each
  const absl::StatusOr<PatchFeatureMaps> maps = ComputePatchFeatureMaps(StepImage(), options);
  ASSERT_TRUE(maps.ok()) << maps.status();
  // Window cols 5-14, rows 5-14 (contains the edge with the disk's reach).
  const PatchFeatureVector f = WindowFeatures(*maps, cv::Point(5, 5), 10);
  // |D*I| = 0.5 on columns 9 and 10 (Sobel/8 of a 0→1 step).
  // E = S*|D*I|: col 8: 0.5/5 = 0.1; col 9: (3·0.5 + 0.5)/5 = 0.4; col 10: 0.4;
  // col 11: 0.1 → max 0.4, min 0, mean (0.1+0.4+0.4+0.1)·10/100 = 0.1.
  EXPECT_NEAR(f[3], 0.4f, 1e-6);
  EXPECT_NEAR(f[4], 0.0f, 1e-6);
  EXPECT_NEAR(f[5], 0.1f, 1e-6);
  // S*I: col 9: 1/5 = 0.2, col 10: 4/5 = 0.8 → (I - S*I)² = 0.04 on cols 9, 10.
  // V = S*(...)²: col 8: 0.008, col 9: 4·0.04/5 = 0.032, col 10: 0.032,
  // col 11: 0.008 → max 0.032, min 0, mean 0.8·10/100 = 0.008.
  EXPECT_NEAR(f[0], 0.032f, 1e-6);
  EXPECT_NEAR(f[1], 0.0f, 1e-6);
  EXPECT_NEAR(f[2], 0.008f, 1e-6);
  // Canny keeps one column of the step (20 px long, shorter than 48): a
  // vertical edge of strength |Dx| = 0.5 → max 0.5, min 0, mean 10·0.5/100.
  EXPECT_NEAR(f[6], 0.0f, 1e-6);  // no horizontal edges
  EXPECT_NEAR(f[8], 0.0f, 1e-6);
  EXPECT_NEAR(f[9], 0.5f, 1e-6);
  EXPECT_NEAR(f[10], 0.0f, 1e-6);
  EXPECT_NEAR(f[11], 0.05f, 1e-6);
  // A window on the flat black part has all-zero features.
  const PatchFeatureVector flat = WindowFeatures(*maps, cv::Point(0, 0), 6);
  for (float v : flat) EXPECT_NEAR(v, 0.0f, 1e-6);
}

TEST(PatchFeaturesTest, LongEdgesAreNotTextEdges) {
  PatchFeatureOptions options;
  options.disk_radius_px = 1;
  options.max_edge_length_px = 10;  // the 20 px step edge is now "long"
  const absl::StatusOr<PatchFeatureMaps> maps = ComputePatchFeatureMaps(StepImage(), options);
  ASSERT_TRUE(maps.ok());
  EXPECT_EQ(cv::countNonZero(maps->vertical_edges), 0);
  EXPECT_EQ(cv::countNonZero(maps->horizontal_edges), 0);
}

TEST(PatchFeaturesTest, GridHasOneWindowEveryStride) {
  const cv::Mat grey(40, 31, CV_8U, cv::Scalar(100));
  const absl::StatusOr<PatchGrid> grid = ComputePatchGrid(grey, {});
  ASSERT_TRUE(grid.ok());
  EXPECT_EQ(grid->cols, (31 - 10) / 3 + 1);
  EXPECT_EQ(grid->rows, (40 - 10) / 3 + 1);
  EXPECT_EQ(grid->features.size(), static_cast<size_t>(grid->cols * grid->rows));
}

TEST(PatchFeaturesTest, RejectsBadFrames) {
  EXPECT_EQ(ComputePatchFeatureMaps(cv::Mat(), {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputePatchFeatureMaps(cv::Mat(5, 5, CV_8U), {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputePatchFeatureMaps(cv::Mat(20, 20, CV_32F), {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Toy set: feature 0 and 2 decide the class (x0 + x2 > 1), a constant
// feature 5, the rest noise.
std::vector<PatchSample> ToySet(int n, unsigned seed) {
  cv::RNG rng(seed);
  std::vector<PatchSample> samples;
  while (static_cast<int>(samples.size()) < n) {
    PatchSample s;
    for (float& v : s.features) v = static_cast<float>(rng.uniform(0.0, 1.0));
    s.features[5] = 3.0f;
    const float margin = s.features[0] + s.features[2] - 1.0f;
    if (std::fabs(margin) < 0.1f) continue;  // a gap: linearly separable
    s.text = margin > 0;
    samples.push_back(s);
  }
  return samples;
}

TEST(PatchLrTrainTest, SeparatesALinearlySeparableSet) {
  const std::vector<PatchSample> samples = ToySet(400, 7);
  PatchLrTrainOptions options;
  options.choose_threshold = false;
  PatchLrTrainReport report;
  const absl::StatusOr<PatchLrModel> model = TrainPatchClassifier(samples, options, &report);
  ASSERT_TRUE(model.ok()) << model.status();
  int errors = 0;
  for (const PatchSample& s : samples) errors += (model->Probability(s.features) >= 0.5f) != s.text;
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(report.precision, 1.0);
  EXPECT_EQ(report.recall, 1.0);
  EXPECT_GT(model->weights[0], 1.0f);
  EXPECT_GT(model->weights[2], 1.0f);
  EXPECT_FLOAT_EQ(model->std[5], 1.0f);  // constant feature
  // Held-out points from the same distribution.
  errors = 0;
  for (const PatchSample& s : ToySet(200, 99))
    errors += (model->Probability(s.features) >= 0.5f) != s.text;
  EXPECT_LE(errors, 2);
}

TEST(PatchLrTrainTest, RejectsOneClassAndEmptySets) {
  EXPECT_EQ(TrainPatchClassifier({}).status().code(), absl::StatusCode::kInvalidArgument);
  std::vector<PatchSample> one(10);
  EXPECT_EQ(TrainPatchClassifier(one).status().code(), absl::StatusCode::kInvalidArgument);
}

PatchLrModel SomeModel() {
  PatchLrModel m;
  for (int i = 0; i < kNumPatchFeatures; ++i) {
    m.mean[i] = 0.1f * i + 1.0f / 3.0f;
    m.std[i] = 0.5f + 0.01f * i;
    m.weights[i] = -1.7f + 0.3f * i;
  }
  m.bias = -2.25f;
  m.threshold = 0.61f;
  m.features.max_edge_length_px = 40;
  m.features.canny_low = 55.5;
  return m;
}

TEST(PatchLrModelTest, WeightsFileRoundTrips) {
  const PatchLrModel m = SomeModel();
  const std::string text = SerializePatchLrModel(m);
  EXPECT_EQ(text.rfind("signmap-patch-lr v1\n", 0), 0u);
  const absl::StatusOr<PatchLrModel> back = ParsePatchLrModel(text);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->mean, m.mean);
  EXPECT_EQ(back->std, m.std);
  EXPECT_EQ(back->weights, m.weights);
  EXPECT_EQ(back->bias, m.bias);
  EXPECT_EQ(back->threshold, m.threshold);
  EXPECT_EQ(back->features.max_edge_length_px, 40);
  EXPECT_EQ(back->features.canny_low, 55.5);
  // Through a file as well.
  const std::string path = std::string(SIGNMAP_BINARY_DIR) + "/patch_lr_roundtrip_test.txt";
  ASSERT_TRUE(SavePatchLrModel(m, path).ok());
  const absl::StatusOr<PatchLrModel> loaded = LoadPatchLrModel(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->weights, m.weights);
  std::remove(path.c_str());
}

TEST(PatchLrModelTest, CorruptFilesAreRejectedWithAClearError) {
  const std::string good = SerializePatchLrModel(SomeModel());
  auto parse_error = [](const std::string& text) {
    const absl::StatusOr<PatchLrModel> m = ParsePatchLrModel(text, "w.txt");
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument) << text;
    return std::string(m.status().message());
  };
  EXPECT_THAT(parse_error(""), HasSubstr("header"));
  EXPECT_THAT(parse_error("signmap-patch-lr v2\n"), HasSubstr("header"));
  std::string text = good;
  text.replace(text.find("bias "), 5, "bias x");
  EXPECT_THAT(parse_error(text), HasSubstr("not a finite number"));
  text = good;
  text.erase(text.find("threshold"),
             text.find('\n', text.find("threshold")) - text.find("threshold") + 1);
  EXPECT_THAT(parse_error(text), HasSubstr("missing key \"threshold\""));
  EXPECT_THAT(parse_error(good + "bias 1\n"), HasSubstr("repeated"));
  EXPECT_THAT(parse_error(good + "colour 1\n"), HasSubstr("unknown key"));
  text = good;
  text.replace(text.find("std "), 4, "std 0 ");  // 13 values
  EXPECT_THAT(parse_error(text), HasSubstr("needs 12 value(s), got 13"));
  text = good;
  text.replace(text.find("threshold "), 10, "threshold 1");  // 10.61 or 1... > 1
  EXPECT_THAT(parse_error(text), HasSubstr("threshold"));
  EXPECT_THAT(parse_error(good.substr(0, good.size() / 2)), HasSubstr("w.txt line"));
  EXPECT_EQ(LoadPatchLrModel("/nonexistent/patch_lr.txt").status().code(),
            absl::StatusCode::kNotFound);
}

TEST(PatchLrModelTest, ShippedWeightsParse) {
  const absl::StatusOr<PatchLrModel> m = DefaultPatchLrModel();
  ASSERT_TRUE(m.ok()) << m.status();
  const absl::StatusOr<PatchLrModel> file =
      LoadPatchLrModel(std::string(SIGNMAP_SOURCE_DIR) + "/libs/ocr/models/patch_lr_v1.txt");
  ASSERT_TRUE(file.ok()) << file.status();
  EXPECT_EQ(file->weights, m->weights) << "re-run CMake after retraining";
}

}  // namespace
}  // namespace signmap::ocr
