#include "libs/ocr/patch_lr_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "libs/common/status_macros.h"
#include "libs/ocr/patch_lr_default_weights.h"  // generated from models/patch_lr_v1.txt

namespace signmap::ocr {
namespace {

constexpr int kN = kNumPatchFeatures;

bool AllFinite(const PatchFeatureVector& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

std::string JoinVector(const PatchFeatureVector& v) {
  // %.9g round-trips a float exactly.
  return absl::StrJoin(v, " ", [](std::string* out, float x) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.9g", x);
    out->append(buf);
  });
}

double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

}  // namespace

float PatchLrModel::Probability(const PatchFeatureVector& raw) const {
  double z = bias;
  for (int i = 0; i < kN; ++i) z += weights[i] * (raw[i] - mean[i]) / std[i];
  return static_cast<float>(Sigmoid(z));
}

absl::Status PatchLrModel::Validate() const {
  RETURN_IF_ERROR(features.Validate());
  if (!AllFinite(mean) || !AllFinite(std) || !AllFinite(weights) || !std::isfinite(bias)) {
    return absl::InvalidArgumentError("patch-lr model: mean, std, weights and bias must be finite");
  }
  for (int i = 0; i < kN; ++i) {
    if (!(std[i] > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("patch-lr model: std[", i, "] must be > 0, got ", std[i]));
    }
  }
  if (!(threshold > 0 && threshold < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("patch-lr model: threshold must be in (0, 1), got ", threshold));
  }
  return absl::OkStatus();
}

std::string SerializePatchLrModel(const PatchLrModel& m) {
  std::string out = absl::StrCat(kPatchLrHeader, "\n");
  absl::StrAppend(&out, "# Logistic-regression text patch classifier (paper 001 sec. IV-B).\n",
                  "# Features: ", absl::StrJoin(PatchFeatureNames(), " "), "\n");
  char buf[128];
  absl::StrAppend(&out, "window_px ", m.features.window_px, "\n");
  absl::StrAppend(&out, "stride_px ", m.features.stride_px, "\n");
  absl::StrAppend(&out, "disk_radius_px ", m.features.disk_radius_px, "\n");
  std::snprintf(buf, sizeof(buf), "canny_low %.17g\ncanny_high %.17g\n", m.features.canny_low,
                m.features.canny_high);
  out += buf;
  absl::StrAppend(&out, "max_edge_length_px ", m.features.max_edge_length_px, "\n");
  std::snprintf(buf, sizeof(buf), "threshold %.9g\nbias %.9g\n", m.threshold, m.bias);
  out += buf;
  absl::StrAppend(&out, "mean ", JoinVector(m.mean), "\n");
  absl::StrAppend(&out, "std ", JoinVector(m.std), "\n");
  absl::StrAppend(&out, "weights ", JoinVector(m.weights), "\n");
  return out;
}

absl::StatusOr<PatchLrModel> ParsePatchLrModel(const std::string& text, const std::string& source) {
  std::vector<std::string> lines = absl::StrSplit(text, '\n');
  auto error = [&source](int line, const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat(source, " line ", line, ": ", what));
  };
  if (lines.empty() || absl::StripAsciiWhitespace(lines[0]) != kPatchLrHeader) {
    return error(1, absl::StrCat("expected the header \"", kPatchLrHeader,
                                 "\" (not a signmap patch-lr weights file, or another version)"));
  }
  // key → (line number, values)
  std::map<std::string, std::pair<int, std::vector<double>>> entries;
  for (size_t i = 1; i < lines.size(); ++i) {
    const absl::string_view line = absl::StripAsciiWhitespace(lines[i]);
    if (line.empty() || line[0] == '#') continue;
    std::vector<absl::string_view> tokens =
        absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    const std::string key(tokens[0]);
    std::vector<double> values;
    for (size_t t = 1; t < tokens.size(); ++t) {
      double v;
      if (!absl::SimpleAtod(tokens[t], &v) || !std::isfinite(v)) {
        return error(i + 1, absl::StrCat("\"", tokens[t], "\" is not a finite number"));
      }
      values.push_back(v);
    }
    if (!entries.emplace(key, std::make_pair(static_cast<int>(i + 1), values)).second) {
      return error(i + 1, absl::StrCat("key \"", key, "\" repeated"));
    }
  }
  static const std::map<std::string, size_t> kExpected = {
      {"window_px", 1}, {"stride_px", 1},  {"disk_radius_px", 1},
      {"canny_low", 1}, {"canny_high", 1}, {"max_edge_length_px", 1},
      {"threshold", 1}, {"bias", 1},       {"mean", kN},
      {"std", kN},      {"weights", kN}};
  for (const auto& [key, entry] : entries) {
    const auto it = kExpected.find(key);
    if (it == kExpected.end()) return error(entry.first, absl::StrCat("unknown key \"", key, "\""));
    if (entry.second.size() != it->second) {
      return error(entry.first, absl::StrCat("\"", key, "\" needs ", it->second, " value(s), got ",
                                             entry.second.size()));
    }
  }
  for (const auto& [key, count] : kExpected) {
    if (!entries.count(key)) {
      return error(static_cast<int>(lines.size()), absl::StrCat("missing key \"", key, "\""));
    }
  }
  auto scalar = [&](const std::string& key) { return entries[key].second[0]; };
  auto integer = [&](const std::string& key, int* out) -> absl::Status {
    const double v = scalar(key);
    if (v != std::floor(v) || std::fabs(v) > 1e6) {
      return error(entries[key].first, absl::StrCat("\"", key, "\" must be an integer"));
    }
    *out = static_cast<int>(v);
    return absl::OkStatus();
  };
  PatchLrModel m;
  RETURN_IF_ERROR(integer("window_px", &m.features.window_px));
  RETURN_IF_ERROR(integer("stride_px", &m.features.stride_px));
  RETURN_IF_ERROR(integer("disk_radius_px", &m.features.disk_radius_px));
  RETURN_IF_ERROR(integer("max_edge_length_px", &m.features.max_edge_length_px));
  m.features.canny_low = scalar("canny_low");
  m.features.canny_high = scalar("canny_high");
  m.threshold = static_cast<float>(scalar("threshold"));
  m.bias = static_cast<float>(scalar("bias"));
  for (int i = 0; i < kN; ++i) {
    m.mean[i] = static_cast<float>(entries["mean"].second[i]);
    m.std[i] = static_cast<float>(entries["std"].second[i]);
    m.weights[i] = static_cast<float>(entries["weights"].second[i]);
  }
  if (absl::Status s = m.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": ", s.message()));
  }
  return m;
}

