#include "libs/eval/eval_metrics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <tuple>

namespace signmap::eval {
namespace {

std::vector<cv::Point2f> Hull(const EvalQuad& q) {
  std::vector<cv::Point2f> pts(q.begin(), q.end()), hull;
  for (const cv::Point2f& p : pts) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return {};
  }
  cv::convexHull(pts, hull, /*clockwise=*/false);
  return hull;
}

double Intersection(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  std::vector<cv::Point2f> inter;
  const float area = cv::intersectConvexConvex(a, b, inter, true);
  return area > 0 ? area : 0.0;
}

}  // namespace

double QuadArea(const EvalQuad& q) {
  const std::vector<cv::Point2f> h = Hull(q);
  return h.size() >= 3 ? std::fabs(cv::contourArea(h)) : 0.0;
}

double QuadIoU(const EvalQuad& a, const EvalQuad& b) {
  const std::vector<cv::Point2f> ha = Hull(a), hb = Hull(b);
  if (ha.size() < 3 || hb.size() < 3) return 0.0;
  const double i = Intersection(ha, hb);
  const double u = std::fabs(cv::contourArea(ha)) + std::fabs(cv::contourArea(hb)) - i;
  return u > 0 ? std::clamp(i / u, 0.0, 1.0) : 0.0;
}

double QuadCoverage(const EvalQuad& a, const EvalQuad& b) {
  const std::vector<cv::Point2f> ha = Hull(a), hb = Hull(b);
  if (ha.size() < 3 || hb.size() < 3) return 0.0;
  const double area = std::fabs(cv::contourArea(ha));
  return area > 0 ? std::clamp(Intersection(ha, hb) / area, 0.0, 1.0) : 0.0;
}

MatchResult MatchDetections(const std::vector<EvalQuad>& detections,
                            const std::vector<EvalQuad>& truth,
                            const std::vector<EvalQuad>& dont_care, double iou_threshold) {
  MatchResult m;
  m.detection_to_truth.assign(detections.size(), MatchResult::kFalsePositive);
  m.truth_to_detection.assign(truth.size(), -1);
  std::vector<std::tuple<double, int, int>> pairs;  // iou, detection, truth
  for (size_t d = 0; d < detections.size(); ++d) {
    for (size_t t = 0; t < truth.size(); ++t) {
      const double iou = QuadIoU(detections[d], truth[t]);
      if (iou >= iou_threshold && iou > 0) pairs.emplace_back(iou, int(d), int(t));
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
    return std::make_pair(std::get<1>(a), std::get<2>(a)) <
           std::make_pair(std::get<1>(b), std::get<2>(b));
  });
  for (const auto& [iou, d, t] : pairs) {
    if (m.detection_to_truth[d] >= 0 || m.truth_to_detection[t] >= 0) continue;
    m.detection_to_truth[d] = t;
    m.truth_to_detection[t] = d;
    ++m.true_positives;
  }
  for (size_t d = 0; d < detections.size(); ++d) {
    if (m.detection_to_truth[d] >= 0) continue;
    bool ignore = false;
    for (const EvalQuad& dc : dont_care) ignore |= QuadCoverage(detections[d], dc) >= 0.5;
    if (ignore) {
      m.detection_to_truth[d] = MatchResult::kIgnored;
      ++m.ignored;
    } else {
      ++m.false_positives;
    }
  }
  m.false_negatives = static_cast<int>(truth.size()) - m.true_positives;
  return m;
}

void DetectionTally::Add(const MatchResult& m, double frame_ms) {
  ++frames;
  boxes += static_cast<long long>(m.detection_to_truth.size());
  true_positives += m.true_positives;
  false_positives += m.false_positives;
  ignored += m.ignored;
  truth += static_cast<long long>(m.truth_to_detection.size());
  ms.push_back(frame_ms);
}

double DetectionTally::Precision() const {
  const long long counted = true_positives + false_positives;
  return counted > 0 ? double(true_positives) / counted : 0.0;
}

double DetectionTally::Recall() const { return truth > 0 ? double(true_positives) / truth : 0.0; }

double DetectionTally::F1() const {
  const double p = Precision(), r = Recall();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * v.size());
  const size_t i = rank < 1 ? 0 : static_cast<size_t>(rank) - 1;
  return v[std::min(i, v.size() - 1)];
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

std::string DigitsOf(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c >= '0' && c <= '9') out.push_back(c);
  }
  return out;
}

std::string CollapseWhitespace(const std::string& s) {
  std::string out;
  bool gap = false;
  for (unsigned char c : s) {
    if (std::isspace(c)) {
      gap = !out.empty();
      continue;
    }
    if (gap) out.push_back(' ');
    gap = false;
    out.push_back(static_cast<char>(c));
  }
  return out;
}

}  // namespace signmap::eval
