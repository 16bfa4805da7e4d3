// ValidateWorld and the enum names of world files. Every message starts with
// the field path ("doors[2].width_m: ...") so that the YAML reader can map it
// back to a line of the file.
#include <cmath>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/common/status_macros.h"
#include "libs/sim/world.h"

namespace signmap::sim {
namespace {

// How far in front of / behind a wall line the "on a wall" test probes [m].
constexpr double kProbe = 1e-3;

absl::Status Invalid(const std::string& path, const std::string& msg) {
  return absl::InvalidArgumentError(absl::StrCat(path, ": ", msg));
}

std::string Vec(const Eigen::Vector2d& v) { return absl::StrFormat("(%g, %g)", v.x(), v.y()); }

bool InAnySpace(const World& world, const Eigen::Vector2d& p) {
  for (const Space& s : world.spaces) {
    if (s.rect.Contains(p)) return true;
  }
  return false;
}

bool InOtherRecess(const World& world, const Eigen::Vector2d& p, int except) {
  for (size_t i = 0; i < world.doors.size(); ++i) {
    if (static_cast<int>(i) != except && DoorRecess(world.doors[i]).Contains(p)) return true;
  }
  return false;
}

absl::Status Positive(const std::string& path, double v) {
  if (!(std::isfinite(v) && v > 0))
    return Invalid(path, absl::StrFormat("must be > 0 (got %g)", v));
  return absl::OkStatus();
}

absl::Status AxisUnit(const std::string& path, const Eigen::Vector2d& n) {
  const bool axis = (std::abs(std::abs(n.x()) - 1) < 1e-9 && std::abs(n.y()) < 1e-9) ||
                    (std::abs(std::abs(n.y()) - 1) < 1e-9 && std::abs(n.x()) < 1e-9);
  if (!axis) {
    return Invalid(path, absl::StrCat("must be an axis-aligned unit vector such as [0, 1] (got ",
                                      Vec(n), ")"));
  }
  return absl::OkStatus();
}

absl::Status CheckRect(const std::string& path, const Rect& r) {
  if (!(std::isfinite(r.x_min) && std::isfinite(r.x_max) && std::isfinite(r.y_min) &&
        std::isfinite(r.y_max))) {
    return Invalid(path, "coordinates must be finite");
  }
  if (!(r.x_max > r.x_min) || !(r.y_max > r.y_min)) {
    return Invalid(path, absl::StrFormat("must have x_max > x_min and y_max > y_min (got x %g..%g, "
                                         "y %g..%g)",
                                         r.x_min, r.x_max, r.y_min, r.y_max));
  }
  return absl::OkStatus();
}

// A flat item of width `width_m` centred at `c` on a wall with normal `n` is on
// the wall when, along its extent, the point in front is free and the point
// behind is not (`solid_behind` decides what counts as solid).
template <typename SolidFn>
bool OnWall(const Eigen::Vector2d& c, const Eigen::Vector2d& n, double width_m,
            SolidFn solid_behind, const World& world) {
  const Eigen::Vector2d t = WallTangent(n);
  const double half = 0.5 * width_m - kProbe;
  for (double s : {-half, 0.0, half}) {
    const Eigen::Vector2d p = c + s * t;
    if (!IsFree(world, p + kProbe * n) || !solid_behind(p - kProbe * n)) return false;
  }
  return true;
}

absl::Status CheckStyle(const std::string& path, const TextStyle& style) {
  if (style.font.empty()) return Invalid(path + ".font", "must not be empty");
  if (!(style.border_m >= 0)) {
    return Invalid(path + ".border_m", absl::StrFormat("must be >= 0 (got %g)", style.border_m));
  }
  return absl::OkStatus();
}

absl::Status CheckLines(const std::string& path, const std::vector<std::string>& lines) {
  if (lines.empty()) return Invalid(path, "must have at least one line of text");
  return absl::OkStatus();
}

// Vertical extent [centre ± h/2] inside (0, wall height).
absl::Status CheckHeight(const std::string& path, double center_m, double height_m, double wall_m) {
  if (center_m - 0.5 * height_m < 0 || center_m + 0.5 * height_m > wall_m) {
    return Invalid(path,
                   absl::StrFormat("item spans %g..%g m, outside the wall (0..%g m)",
                                   center_m - 0.5 * height_m, center_m + 0.5 * height_m, wall_m));
  }
  return absl::OkStatus();
}

absl::Status CheckDoor(const World& world, int i) {
  const Door& d = world.doors[i];
  const std::string path = absl::StrCat("doors[", i, "]");
  if (d.id.empty()) return Invalid(path + ".id", "must not be empty");
  RETURN_IF_ERROR(Positive(path + ".width_m", d.width_m));
  RETURN_IF_ERROR(Positive(path + ".height_m", d.height_m));
  RETURN_IF_ERROR(Positive(path + ".recess_depth_m", d.recess_depth_m));
  RETURN_IF_ERROR(AxisUnit(path + ".normal", d.normal));
  if (d.height_m > world.wall_height_m) {
    return Invalid(path + ".height_m", absl::StrFormat("must be <= wall_height_m %g (got %g)",
                                                       world.wall_height_m, d.height_m));
  }
  auto solid = [&](const Eigen::Vector2d& p) {
    return !InAnySpace(world, p) && !InOtherRecess(world, p, i);
  };
  if (!OnWall(d.center, d.normal, d.width_m, solid, world)) {
    return Invalid(path + ".center",
                   absl::StrCat("door at ", Vec(d.center), " with normal ", Vec(d.normal),
                                " is not on a wall: the opening needs free space in front (along "
                                "the normal) and solid wall behind"));
  }
  // The recess must lie wholly inside the solid.
  const Eigen::Vector2d back = d.center - (d.recess_depth_m - kProbe) * d.normal;
  if (InAnySpace(world, back) || InOtherRecess(world, back, i)) {
    return Invalid(path + ".recess_depth_m",
                   absl::StrFormat("the recess (%g m deep) reaches free space or another door",
                                   d.recess_depth_m));
  }
  if (!d.plate) return absl::OkStatus();
  const Plate& p = *d.plate;
  const std::string pp = path + ".plate";
  RETURN_IF_ERROR(CheckLines(pp + ".lines", p.lines));
  RETURN_IF_ERROR(Positive(pp + ".width_m", p.width_m));
  RETURN_IF_ERROR(Positive(pp + ".height_m", p.height_m));
  RETURN_IF_ERROR(
      CheckHeight(pp + ".center_height_m", p.center_height_m, p.height_m, world.wall_height_m));
  if (!(p.laser_reflectivity >= 0 && p.laser_reflectivity <= 1)) {
    return Invalid(pp + ".laser_reflectivity",
                   absl::StrFormat("must be in [0, 1] (got %g)", p.laser_reflectivity));
  }
  RETURN_IF_ERROR(CheckStyle(pp + ".style", p.style));
  auto wall_solid = [&](const Eigen::Vector2d& q) { return !IsFree(world, q); };
  if (!OnWall(PlateCenter(d, p), d.normal, p.width_m, wall_solid, world)) {
    return Invalid(pp + ".offset_m",
                   absl::StrFormat("plate centre %s is not on a plain wall beside the door (it "
                                   "overlaps an opening or leaves the wall)",
                                   Vec(PlateCenter(d, p))));
  }
  return absl::OkStatus();
}

absl::Status CheckSign(const World& world, int i) {
  const Sign& g = world.signs[i];
  const std::string path = absl::StrCat("signs[", i, "]");
  if (g.id.empty()) return Invalid(path + ".id", "must not be empty");
  RETURN_IF_ERROR(Positive(path + ".width_m", g.width_m));
  RETURN_IF_ERROR(Positive(path + ".height_m", g.height_m));
  RETURN_IF_ERROR(AxisUnit(path + ".normal", g.normal));
  RETURN_IF_ERROR(CheckLines(path + ".lines", g.lines));
  RETURN_IF_ERROR(
      CheckHeight(path + ".center_height_m", g.center_height_m, g.height_m, world.wall_height_m));
  RETURN_IF_ERROR(CheckStyle(path + ".style", g.style));
  auto wall_solid = [&](const Eigen::Vector2d& q) { return !IsFree(world, q); };
  if (!OnWall(g.position, g.normal, g.width_m, wall_solid, world)) {
    return Invalid(path + ".position", absl::StrCat("sign at ", Vec(g.position), " with normal ",
                                                    Vec(g.normal), " is not on a plain wall"));
  }
  return absl::OkStatus();
}

// Ids must be unique within one list.
template <typename T>
absl::Status UniqueIds(const std::vector<T>& items, const std::string& list) {
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < items.size(); ++i) {
    auto [it, inserted] = seen.emplace(items[i].id, i);
    if (!inserted) {
      return Invalid(absl::StrCat(list, "[", i, "].id"),
                     absl::StrCat("duplicate id \"", items[i].id, "\" (first used by ", list, "[",
                                  it->second, "])"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

const char* SpaceKindName(SpaceKind kind) {
  switch (kind) {
    case SpaceKind::kCorridor:
      return "corridor";
    case SpaceKind::kHall:
      return "hall";
    case SpaceKind::kRoom:
      return "room";
  }
  return "corridor";
}

std::optional<SpaceKind> ParseSpaceKind(std::string_view name) {
  for (SpaceKind k : {SpaceKind::kCorridor, SpaceKind::kHall, SpaceKind::kRoom}) {
    if (name == SpaceKindName(k)) return k;
  }
  return std::nullopt;
}

const char* SignKindName(SignKind kind) {
  switch (kind) {
    case SignKind::kExit:
      return "exit";
    case SignKind::kFireExtinguisher:
      return "fire_extinguisher";
    case SignKind::kPoster:
      return "poster";
    case SignKind::kLabel:
      return "label";
  }
  return "label";
}

std::optional<SignKind> ParseSignKind(std::string_view name) {
  for (SignKind k :
       {SignKind::kExit, SignKind::kFireExtinguisher, SignKind::kPoster, SignKind::kLabel}) {
    if (name == SignKindName(k)) return k;
  }
  return std::nullopt;
}

absl::Status ValidateWorld(const World& world) {
  RETURN_IF_ERROR(Positive("wall_height_m", world.wall_height_m));
  if (world.spaces.empty()) return Invalid("spaces", "a world needs at least one space");
  for (size_t i = 0; i < world.spaces.size(); ++i) {
    const std::string path = absl::StrCat("spaces[", i, "]");
    if (world.spaces[i].id.empty()) return Invalid(path + ".id", "must not be empty");
    RETURN_IF_ERROR(CheckRect(path + ".rect", world.spaces[i].rect));
  }
  RETURN_IF_ERROR(UniqueIds(world.spaces, "spaces"));
  RETURN_IF_ERROR(UniqueIds(world.doors, "doors"));
  RETURN_IF_ERROR(UniqueIds(world.signs, "signs"));
  RETURN_IF_ERROR(UniqueIds(world.zones, "zones"));
  for (size_t i = 0; i < world.doors.size(); ++i) {
    RETURN_IF_ERROR(CheckDoor(world, static_cast<int>(i)));
  }
  for (size_t i = 0; i < world.signs.size(); ++i) {
    RETURN_IF_ERROR(CheckSign(world, static_cast<int>(i)));
  }
  for (size_t i = 0; i < world.zones.size(); ++i) {
    const std::string path = absl::StrCat("zones[", i, "]");
    if (world.zones[i].id.empty()) return Invalid(path + ".id", "must not be empty");
    if (world.zones[i].label.empty()) return Invalid(path + ".label", "must not be empty");
    RETURN_IF_ERROR(CheckRect(path + ".rect", world.zones[i].rect));
  }
  const Eigen::Vector2d start(world.start.x_m, world.start.y_m);
  if (!IsFree(world, start)) {
    return Invalid("start", absl::StrCat("start position ", Vec(start), " is not in free space"));
  }
  for (size_t i = 0; i < world.tour.size(); ++i) {
    if (!IsFree(world, world.tour[i])) {
      return Invalid(absl::StrCat("tour[", i, "]"),
                     absl::StrCat("waypoint ", Vec(world.tour[i]), " is not in free space"));
    }
  }
  return absl::OkStatus();
}

}  // namespace signmap::sim
