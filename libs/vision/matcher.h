// ORB descriptor matching in the two variants compared by paper 002 (§2.1):
//
//   G-ORB  brute-force Hamming matching ("violent matching"): the nearest
//          descriptor of B for each descriptor of A, kept when it is also
//          A's nearest for that descriptor of B (cross check) and, optionally,
//          when it passes Lowe's ratio test and a distance ceiling.
//   I-ORB  the same rough matches, then paper 002's double constraint:
//          (1) the geometric-characteristic constraint (eq 3), then
//          (2) the affine-invariant k-nearest-neighbour constraint (eqs 4–5).
//
// Matches are cv::DMatch with queryIdx into image A's keypoints, trainIdx
// into image B's and distance = Hamming distance [bits, 0..256]. Keypoint
// positions are level-0 pixels (orb_extractor.h); the constraints use them as
// they are (no undistortion — the constraints are about local image geometry).
//
// Everything here is a pure function of its inputs; matchers are immutable
// and thread-safe.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/vision/orb_extractor.h"

namespace signmap::vision {

// Brute-force Hamming matching of A's descriptors against B's.
struct BruteForceOptions {
  // Keep a match only if it is mutual: A_i's nearest is B_j and B_j's nearest
  // is A_i (cv::BFMatcher crossCheck). Makes the matches one-to-one.
  bool cross_check = true;
  // Lowe's ratio test: keep when best < ratio · second best (A → B). 0 turns it
  // off (default: the paper's G-ORB is plain brute force; 0.8 is Lowe's value).
  double ratio = 0.0;
  // Drop matches whose Hamming distance exceeds this [bits]; 256 = no ceiling
  // (ORB-SLAM uses 100 for tracking and 50 for initialization).
  int max_distance = 256;

  // INVALID_ARGUMENT for ratio outside {0} ∪ (0, 1] or max_distance outside
  // [0, 256].
  absl::Status Validate() const;
};

// Matches two CV_8UC1 descriptor matrices with 32 columns (either may have no
// rows). Result sorted by queryIdx. INVALID_ARGUMENT for other shapes/types or
// bad options.
absl::StatusOr<std::vector<cv::DMatch>> BruteForceMatch(const cv::Mat& descriptors_a,
                                                        const cv::Mat& descriptors_b,
                                                        const BruteForceOptions& options);

// Paper 002's double constraint on rough matches.
struct IOrbConstraintOptions {
  // Eq 3: keep match i iff W(i) > Std(W).
  bool geometric_constraint = true;
  // Eqs 4–5: keep match i iff s > (k − 2) / 2.
  bool affine_constraint = true;
  // k of eq 4: neighbours taken around P'_i and Q'_i before the closest and
  // the farthest are dropped. The paper does not give k. On the synthetic
  // affine pair with 30 % injected outliers (matcher_test.cc) k = 10 keeps
  // precision 0.995 but recall 0.54, k = 20: 0.992 / 0.92, k = 30: 0.985 /
  // 0.99 — eq 5 needs > half of the k − 2 neighbours to agree, and wrong
  // matches crowd both neighbourhoods, so small k rejects many correct
  // matches. 20 it is (see matcher.cc). Must be ≥ 3.
  int k = 20;

  absl::Status Validate() const;  // INVALID_ARGUMENT when k < 3 or k > 200
};

// What the double constraint did.
struct ConstraintReport {
  int rough = 0;            // matches in
  int after_geometric = 0;  // kept by eq 3 (= rough when it is disabled)
  int after_affine = 0;     // kept by eqs 4–5 (= after_geometric when disabled)
};

// W(i) of eq 3 for every match i, where P_i and Q_i are the keypoint
// positions of match i in A and B ([px]; p and q have equal length T).
std::vector<double> GeometricCharacteristicScores(const std::vector<cv::Point2f>& p,
                                                  const std::vector<cv::Point2f>& q);

// Eq 3's decision: keep[i] = W(i) > Std(W) (population standard deviation of
// all W). Fewer than 3 matches: all kept (Std is meaningless).
std::vector<bool> GeometricCharacteristicConstraint(const std::vector<cv::Point2f>& p,
                                                    const std::vector<cv::Point2f>& q);

// Eqs 4–5's decision: keep[i] = M<P'_i, Q'_i> = [s > (k − 2) / 2]. When fewer
// than k + 1 matches are given, k = size − 1 is used; below 4 matches all are
// kept (no neighbourhood to judge by).
std::vector<bool> AffineInvariantConstraint(const std::vector<cv::Point2f>& p,
                                            const std::vector<cv::Point2f>& q, int k);

// Applies eq 3 and then eqs 4–5 (each if enabled) to `matches` between
// keypoints_a and keypoints_b; returns the kept matches in input order.
// Indices out of range → INVALID_ARGUMENT. `report` may be null.
absl::StatusOr<std::vector<cv::DMatch>> ApplyIOrbConstraints(
    const std::vector<cv::KeyPoint>& keypoints_a, const std::vector<cv::KeyPoint>& keypoints_b,
    const std::vector<cv::DMatch>& matches, const IOrbConstraintOptions& options,
    ConstraintReport* report = nullptr);

struct MatcherOptions {
  BruteForceOptions rough;
  // False: G-ORB (the rough matches are the result). True: I-ORB.
  bool use_iorb_constraints = false;
  IOrbConstraintOptions constraints;

  absl::Status Validate() const;
};

// Matches the features of two images.
class FeatureMatcher {
 public:
  virtual ~FeatureMatcher() = default;
  // Matches from a to b (queryIdx into a.keypoints, trainIdx into
  // b.keypoints). INVALID_ARGUMENT for malformed descriptors. `report` (may be
  // null) receives the per-stage counts.
  virtual absl::StatusOr<std::vector<cv::DMatch>> Match(
      const OrbFeatures& a, const OrbFeatures& b, ConstraintReport* report = nullptr) const = 0;
  virtual std::string Name() const = 0;  // "G-ORB" or "I-ORB"
  virtual const MatcherOptions& options() const = 0;
};

// INVALID_ARGUMENT from options.Validate().
absl::StatusOr<std::unique_ptr<FeatureMatcher>> CreateFeatureMatcher(
    const MatcherOptions& options);

// G-ORB: brute force + cross check, no ratio test, no ceiling.
// I-ORB: the same rough matching + eq 3 + eqs 4–5 with k = 20.
MatcherOptions GOrbMatcherOptions();
MatcherOptions IOrbMatcherOptions();

}  // namespace signmap::vision
