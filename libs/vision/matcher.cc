#include "libs/vision/matcher.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <opencv2/features2d.hpp>

#include "absl/strings/str_cat.h"

namespace signmap::vision {
namespace {

absl::Status CheckDescriptors(const cv::Mat& d, const char* which) {
  if (d.empty()) return absl::OkStatus();
  if (d.type() != CV_8UC1 || d.cols != 32)
    return absl::InvalidArgumentError(absl::StrCat("descriptors ", which,
                                                   ": expected CV_8UC1 with 32 columns, got type ",
                                                   d.type(), " with ", d.cols, " columns"));
  return absl::OkStatus();
}

double Distance(const cv::Point2f& a, const cv::Point2f& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

// Indices of the k points of `pts` nearest to pts[i] (i itself excluded),
// sorted by increasing distance. `scratch` is reused between calls.
void KNearest(const std::vector<cv::Point2f>& pts, int i, int k,
              std::vector<std::pair<float, int>>* scratch, std::vector<int>* out) {
  scratch->clear();
  const cv::Point2f c = pts[i];
  for (int j = 0; j < static_cast<int>(pts.size()); ++j) {
    if (j == i) continue;
    const float dx = pts[j].x - c.x, dy = pts[j].y - c.y;
    scratch->emplace_back(dx * dx + dy * dy, j);
  }
  const int n = std::min<int>(k, static_cast<int>(scratch->size()));
  std::partial_sort(scratch->begin(), scratch->begin() + n, scratch->end());
  out->clear();
  for (int m = 0; m < n; ++m) out->push_back((*scratch)[m].second);
}

class MatcherImpl final : public FeatureMatcher {
 public:
  explicit MatcherImpl(const MatcherOptions& options) : options_(options) {}

  absl::StatusOr<std::vector<cv::DMatch>> Match(const OrbFeatures& a, const OrbFeatures& b,
                                                ConstraintReport* report) const override {
    if (a.descriptors.rows != static_cast<int>(a.keypoints.size()) ||
        b.descriptors.rows != static_cast<int>(b.keypoints.size()))
      return absl::InvalidArgumentError("Match: descriptor rows differ from the keypoint count");
    absl::StatusOr<std::vector<cv::DMatch>> rough =
        BruteForceMatch(a.descriptors, b.descriptors, options_.rough);
    if (!rough.ok() || !options_.use_iorb_constraints) {
      if (rough.ok() && report != nullptr) {
        const int n = static_cast<int>(rough->size());
        *report = {n, n, n};
      }
      return rough;
    }
    return ApplyIOrbConstraints(a.keypoints, b.keypoints, *rough, options_.constraints, report);
  }

  std::string Name() const override { return options_.use_iorb_constraints ? "I-ORB" : "G-ORB"; }
  const MatcherOptions& options() const override { return options_; }

 private:
  const MatcherOptions options_;
};

}  // namespace

absl::Status BruteForceOptions::Validate() const {
  if (!(ratio == 0.0 || (ratio > 0.0 && ratio <= 1.0)))
    return absl::InvalidArgumentError("BruteForceOptions.ratio: not 0 or in (0, 1]");
  if (max_distance < 0 || max_distance > 256)
    return absl::InvalidArgumentError("BruteForceOptions.max_distance: not in [0, 256]");
  return absl::OkStatus();
}

absl::Status IOrbConstraintOptions::Validate() const {
  if (k < 3 || k > 200) return absl::InvalidArgumentError("IOrbConstraintOptions.k: not in [3, 200]");
  return absl::OkStatus();
}

absl::Status MatcherOptions::Validate() const {
  if (absl::Status s = rough.Validate(); !s.ok()) return s;
  return constraints.Validate();
}

absl::StatusOr<std::vector<cv::DMatch>> BruteForceMatch(const cv::Mat& descriptors_a,
                                                        const cv::Mat& descriptors_b,
                                                        const BruteForceOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckDescriptors(descriptors_a, "a"); !s.ok()) return s;
  if (absl::Status s = CheckDescriptors(descriptors_b, "b"); !s.ok()) return s;
  std::vector<cv::DMatch> out;
  if (descriptors_a.empty() || descriptors_b.empty()) return out;
  // One pass over all (i, j) gives A → B's two nearest and B → A's nearest.
  // (cv::BFMatcher's knnMatch + match cost ~18 ms CPU for 1000 × 1000: one
  // normHamming call per pair and direction.)
  const int na = descriptors_a.rows, nb = descriptors_b.rows;
  constexpr int kNone = 1 << 20;
  std::vector<int> best_b(nb, kNone), best_b_idx(nb, -1);
  std::vector<uint64_t> wb(static_cast<size_t>(nb) * 4);
  for (int j = 0; j < nb; ++j) std::memcpy(&wb[4 * j], descriptors_b.ptr(j), 32);
  for (int i = 0; i < na; ++i) {
    uint64_t a[4];
    std::memcpy(a, descriptors_a.ptr(i), 32);
    int d1 = kNone, d2 = kNone, j1 = -1;
    const uint64_t* b = wb.data();
    for (int j = 0; j < nb; ++j, b += 4) {
      const int d = __builtin_popcountll(a[0] ^ b[0]) + __builtin_popcountll(a[1] ^ b[1]) +
                    __builtin_popcountll(a[2] ^ b[2]) + __builtin_popcountll(a[3] ^ b[3]);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        j1 = j;
      } else if (d < d2) {
        d2 = d;
      }
      if (d < best_b[j]) {  // ties keep the lowest i, as cv::BFMatcher
        best_b[j] = d;
        best_b_idx[j] = i;
      }
    }
    if (j1 < 0 || d1 > options.max_distance) continue;
    if (options.ratio > 0.0 && d2 != kNone && !(d1 < options.ratio * d2)) continue;
    out.emplace_back(i, j1, static_cast<float>(d1));
  }
  // The cross check needs B → A over all of A: applied after the pass.
  if (options.cross_check) {
    out.erase(std::remove_if(out.begin(), out.end(),
                             [&](const cv::DMatch& m) { return best_b_idx[m.trainIdx] != m.queryIdx; }),
              out.end());
  }
  std::sort(out.begin(), out.end(),
            [](const cv::DMatch& x, const cv::DMatch& y) { return x.queryIdx < y.queryIdx; });
  return out;
}

