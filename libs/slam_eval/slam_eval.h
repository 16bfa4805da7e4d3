// `signmap eval slam` (issue 5 "Evaluation"): regenerates the SLAM-side
// evaluation tables into DIR/report.md from the existing libraries:
//   matching  paper 002 Table 3, G-ORB vs I-ORB share of correct matches on
//             TUM fr1_rpy pairs and simulator pairs (matching_report.h)
//   laser     CARMEN occupancy grids (PNG) with LaserSlam2D / odometry RMSE
//             against the corrected poses (carmen_report.h), and the corridor
//             place-class accuracy against the simulator's truth over the
//             hotel5 / office / loop tours (libs/laser)
//   place     BoW place recognition recall@1 / @5 on hotel5 and office with a
//             vocabulary trained in the run on office frames (libs/bow)
//   vo        the monocular visual front end, paper 002 Table 4 style:
//             simulator drives (ATE, keyframes, map points, losses) and TUM
//             fr1_rpy without odometry, G-ORB vs I-ORB, rotation-aware
//             keyframes off / on (vo_report.h)
//   ate       libs/trajectory_eval's APE / RPE against evo's stored results
//             in data/trajectories_evo (evo_report.h)
// and two TUM-only parts, not in the default list (minutes instead of the
// whole evaluation's ~50 min):
//   matching-tum  part matching on the TUM fr1_rpy pairs only (gap 1; mocap
//                 and SIFT-refined truth), no simulator pairs
//   vo-tum        part vo on TUM fr1_rpy only (tum_starts, tum_extractors)
// Frames: map (REP-103), metres, radians.
#pragma once

#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/laser/corridor_features.h"
#include "libs/slam_eval/carmen_report.h"
#include "libs/slam_eval/evo_report.h"
#include "libs/slam_eval/matching_report.h"
#include "libs/slam_eval/vo_report.h"

namespace signmap::slam_eval {

// The parts of the evaluation, in report order.
inline constexpr const char* kSlamEvalParts[] = {"matching", "laser", "place", "vo", "ate",
                                                  "matching-tum", "vo-tum"};

struct SlamEvalOptions {
  std::string data_dir;  // the shared data folder; TUM / CARMEN parts skipped when absent
  std::string out_dir;   // report.md and the CARMEN grids go here
  std::vector<std::string> parts = {"matching", "laser", "place", "vo", "ate"};
  // Smaller sets: 1 frame gap and 10 + 10 matching pairs, the ACES log only
  // with SLAM over its first 25 %, the hotel5 and office tours, a k = 8,
  // L = 3 vocabulary from 40 frames and fewer queries; vo: see vo_report.h.
  bool quick = false;
  // Parts vo / vo-tum: TUM start frames and extractors (empty: vo_report.h's
  // defaults).
  std::vector<int> tum_starts;
  std::vector<std::string> tum_extractors;
  std::ostream* log = nullptr;  // progress (optional)
  std::string command_line;     // recorded in the report
};

struct PlaceClassResult {
  std::string world;
  int scans = 0;
  int correct = 0;
  // confusion[truth][detected], indexed by laser::PlaceClass.
  std::array<std::array<int, laser::kNumPlaceClasses>, laser::kNumPlaceClasses> confusion{};
  double Accuracy() const { return scans ? static_cast<double>(correct) / scans : 0.0; }
};

struct RecallStats {
  int queries = 0, top1 = 0, top5 = 0;
  double Recall1() const { return queries ? static_cast<double>(top1) / queries : 0.0; }
  double Recall5() const { return queries ? static_cast<double>(top5) / queries : 0.0; }
};

struct PlaceRecognitionResult {
  std::string world;
  double keyframe_spacing_m = 0;
  int keyframes = 0;
  RecallStats nearby, kidnapped;
};

struct PlaceRecognitionOptions {
  int vocabulary_k = 10, vocabulary_L = 4;
  int training_frames = 120;        // evenly along the office tour
  double hotel_spacing_m = 0.5, office_spacing_m = 1.0;
  int kidnapped_queries = 100;
  int nearby_stride = 1;            // a nearby query at every n-th keyframe
};

struct VocabularyInfo {
  int k = 0, L = 0;
  size_t words = 0, descriptors = 0, images = 0;
  double train_s = 0;
};

struct SlamEvalSummary {
  std::string report_path;
  std::string markdown;
  double seconds = 0;  // wall time
  std::optional<MatchingReport> matching;
  std::vector<CarmenLogResult> carmen;
  std::vector<PlaceClassResult> place_class;
  std::vector<PlaceRecognitionResult> place_recognition;
  VocabularyInfo vocabulary;
  std::optional<VoReport> vo;
  std::optional<EvoCheckReport> evo;
  std::vector<std::string> skipped;  // one line per skipped part, with the reason
};

// The shared data folder of the build (SIGNMAP_SHARED_DATA_DIR).
std::string DefaultDataDir();

// INVALID_ARGUMENT for an empty out_dir or an unknown part name.
absl::StatusOr<SlamEvalSummary> RunSlamEvaluation(const SlamEvalOptions& options);

// Parts (building blocks of RunSlamEvaluation).
// Drives `world`'s tour with exact odometry, scan every 0.1 s, and compares the
// corridor tracker's place class with the truth from the world geometry.
absl::StatusOr<PlaceClassResult> EvaluatePlaceClass(const std::string& world);
// Trains the vocabulary on office frames, builds keyframe databases along the
// hotel5 and office tours and scores nearby and kidnapped queries.
absl::StatusOr<std::vector<PlaceRecognitionResult>> EvaluatePlaceRecognition(
    const PlaceRecognitionOptions& options, VocabularyInfo* vocabulary, std::ostream* log);

}  // namespace signmap::slam_eval
