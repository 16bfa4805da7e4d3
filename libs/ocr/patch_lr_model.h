// The logistic-regression text/non-text patch classifier of paper 001 §IV-B:
// the model, its weights file, and its training (L2-regularised logistic
// regression fitted by Newton's method / IRLS). The detector that runs it
// over a frame is patch_lr_detector.h; the features are patch_features.h.
//
// Weights file ("signmap-patch-lr v1"), a small UTF-8 text file:
//
//   signmap-patch-lr v1
//   # comments and blank lines are ignored
//   window_px 10
//   stride_px 3
//   disk_radius_px 2
//   canny_low 60
//   canny_high 160
//   max_edge_length_px 48
//   threshold 0.62
//   bias -1.9
//   mean <12 numbers>
//   std <12 numbers>
//   weights <12 numbers>
//
// The first line must be exactly the header; every key must appear exactly
// once (order free); numbers are decimal; std entries must be > 0. The
// probability of text for raw features f is
//   p = 1 / (1 + exp(-(bias + Σ_i weights[i] · (f[i] - mean[i]) / std[i]))),
// and a window is text when p >= threshold.
//
// The shipped weights (libs/ocr/models/patch_lr_v1.txt) are written by
// signmap-train-textdet; tools/train_textdet/main.cc has the command.
//
// Thread safety: value types and free functions without shared state.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/patch_features.h"

namespace signmap::ocr {

inline constexpr char kPatchLrHeader[] = "signmap-patch-lr v1";
// The weights file shipped in libs/ocr/models/ and compiled into the library.
inline constexpr char kPatchLrModelFile[] = "patch_lr_v1.txt";

struct PatchLrModel {
  PatchFeatureOptions features;  // how the features were computed (must match at run time)
  PatchFeatureVector mean{};     // per-feature standardisation
  PatchFeatureVector std{};      // > 0
  PatchFeatureVector weights{};  // on standardised features
  float bias = 0.0f;
  float threshold = 0.5f;  // probability above which a window is text, (0, 1)

  // Probability of text in [0, 1] for one window's raw features.
  float Probability(const PatchFeatureVector& raw) const;

  // OK, or INVALID_ARGUMENT naming the bad field (non-finite values, std <= 0,
  // threshold outside (0, 1), bad feature options).
  absl::Status Validate() const;
};

// The weights file text of `model` (full float precision; round-trips).
std::string SerializePatchLrModel(const PatchLrModel& model);

// Parses a weights file's text. `source` names it in error messages.
// Errors: INVALID_ARGUMENT "<source> line N: ..." for a wrong header or
// version, an unknown, missing or repeated key, a malformed number, the
// wrong count of values, or a model failing Validate().
absl::StatusOr<PatchLrModel> ParsePatchLrModel(const std::string& text,
                                               const std::string& source = "patch-lr weights");

// Reads and parses a weights file. Errors: NOT_FOUND when it cannot be
// opened; otherwise as ParsePatchLrModel.
absl::StatusOr<PatchLrModel> LoadPatchLrModel(const std::string& path);

// Writes SerializePatchLrModel(model) to `path`. Errors: INVALID_ARGUMENT for
// an invalid model, PERMISSION_DENIED / INTERNAL when the file cannot be
// written.
absl::Status SavePatchLrModel(const PatchLrModel& model, const std::string& path);

// The weights shipped with signmap (libs/ocr/models/patch_lr_v1.txt, compiled
// in). Errors: INTERNAL if the compiled-in copy does not parse (a build bug).
absl::StatusOr<PatchLrModel> DefaultPatchLrModel();

struct PatchLrTrainOptions {
  // L2 penalty on the weights (not the bias), per unit of total sample
  // weight: the loss is mean weighted log-loss + l2/2 · |w|². Keeps the
  // weights finite on separable data.
  double l2 = 1e-3;          // >= 0 (0 only for non-separable data)
  int max_iterations = 100;  // Newton steps, >= 1
  double tolerance = 1e-9;   // stop when the loss improves less than this, >= 0
  // Weight the classes so that each carries half of the total weight (text
  // patches are a small minority of a frame).
  bool balance_classes = true;
  // Classification threshold stored in the model. When choose_threshold is
  // set, the threshold in [0.05, 0.95] that maximises F_beta of the text
  // class on the training samples is chosen instead (beta < 1 favours
  // precision, i.e. fewer false boxes).
  float threshold = 0.5f;  // (0, 1)
  bool choose_threshold = true;
  float beta = 0.5f;             // > 0
  PatchFeatureOptions features;  // copied into the model (how samples were made)

  absl::Status Validate() const;
};

// Summary of a training run, for the tool's report.
struct PatchLrTrainReport {
  int samples = 0;
  int text_samples = 0;
  int iterations = 0;
  double final_loss = 0.0;  // regularised mean weighted log-loss
  // At the stored threshold, on the training samples (unweighted).
  double precision = 0.0;
  double recall = 0.0;
};

// Fits the classifier. Features are standardised with the samples' mean and
// standard deviation (a constant feature gets std 1).
// Errors: INVALID_ARGUMENT for bad options, no samples, only one class, or
// non-finite features; INTERNAL if the Newton system is singular.
absl::StatusOr<PatchLrModel> TrainPatchClassifier(const std::vector<PatchSample>& samples,
                                                  const PatchLrTrainOptions& options = {},
                                                  PatchLrTrainReport* report = nullptr);

}  // namespace signmap::ocr