absl::StatusOr<PatchLrModel> LoadPatchLrModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open patch-lr weights file ", path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParsePatchLrModel(buffer.str(), path);
}

absl::Status SavePatchLrModel(const PatchLrModel& model, const std::string& path) {
  RETURN_IF_ERROR(model.Validate());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  out << SerializePatchLrModel(model);
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("error writing ", path));
  return absl::OkStatus();
}

absl::StatusOr<PatchLrModel> DefaultPatchLrModel() {
  absl::StatusOr<PatchLrModel> model =
      ParsePatchLrModel(kPatchLrDefaultWeights, "compiled-in libs/ocr/models/patch_lr_v1.txt");
  if (!model.ok()) return absl::InternalError(model.status().message());
  return model;
}

absl::Status PatchLrTrainOptions::Validate() const {
  if (!(l2 >= 0) || !std::isfinite(l2)) {
    return absl::InvalidArgumentError(absl::StrCat("train.l2 must be >= 0, got ", l2));
  }
  if (max_iterations < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("train.max_iterations must be >= 1, got ", max_iterations));
  }
  if (!(tolerance >= 0)) return absl::InvalidArgumentError("train.tolerance must be >= 0");
  if (!(threshold > 0 && threshold < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("train.threshold must be in (0, 1), got ", threshold));
  }
  if (!(beta > 0)) return absl::InvalidArgumentError("train.beta must be > 0");
  return features.Validate();
}