// Paper 002 eq 3:
//   W(i)    = Σ_{j=1}^{T} r(i, j) / (1 + D(i, j)),
//   D(i, j) = [d(P_i, P_j) + d(Q_i, Q_j)] / 2,
//   r(i, j) = exp(−|d(P_i, P_j) − d(Q_i, Q_j)| / D(i, j)),
// with d the Euclidean distance within one image and T the number of rough
// matches. The term j = i (D = 0, r = exp(−0/0)) carries no information and is
// skipped; for j ≠ i with D = 0 (both keypoints of j coincide with those of
// i, e.g. one corner detected on two pyramid levels) r is taken as its limit
// 1 (the distances agree exactly).
std::vector<double> GeometricCharacteristicScores(const std::vector<cv::Point2f>& p,
                                                  const std::vector<cv::Point2f>& q) {
  const int t = static_cast<int>(std::min(p.size(), q.size()));
  std::vector<double> w(t, 0.0);
  // Symmetric in (i, j): each pair is computed once.
  for (int i = 0; i < t; ++i) {
    for (int j = i + 1; j < t; ++j) {
      const double dp = Distance(p[i], p[j]), dq = Distance(q[i], q[j]);
      const double d = 0.5 * (dp + dq);
      const double r = d > 0.0 ? std::exp(-std::abs(dp - dq) / d) : 1.0;
      const double term = r / (1.0 + d);
      w[i] += term;
      w[j] += term;
    }
  }
  return w;
}

// Eq 3's screening: "(1) calculate all values of W(i); (2) calculate the
// standard deviation Std(W) of all W(i); (3) if W(i) > Std(W), it can be
// considered to be a correct matching point; otherwise, it is discarded".
std::vector<bool> GeometricCharacteristicConstraint(const std::vector<cv::Point2f>& p,
                                                    const std::vector<cv::Point2f>& q) {
  const std::vector<double> w = GeometricCharacteristicScores(p, q);
  std::vector<bool> keep(w.size(), true);
  if (w.size() < 3) return keep;
  const double mean = std::accumulate(w.begin(), w.end(), 0.0) / w.size();
  double var = 0.0;
  for (double x : w) var += (x - mean) * (x - mean);
  const double stddev = std::sqrt(var / w.size());
  for (size_t i = 0; i < w.size(); ++i) keep[i] = w[i] > stddev;
  return keep;
}

