// Door-area frames for the OCR evaluation (issue 3 "Evaluation"; paper 000
// §4.2: "five images in each [doorway] area are collected from different
// perspectives and positions, but all of them are roughly facing the door").
//
// For every door with a plate in the chosen worlds (hotel5: 30 doors with
// room numbers; office: 28 doors with number + name plates) the generator
// places the camera at `views_per_door` viewpoints in front of the plate:
//
//   standoff      s ~ U[min_standoff_m, max_standoff_m], the horizontal
//                 distance camera -> plate centre;
//   view angle    a ~ U[-max_view_angle_deg, +max_view_angle_deg] between the
//                 plate normal and the horizontal ray plate -> camera, which
//                 gives the lateral offset (distance from the wall,
//                 s·cos a) and the longitudinal offset along the wall
//                 (s·sin a);
//   heading       the robot drives along the wall in either direction
//                 (chosen at random), the camera is panned toward the plate
//                 centre plus a pan jitter ~ U[±pan_jitter_deg] and tilted
//                 toward it plus U[±tilt_jitter_deg].
//
// A sampled viewpoint is accepted when the camera stays `wall_clearance_m`
// away from the opposite wall, both the camera and the robot base are in
// free space, and the rendered ground truth of the target plate has
// visible_fraction >= min_visible_fraction with all four corners at least
// min_corner_margin_px inside the image; otherwise it is re-drawn (up to
// max_attempts; Create fails with INTERNAL naming the door if none fits).
//
// Frame order: round v = 0 .. views_per_door-1 outer, then the k-th plated
// door of each world in turn (hotel5 door 0, office door 0, hotel5 door 1,
// ...), so a truncated set (max_frames) still mixes the worlds and covers
// every door before any door is seen twice. Difficulty of
// frame (door k of its world, round v) = difficulties[(k + v) % n], so every
// door is seen at every level when views_per_door >= n. Everything is
// deterministic for a seed: the viewpoints come from a generator seeded by
// (seed, world, door id, round), the image noise from CameraOptions::seed =
// seed and the frame index.
//
// Ground truth per frame: every plate and sign the renderer reports, with
// its true lines, plate corners, and per-line quads derived from the plate
// layout (PlateLineLayout below) — not from any detector.
//
// Thread safety: a DoorFrameGenerator is immutable after Create; Render() is
// const and may be called from several threads.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"
#include "libs/sim/camera.h"
#include "libs/sim/world.h"

namespace signmap::eval {

using Quad = std::array<cv::Point2f, 4>;  // TL, TR, BR, BL [px], as ocr::TextRegion

// "easy", "medium", "hard", "clean".
const char* DifficultyName(sim::Difficulty d);

// Where each text line sits on a plate, in plate coordinates: u right, v
// down, both in [0, 1] over the plate's outer rectangle (border included).
// One box per non-empty line, top to bottom, around the line's ink.
struct LineBox {
  double u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  double aspect = 1.0;  // plate height / width, to pad u and v alike
};

// Draws the plate exactly as the renderer does (sim::MakeTextTexture at the
// renderer's texture resolution) and finds each line's ink box by row
// projection inside the border. Errors: FAILED_PRECONDITION when the
// number of ink bands differs from the number of lines (touching lines);
// the texture's errors (font missing) otherwise.
absl::StatusOr<std::vector<LineBox>> PlateLineLayout(const std::vector<std::string>& lines,
                                                     const sim::TextStyle& style, double width_m,
                                                     double height_m);

// Maps a plate-coordinate box to image pixels through the homography of
// the unit square onto the plate's corners (TL, TR, BR, BL), growing it by
// `pad_ratio` x its height on every side (in plate coordinates).
Quad LineQuadInImage(const std::vector<cv::Point2f>& plate_corners_px, const LineBox& box,
                     double pad_ratio);

// One plate or sign in a frame.
struct TextTruth {
  sim::VisibleText::Source source = sim::VisibleText::Source::kPlate;
  int index = -1;                  // World::doors or World::signs index
  std::string id;                  // door id ("d512") or sign id
  std::vector<std::string> lines;  // true text, non-empty lines, top to bottom
  Quad plate_quad{};               // the plate's / sign's outer corners [px]
  std::vector<Quad> line_quads;    // one per line (empty when the layout failed)
  double distance_m = 0.0;
  double visible_fraction = 0.0;
  // Counted in detection precision/recall (visible_fraction >= 0.5, all
  // corners inside the image and line height >= 6 px); the others are
  // "don't care": a detection on them is neither right nor wrong.
  bool care = false;
};

struct DoorFrameOptions {
  std::vector<std::string> worlds = {"hotel5", "office"};
  std::vector<sim::Difficulty> difficulties = {sim::Difficulty::kEasy, sim::Difficulty::kMedium,
                                               sim::Difficulty::kHard};
  int views_per_door = 6;  // >= 1
  int max_frames = 0;      // >= 0; 0 = all (worlds' plated doors x views_per_door)
  uint64_t seed = 1;
  double min_standoff_m = 0.8;  // (0, max_standoff_m]
  double max_standoff_m = 1.6;
  double max_view_angle_deg = 35.0;  // [0, 80)
  double pan_jitter_deg = 10.0;      // >= 0
  double tilt_jitter_deg = 3.0;      // >= 0
  double wall_clearance_m = 0.3;     // camera to the opposite wall, >= 0
  double min_visible_fraction = 0.9;  // [0, 1]
  double min_corner_margin_px = 4.0;
  int max_attempts = 60;  // >= 1
  // Padding of the derived line quads, as a fraction of the line height.
  double line_pad_ratio = 0.12;
  sim::CameraMount mount;  // x, y, height; pan and tilt are set per frame

