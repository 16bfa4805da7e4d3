// Corridor features from one 2D laser scan: paper 000 §3.1 (eqs 1–7), made
// robust enough for real corridors with doors, junctions and a tilted robot.
//
// Frames. Everything is in the sensor (laser) frame of the scan, REP-103
// (x forward, y left), or in the *corridor frame*: origin at the sensor, x′
// along the corridor axis (the direction of the two parallel walls, taken
// within ±90° of the sensor's x axis, so x′ ≈ "ahead"), y′ to the left. A
// robot whose laser is not at base_link must add the mount offset itself.
//
// What is measured (all in metres unless stated):
//   wall_left_m / wall_right_m  perpendicular distance from the sensor to the
//       fitted left / right wall *lines* (door recesses excluded): the walls
//       are the two parallel lines carrying the most wall length within
//       ±wall_window_m along the axis (weighted y′ histogram, then a joint
//       least-squares fit of the common direction and the two offsets).
//   d_left_m / d_right_m  paper's d_L / d_R: the median |y′| of the returns on
//       that side within ±perpendicular_halfwidth_m of x′ = 0, i.e. what the
//       beams perpendicular to the corridor see. At a door d_L = wall_left +
//       d_door, so d_L + d_R = w + 2·d_door beside a pair of doors (eq 2) and
//       w + d_door beside a single one. +inf when nothing returns there.
//   width_m = wall_left + wall_right (eq 1, w).
//   lateral_offset_m = (wall_right − wall_left) / 2: the sensor's position
//       relative to the midline, POSITIVE TO THE LEFT (REP-103 y). Zero on the
//       midline (eq 3, d_L = d_R). Note: this is −(d_L − d_R)/2.
//   heading_rad  the sensor's yaw relative to the corridor axis (−axis_rad).
//   invalid regions  maximal runs of beams without a return (no return or
//       error, REP-117 +inf/NaN and legacy codes), with their angular width
//       n·increment compared with eq 5: θ_min = asin(w / 2D_max), θ_max =
//       asin(w / D_max). (Geometrically a region along the axis is exactly
//       asin(d_L/D) + asin(d_R/D) wide, which lies in [2·θ_min, θ_max]; the
//       paper's θ_min is a looser lower bound. We test eq 6 with a tolerance
//       of region_tolerance_beams increments for the beam discretisation.)
//   side openings  gaps in a wall line: runs of beams that pass through the
//       wall line (returns deeper than the wall, or no return where the wall
//       would have been within range), with their extent along the corridor
//       from the beams' wall-line crossings. A door = a gap door_min..max wide
//       whose back is about d_door deep (a closed door) or open; a junction =
//       a gap at least junction_min_width_m wide that is deeper than a door.
//   end_ahead_m / end_behind_m  distance along the axis to a wall across the
//       corridor (returns strictly between the two wall lines), +inf if none.
//
// Place class, in this priority: open area (no two parallel walls within
// [min, max]_corridor_width_m) > junction (a junction gap beside the sensor)
// > door area (a door gap beside the sensor) > corridor end (an end wall
// within corridor_end_distance_m) > corridor middle. `paper_place` is the
// paper's rule alone: two opposite invalid regions along the axis satisfying
// eq 6 → middle, exactly one → end, none → unknown.
//
// Thread-safe (pure functions).
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"

namespace signmap::laser {

enum class PlaceClass {
  kUnknown = 0,
  kCorridorMiddle,  // between two parallel walls, nothing special beside
  kDoorArea,        // beside a door recess (paper 000 eq 2)
  kCorridorEnd,     // a wall across the corridor is near (paper: one invalid region)
  kJunction,        // beside a side opening much wider than a door (T, L, X)
  kOpenArea,        // no two parallel walls: hall, room, outside
};
// "unknown", "corridor_middle", "door_area", "corridor_end", "junction", "open_area".
const char* PlaceClassName(PlaceClass c);
constexpr int kNumPlaceClasses = 6;

enum class Side { kLeft, kRight };  // relative to the sensor's x axis
const char* SideName(Side s);       // "left", "right"

struct CorridorFeatureOptions {
  // d_door of eq 2: how deep door recesses are behind the wall line. 0.15 m is
  // hotel5's (and a typical door frame + recessed leaf); set it per building.
  double expected_door_depth_m = 0.15;
  // A gap whose back is d_door ± this deep is a closed door.
  double door_depth_tolerance_m = 0.07;
  // Returns within ± this of a wall line are on the wall (≈ 5σ of a 1 cm sensor).
  double wall_tolerance_m = 0.05;
  // Door openings are 0.7–1.2 m in most buildings.
  double door_min_width_m = 0.5;
  double door_max_width_m = 1.3;
  // A gap deeper than a door and at least this wide is a side corridor / hall
  // entrance ("much wider than a door").
  double junction_min_width_m = 1.3;
  // A junction / door is "beside" the sensor when its extent along the axis,
  // grown by this margin, contains x′ = 0.
  double junction_margin_m = 0.0;
  double door_margin_m = 0.0;
  // Two parallel walls closer / farther than this are not a corridor.
  double min_corridor_width_m = 0.6;
  double max_corridor_width_m = 4.0;
  // Each wall line needs at least this much wall length within the window.
  double min_wall_support_m = 1.0;
  // Walls are fitted to returns with |x′| <= this (a corridor is only locally
  // straight; the window also keeps far, sparse returns out).
  double wall_window_m = 5.0;
  // d_L / d_R: returns within |x′| <= this (less than half a door).
  double perpendicular_halfwidth_m = 0.10;
  // An end wall nearer than this makes the place a corridor end.
  double corridor_end_distance_m = 2.5;
  // D_max of eq 5; 0 = the scan's range_max_m.
  double d_max_m = 0.0;
  // Eq 6 is tested as θ_min − tol <= θ_null <= θ_max + tol, tol = this many
  // beam increments (a region's width is only known to ±1 beam per edge).
  double region_tolerance_beams = 2.0;
  // An invalid region is "along the axis" when its centre is within this of
  // x′ (ahead) or −x′ (behind) [rad].
  double axis_alignment_tolerance_rad = 15.0 * M_PI / 180.0;
  // Axis candidates: orientation-histogram peaks scoring at least this
  // fraction of the best; the one closest to the prior wins (a robot drives
  // along the corridor it is in, even where a side corridor is longer).
  double axis_candidate_ratio = 0.25;