absl::StatusOr<PatchLrModel> TrainPatchClassifier(const std::vector<PatchSample>& samples,
                                                  const PatchLrTrainOptions& options,
                                                  PatchLrTrainReport* report) {
  RETURN_IF_ERROR(options.Validate());
  const int n = static_cast<int>(samples.size());
  int n_text = 0;
  for (const PatchSample& s : samples) {
    if (!AllFinite(s.features)) {
      return absl::InvalidArgumentError("samples: a feature vector is not finite");
    }
    n_text += s.text;
  }
  if (n_text == 0 || n_text == n) {
    return absl::InvalidArgumentError(absl::StrCat(
        "samples: training needs both text and background patches, got ", n_text, " text of ", n));
  }
  PatchLrModel model;
  model.features = options.features;
  // Standardisation.
  std::array<double, kN> mean{}, var{};
  for (const PatchSample& s : samples) {
    for (int i = 0; i < kN; ++i) mean[i] += s.features[i];
  }
  for (int i = 0; i < kN; ++i) mean[i] /= n;
  for (const PatchSample& s : samples) {
    for (int i = 0; i < kN; ++i) var[i] += (s.features[i] - mean[i]) * (s.features[i] - mean[i]);
  }
  for (int i = 0; i < kN; ++i) {
    model.mean[i] = static_cast<float>(mean[i]);
    const double sd = std::sqrt(var[i] / n);
    model.std[i] = sd > 1e-12 ? static_cast<float>(sd) : 1.0f;
  }
  // Design matrix: standardised features plus a constant for the bias (last).
  constexpr int kD = kN + 1;
  std::vector<std::array<double, kD>> X(n);
  std::vector<double> y(n), sample_weight(n);
  const double w_text = options.balance_classes ? 0.5 * n / n_text : 1.0;
  const double w_back = options.balance_classes ? 0.5 * n / (n - n_text) : 1.0;
  for (int r = 0; r < n; ++r) {
    for (int i = 0; i < kN; ++i) X[r][i] = (samples[r].features[i] - model.mean[i]) / model.std[i];
    X[r][kN] = 1.0;
    y[r] = samples[r].text ? 1.0 : 0.0;
    sample_weight[r] = (samples[r].text ? w_text : w_back) / n;  // sums to 1
  }
  auto dot = [](const std::array<double, kD>& a, const cv::Mat& b) {
    double z = 0;
    for (int i = 0; i < kD; ++i) z += a[i] * b.at<double>(i);
    return z;
  };
  auto loss_of = [&](const cv::Mat& b) {
    double loss = 0;
    for (int r = 0; r < n; ++r) {
      const double z = dot(X[r], b);
      // log(1 + e^z) - y z, computed stably.
      const double softplus = z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z));
      loss += sample_weight[r] * (softplus - y[r] * z);
    }
    for (int i = 0; i < kN; ++i) loss += 0.5 * options.l2 * b.at<double>(i) * b.at<double>(i);
    return loss;
  };
  cv::Mat beta = cv::Mat::zeros(kD, 1, CV_64F);
  double loss = loss_of(beta);
  int iterations = 0;
  for (; iterations < options.max_iterations; ++iterations) {
    cv::Mat gradient = cv::Mat::zeros(kD, 1, CV_64F);
    cv::Mat hessian = cv::Mat::zeros(kD, kD, CV_64F);
    double* g = gradient.ptr<double>();
    double* h = hessian.ptr<double>();
    for (int r = 0; r < n; ++r) {
      const double p = Sigmoid(dot(X[r], beta));
      const double gr = sample_weight[r] * (p - y[r]);
      const double hr = sample_weight[r] * std::max(p * (1 - p), 1e-12);
      for (int i = 0; i < kD; ++i) {
        g[i] += gr * X[r][i];
        for (int j = i; j < kD; ++j) h[i * kD + j] += hr * X[r][i] * X[r][j];
      }
    }
    for (int i = 0; i < kD; ++i) {
      for (int j = 0; j < i; ++j) h[i * kD + j] = h[j * kD + i];
    }
    for (int i = 0; i < kN; ++i) {
      g[i] += options.l2 * beta.at<double>(i);
      h[i * kD + i] += options.l2;
    }
    h[kN * kD + kN] += 1e-12;  // keeps the bias row solvable
    cv::Mat step;
    if (!cv::solve(hessian, gradient, step, cv::DECOMP_CHOLESKY) &&
        !cv::solve(hessian, gradient, step, cv::DECOMP_SVD)) {
      return absl::InternalError("patch-lr training: singular Newton system");
    }
    // Damped Newton: halve the step until the loss does not increase.
    double t = 1.0, new_loss = loss;
    cv::Mat candidate;
    for (int halvings = 0; halvings < 30; ++halvings, t *= 0.5) {
      candidate = beta - t * step;
      new_loss = loss_of(candidate);
      if (new_loss <= loss) break;
    }
    if (new_loss > loss) break;
    beta = candidate;
    const double improvement = loss - new_loss;
    loss = new_loss;
    if (improvement < options.tolerance) {
      ++iterations;
      break;
    }
  }
  for (int i = 0; i < kN; ++i) model.weights[i] = static_cast<float>(beta.at<double>(i));
  model.bias = static_cast<float>(beta.at<double>(kN));

  std::vector<float> prob(n);
  for (int r = 0; r < n; ++r) prob[r] = model.Probability(samples[r].features);
  auto precision_recall = [&](float threshold) {
    int tp = 0, fp = 0;
    for (int r = 0; r < n; ++r) {
      if (prob[r] >= threshold) (samples[r].text ? tp : fp)++;
    }
    return std::make_pair(tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 1.0,
                          static_cast<double>(tp) / n_text);
  };
  model.threshold = options.threshold;
  if (options.choose_threshold) {
    const double b2 = options.beta * options.beta;
    double best = -1;
    for (int k = 5; k <= 95; ++k) {
      const float th = k / 100.0f;
      const auto [p, r] = precision_recall(th);
      const double f = p + r > 0 ? (1 + b2) * p * r / (b2 * p + r) : 0.0;
      if (f > best) {
        best = f;
        model.threshold = th;
      }
    }
  }
  if (report != nullptr) {
    const auto [p, r] = precision_recall(model.threshold);
    *report = {n, n_text, iterations, loss, p, r};
  }
  RETURN_IF_ERROR(model.Validate());
  return model;
}

}  // namespace signmap::ocr