// Paper 002 eqs 4–5: for the match <P'_i, Q'_i>, the k points nearest to P'_i
// in P' and the k nearest to Q'_i in Q' are found; "the two points in the set
// that are closest and farthest from the current feature point are removed,
// and the k − 2 points in the middle are kept":
//   p = {p_1, …, p_{k−2}},  q = {q_1, …, q_{k−2}}                  (4)
//   M<P'_i, Q'_i> = 1 if s > (k − 2)/2, 0 otherwise                  (5)
// where s is "the number of matching corresponding feature points in p and
// q": the matches j whose A end is in p and whose B end is in q. The current
// point itself is not one of its k neighbours (it would always be the closest
// and be removed at once, leaving k − 3 — we read the paper as k others).
//
// On k (not given by the paper): s counts neighbours that are inliers AND
// stay among the k nearest in the other view, so with k = 20 more than 9 of
// the 18 middle neighbours must agree. Small k keeps the neighbourhood local
// (an affine map is only a local model of a 3D scene with depth edges);
// large k averages more neighbours but crosses depth discontinuities.
// `signmap-eval-matching --k K` compares values.
std::vector<bool> AffineInvariantConstraint(const std::vector<cv::Point2f>& p,
                                            const std::vector<cv::Point2f>& q, int k) {
  const int t = static_cast<int>(std::min(p.size(), q.size()));
  std::vector<bool> keep(t, true);
  if (t < 4) return keep;
  k = std::min(k, t - 1);
  const int half = k - 2;  // size of p and q
  std::vector<std::pair<float, int>> scratch;
  scratch.reserve(t);
  std::vector<int> nn_p, nn_q;
  std::vector<int> mark(t, -1);  // mark[j] == i: match j's A end is in p of match i
  for (int i = 0; i < t; ++i) {
    KNearest(p, i, k, &scratch, &nn_p);
    KNearest(q, i, k, &scratch, &nn_q);
    // Drop the closest and the farthest of the k (eq 4).
    for (int m = 1; m + 1 < static_cast<int>(nn_p.size()); ++m) mark[nn_p[m]] = i;
    int s = 0;
    for (int m = 1; m + 1 < static_cast<int>(nn_q.size()); ++m) s += mark[nn_q[m]] == i;
    keep[i] = 2 * s > half;  // s > (k − 2) / 2, exactly, for odd k too
  }
  return keep;
}

absl::StatusOr<std::vector<cv::DMatch>> ApplyIOrbConstraints(
    const std::vector<cv::KeyPoint>& keypoints_a, const std::vector<cv::KeyPoint>& keypoints_b,
    const std::vector<cv::DMatch>& matches, const IOrbConstraintOptions& options,
    ConstraintReport* report) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  for (const cv::DMatch& m : matches) {
    if (m.queryIdx < 0 || m.queryIdx >= static_cast<int>(keypoints_a.size()) || m.trainIdx < 0 ||
        m.trainIdx >= static_cast<int>(keypoints_b.size()))
      return absl::InvalidArgumentError(absl::StrCat("ApplyIOrbConstraints: match (", m.queryIdx,
                                                     ", ", m.trainIdx, ") out of range"));
  }
  ConstraintReport r;
  r.rough = static_cast<int>(matches.size());
  std::vector<cv::DMatch> current = matches;
  auto positions = [&](std::vector<cv::Point2f>* p, std::vector<cv::Point2f>* q) {
    p->clear();
    q->clear();
    for (const cv::DMatch& m : current) {
      p->push_back(keypoints_a[m.queryIdx].pt);
      q->push_back(keypoints_b[m.trainIdx].pt);
    }
  };
  auto filter = [&](const std::vector<bool>& keep) {
    std::vector<cv::DMatch> kept;
    for (size_t i = 0; i < current.size(); ++i)
      if (keep[i]) kept.push_back(current[i]);
    current.swap(kept);
  };
  std::vector<cv::Point2f> p, q;
  if (options.geometric_constraint) {
    positions(&p, &q);
    filter(GeometricCharacteristicConstraint(p, q));
  }
  r.after_geometric = static_cast<int>(current.size());
  if (options.affine_constraint) {
    // P', Q': the survivors of eq 3 (the neighbourhoods are searched among
    // them only, as the paper redefines the sets after the first screening).
    positions(&p, &q);
    filter(AffineInvariantConstraint(p, q, options.k));
  }
  r.after_affine = static_cast<int>(current.size());
  if (report != nullptr) *report = r;
  return current;
}

absl::StatusOr<std::unique_ptr<FeatureMatcher>> CreateFeatureMatcher(
    const MatcherOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<FeatureMatcher>(new MatcherImpl(options));
}

MatcherOptions GOrbMatcherOptions() { return MatcherOptions{}; }

MatcherOptions IOrbMatcherOptions() {
  MatcherOptions o;
  o.use_iorb_constraints = true;
  return o;
}

}  // namespace signmap::vision