  // INVALID_ARGUMENT "<field>: …" when a field is out of range.
  absl::Status Validate() const;
};

// A run of beams without a return (eq 7).
struct InvalidRegion {
  int first_beam = 0;          // index of the first beam of the run
  int num_beams = 0;           // run length (wraps past the last beam on a full turn)
  double center_rad = 0.0;     // direction of the run's middle, sensor frame
  double width_rad = 0.0;      // θ_null = num_beams · angle_increment
  bool truncated = false;      // touches the edge of a partial-FOV scan: width is a lower bound
  bool along_axis = false;     // centred on +x′ or −x′ (within axis_alignment_tolerance_rad)
  bool ahead = false;          // along_axis and on +x′
  bool satisfies_eq6 = false;  // θ_min − tol <= width <= θ_max + tol and not truncated
  // asin(wall_left/D) + asin(wall_right/D): the width a straight corridor gives.
  double expected_width_rad = 0.0;
};

enum class OpeningKind {
  kDoor,      // door_min..max wide; closed (back ≈ d_door deep) or open
  kJunction,  // >= junction_min_width and deeper than a door
  kOther,     // a gap that is neither (narrow gap, shallow alcove, …)
};
const char* OpeningKindName(OpeningKind k);  // "door", "junction", "other"

// A gap in one wall line, in the corridor frame.
struct SideOpening {
  Side side = Side::kLeft;
  OpeningKind kind = OpeningKind::kOther;
  double begin_m = 0.0;  // x′ of the gap's rear edge on the wall line [m]
  double end_m = 0.0;    // x′ of its front edge, >= begin_m [m]
  // How far the gap's back lies behind the wall line [m]: the recess depth of
  // a closed door; +inf when some beam through the gap got no return.
  double depth_m = 0.0;
  bool open = false;      // some beam went deeper than a closed door
  bool complete = false;  // both edges bounded by wall returns
  // Upper bound of the error of begin_m/end_m from the beam spacing on the
  // wall at the edges [m]; +inf when incomplete.
  double extent_uncertainty_m = 0.0;
  double Center() const { return 0.5 * (begin_m + end_m); }
  double Width() const { return end_m - begin_m; }
};

struct CorridorFeatures {
  int num_beams = 0;
  int num_valid = 0;          // returns used
  bool has_corridor = false;  // two parallel walls were found
  double axis_rad = 0.0;      // corridor axis in the sensor frame, (−π/2, π/2]
  double heading_rad = 0.0;   // sensor yaw relative to the axis = −axis_rad
  double wall_left_m = 0.0;
  double wall_right_m = 0.0;
  double wall_left_support_m = 0.0;  // wall length behind each fit [m]
  double wall_right_support_m = 0.0;
  double d_left_m = 0.0;   // paper d_L (+inf: no return)
  double d_right_m = 0.0;  // paper d_R
  double width_m = 0.0;
  double lateral_offset_m = 0.0;  // + = left of the midline
  double end_ahead_m = 0.0;       // +inf: no end wall seen
  double end_behind_m = 0.0;
  double d_max_m = 0.0;        // D_max used
  double theta_min_rad = 0.0;  // eq 5 with w = width_m (0 without a corridor)
  double theta_max_rad = 0.0;
  std::vector<InvalidRegion> invalid_regions;
  std::vector<SideOpening> openings;  // left side first, each side rear to front
  bool door_left = false;             // beside a door on the left
  bool door_right = false;
  PlaceClass place = PlaceClass::kUnknown;
  PlaceClass paper_place = PlaceClass::kUnknown;
};

// The features of `scan`. `axis_prior_rad` is the expected corridor direction
// in the sensor frame (0 = straight ahead, the default; a tracker passes the
// previous scan's axis). Errors: INVALID_ARGUMENT from ValidateScan ("scan.…")
// or from options.Validate() ("options.…").
absl::StatusOr<CorridorFeatures> ExtractCorridorFeatures(const LaserScan& scan,
                                                         const CorridorFeatureOptions& options = {},
                                                         double axis_prior_rad = 0.0);

// A one-line human summary (for logs and tools).
std::string DescribeFeatures(const CorridorFeatures& f);

}  // namespace signmap::laser