  absl::Status Validate() const;
};

// Where a frame was taken (known before rendering).
struct DoorFrameSpec {
  int frame_index = 0;
  std::string world;
  int world_index = 0;  // into DoorFrameOptions::worlds
  std::string door_id;
  int door_index = -1;  // World::doors index of the target
  int view = 0;         // round
  sim::Difficulty difficulty = sim::Difficulty::kEasy;
  Pose2D T_map_base;
  sim::CameraMount mount;       // with pan and tilt
  double standoff_m = 0.0;      // horizontal camera-plate distance
  double view_angle_deg = 0.0;  // signed, from the plate normal
  int attempts = 1;             // draws until accepted
};

struct DoorFrame {
  DoorFrameSpec spec;
  cv::Mat bgr;                   // CV_8UC3 640x480 (CameraIntrinsics defaults)
  std::vector<TextTruth> texts;  // every plate and sign in view
  int target = -1;               // index into texts of spec.door_id's plate
  const TextTruth& Target() const { return texts[target]; }
};

class DoorFrameGenerator {
 public:
  // Loads the worlds, builds one renderer per (world, difficulty) and draws
  // and checks every viewpoint (renders each once: ~15 ms per frame).
  // Errors: INVALID_ARGUMENT for bad options; NOT_FOUND for an unknown world
  // or missing font; INTERNAL when no acceptable viewpoint is found.
  static absl::StatusOr<std::unique_ptr<DoorFrameGenerator>> Create(
      const DoorFrameOptions& options);

  int size() const { return static_cast<int>(specs_.size()); }
  const DoorFrameSpec& spec(int i) const { return specs_.at(i); }
  const std::vector<DoorFrameSpec>& specs() const { return specs_; }
  const sim::World& world(int world_index) const { return worlds_.at(world_index); }
  const DoorFrameOptions& options() const { return options_; }

  // Renders frame i with its ground truth. Same bytes for the same options.
  // Errors: OUT_OF_RANGE for a bad index; INTERNAL if the target plate is
  // not in view (cannot happen for an accepted spec).
  absl::StatusOr<DoorFrame> Render(int i) const;

 private:
  DoorFrameGenerator() = default;
  absl::StatusOr<DoorFrame> RenderSpec(const DoorFrameSpec& spec) const;

  DoorFrameOptions options_;
  std::vector<sim::World> worlds_;
  // renderers_[world_index][difficulty index]
  std::vector<std::vector<std::unique_ptr<sim::CameraRenderer>>> renderers_;
  // Line layout per (world, source, index); empty vector = layout failed.
  std::vector<std::map<std::pair<int, int>, std::vector<LineBox>>> layouts_;
  std::vector<DoorFrameSpec> specs_;
};

// Writes frames as a signmap-train-textdet list file
// (tools/train_textdet/textdet_dataset.h: "<image> x1 y1 ... x4 y4 ..."):
// `dir`/frame_NNNN.png and `dir`/list.txt with the derived line quads of
// every text that has them (signs included: they are text, and leaving them
// out would teach the classifier that text is background).
// Errors: INTERNAL when a file cannot be written; Render's errors.
absl::Status WriteTextdetList(const DoorFrameGenerator& generator, const std::string& dir,
                              int* frames_written = nullptr);

}  // namespace signmap::eval
