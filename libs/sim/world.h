// The simulator's world model: a building floor described by axis-aligned
// free-space rectangles (corridors, halls, rooms), doors recessed into the
// corridor walls with their doorplates, distractor signs, and scene zones.
//
// Frame: `map`, REP-103 (x, y on the floor, z up), metres. The walls are the
// boundary of the union of the free-space rectangles and of every door's
// recess; they are vertical from the floor (z = 0) to `wall_height_m`.
//
// A World is plain data: build it in code (builtin_worlds.h), or read it from
// YAML (world_yaml.h). WorldGeometry derives the wall segments from it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "libs/common/sensor_types.h"

namespace signmap::sim {

// 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
};

// An axis-aligned rectangle on the floor [m, map].
struct Rect {
  double x_min = 0, y_min = 0, x_max = 0, y_max = 0;
  bool Contains(const Eigen::Vector2d& p) const {
    return p.x() >= x_min && p.x() <= x_max && p.y() >= y_min && p.y() <= y_max;
  }
  double Width() const { return x_max - x_min; }
  double Height() const { return y_max - y_min; }
};

enum class SpaceKind { kCorridor, kHall, kRoom };
// "corridor", "hall", "room" (the names used in world files).
const char* SpaceKindName(SpaceKind kind);
std::optional<SpaceKind> ParseSpaceKind(std::string_view name);

// A free-space rectangle: where the robot may drive.
struct Space {
  std::string id;
  SpaceKind kind = SpaceKind::kCorridor;
  Rect rect;
};

// Text drawn on a plate or sign: lines top to bottom, rendered with FreeType.
struct TextStyle {
  std::string font = "DejaVuSans-Bold";  // a font file stem under the font dirs
  Rgb text_color{20, 20, 20};
  Rgb background{235, 235, 225};
  Rgb border{60, 60, 60};
  double border_m = 0.006;  // border width [m]; 0 = none
};

// A doorplate on the corridor wall beside a door.
struct Plate {
  std::vector<std::string> lines;  // e.g. {"512"} or {"512", "Dr. Anna Weber"}
  double width_m = 0.15;           // paper 003: 15 x 12 cm plates
  double height_m = 0.12;
  double center_height_m = 1.55;  // plate centre above the floor
  // Signed distance along the wall from the door centre to the plate centre:
  // positive along the wall tangent t = (-n_y, n_x) for the door normal n.
  double offset_m = 0.75;
  TextStyle style;
  double laser_reflectivity = 0.95;  // laser intensity where the plate is [0, 1]
};

// A door recessed into a corridor wall.
struct Door {
  std::string id;                // unique, e.g. "d512"
  Eigen::Vector2d center{0, 0};  // middle of the opening on the wall line [m]
  Eigen::Vector2d normal{0, 1};  // unit, axis-aligned, from the door into the corridor
  double width_m = 0.9;
  double height_m = 2.1;
  double recess_depth_m = 0.15;  // d_door of paper 000 eq 2
  Rgb color{150, 105, 65};
  std::optional<Plate> plate;
};

enum class SignKind { kExit, kFireExtinguisher, kPoster, kLabel };
// "exit", "fire_extinguisher", "poster", "label" (the names used in world files).
const char* SignKindName(SignKind kind);
std::optional<SignKind> ParseSignKind(std::string_view name);

// Distractor text on a wall (EXIT, fire-extinguisher labels, posters).
struct Sign {
  std::string id;
  SignKind kind = SignKind::kLabel;
  Eigen::Vector2d position{0, 0};  // centre on the wall line [m]
  Eigen::Vector2d normal{0, 1};    // unit, axis-aligned, into the free space
  double center_height_m = 1.6;
  double width_m = 0.3;
  double height_m = 0.15;
  std::vector<std::string> lines;
  TextStyle style;
};

// A zone with a scene label (paper 002: laboratory, toilet, corridor, ...).
struct Zone {
  std::string id;
  std::string label;
  Rect rect;
};

struct World {
  std::string name;
  std::string description;
  double wall_height_m = 2.6;
  uint64_t texture_seed = 1;  // seeds the procedural wall/floor textures
  Pose2D start;               // default robot start pose in map
  std::vector<Space> spaces;
  std::vector<Door> doors;
  std::vector<Sign> signs;
  std::vector<Zone> zones;
  // A tour for `signmap sim drive`: waypoints [m, map] along the corridor
  // midlines, driven in order from `start`. Empty = the world has no tour.
  std::vector<Eigen::Vector2d> tour;
};

// The wall tangent t = (-n.y, n.x) for an into-free-space normal n: the
// direction to a viewer's right when they stand in front of the wall facing it.
inline Eigen::Vector2d WallTangent(const Eigen::Vector2d& normal) {
  return {-normal.y(), normal.x()};
}

// Centre of a door's plate on the wall line [m, map]: door.center + offset_m * t.
inline Eigen::Vector2d PlateCenter(const Door& door, const Plate& plate) {
  return door.center + plate.offset_m * WallTangent(door.normal);
}

// What a wall segment is made of.
enum class SurfaceKind {
  kWall,        // plain corridor wall
  kDoorLeaf,    // the back of a door recess: the door itself
  kRecessSide,  // the side walls (jambs) of a door recess
};

// A vertical wall face from floor to ceiling over the floor segment a→b.
// `normal` is the unit normal pointing into free space; walking from a to b the
// free space is on the left, i.e. normal = (-(b-a).y, (b-a).x)/|b-a|.
struct WallSegment {
  Eigen::Vector2d a{0, 0};
  Eigen::Vector2d b{0, 0};
  Eigen::Vector2d normal{0, 1};
  SurfaceKind kind = SurfaceKind::kWall;
  int door_index = -1;  // index into World::doors for kDoorLeaf / kRecessSide
  double Length() const { return (b - a).norm(); }
};

// Checks the world's invariants: at least one space; ids unique per list and
// non-empty; sizes positive; normals axis-aligned unit vectors; every door
// opening on a wall (free space in front, solid behind) with recesses not
// overlapping; plates and signs on a wall, inside the wall height and clear of
// door openings; colours and reflectivities in range; start and tour in free
// space. Returns INVALID_ARGUMENT whose message starts with the field path,
// e.g. "doors[3].width_m: must be > 0 (got -0.9)". Implemented in
// world_validate.cc.
absl::Status ValidateWorld(const World& world);

// Rectangle of the recess behind a door: the opening on the wall, extended by
// recess_depth_m against the door normal.
Rect DoorRecess(const Door& door);

// The boundary of the union of all spaces and door recesses as maximal wall
// segments, each tagged with its surface kind. Exact (coordinate compression),
// deterministic order.
std::vector<WallSegment> ComputeWalls(const World& world);

// True when p is inside a space or a door recess.
bool IsFree(const World& world, const Eigen::Vector2d& p);

}  // namespace signmap::sim
