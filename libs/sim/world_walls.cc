// Wall extraction: the boundary of a union of axis-aligned rectangles, by
// coordinate compression. Every rectangle edge lies on a grid line, so a cell
// of the compressed grid is either wholly free or wholly solid, and a wall is
// exactly a grid edge between a free and a solid cell.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "libs/sim/world.h"

namespace signmap::sim {
namespace {

constexpr double kEps = 1e-9;

std::vector<double> UniqueSorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v) {
    if (out.empty() || x - out.back() > kEps) out.push_back(x);
  }
  return out;
}

std::vector<Rect> FreeRects(const World& world) {
  std::vector<Rect> rects;
  for (const Space& s : world.spaces) rects.push_back(s.rect);
  for (const Door& d : world.doors) rects.push_back(DoorRecess(d));
  return rects;
}

// Classifies an elementary wall edge (midpoint m, normal n) against the doors.
void Classify(const World& world, const Eigen::Vector2d& m, const Eigen::Vector2d& n,
              WallSegment* seg) {
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& door = world.doors[i];
    const Rect r = DoorRecess(door);
    const bool inside_band = m.x() >= r.x_min - kEps && m.x() <= r.x_max + kEps &&
                             m.y() >= r.y_min - kEps && m.y() <= r.y_max + kEps;
    if (!inside_band) continue;
    const Eigen::Vector2d back = door.center - door.recess_depth_m * door.normal;
    if ((n - door.normal).norm() < 1e-6 && std::abs((m - back).dot(door.normal)) < 1e-6) {
      seg->kind = SurfaceKind::kDoorLeaf;
      seg->door_index = static_cast<int>(i);
      return;
    }
    if (std::abs(n.dot(door.normal)) < 1e-6) {
      seg->kind = SurfaceKind::kRecessSide;
      seg->door_index = static_cast<int>(i);
      return;
    }
  }
}

}  // namespace

Rect DoorRecess(const Door& door) {
  const Eigen::Vector2d t(-door.normal.y(), door.normal.x());
  const Eigen::Vector2d p1 = door.center + 0.5 * door.width_m * t;
  const Eigen::Vector2d p2 =
      door.center - 0.5 * door.width_m * t - door.recess_depth_m * door.normal;
  return Rect{std::min(p1.x(), p2.x()), std::min(p1.y(), p2.y()), std::max(p1.x(), p2.x()),
              std::max(p1.y(), p2.y())};
}

bool IsFree(const World& world, const Eigen::Vector2d& p) {
  for (const Rect& r : FreeRects(world)) {
    if (r.Contains(p)) return true;
  }
  return false;
}

std::vector<WallSegment> ComputeWalls(const World& world) {
  const std::vector<Rect> rects = FreeRects(world);
  if (rects.empty()) return {};
  std::vector<double> xs_raw, ys_raw;
  for (const Rect& r : rects) {
    xs_raw.insert(xs_raw.end(), {r.x_min, r.x_max});
    ys_raw.insert(ys_raw.end(), {r.y_min, r.y_max});
  }
  const std::vector<double> xs = UniqueSorted(xs_raw);
  const std::vector<double> ys = UniqueSorted(ys_raw);
  const int nx = static_cast<int>(xs.size()) - 1;
  const int ny = static_cast<int>(ys.size()) - 1;
  std::vector<char> free(static_cast<size_t>(std::max(nx, 0) * std::max(ny, 0)), 0);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const Eigen::Vector2d c(0.5 * (xs[i] + xs[i + 1]), 0.5 * (ys[j] + ys[j + 1]));
      for (const Rect& r : rects) {
        if (c.x() > r.x_min && c.x() < r.x_max && c.y() > r.y_min && c.y() < r.y_max) {
          free[i * ny + j] = 1;
          break;
        }
      }
    }
  }
  auto is_free = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx && j < ny && free[i * ny + j] != 0;
  };

  // Elementary edges, keyed for merging by (normal, line coordinate, kind, door).
  std::vector<WallSegment> edges;
  auto add_edge = [&](Eigen::Vector2d p, Eigen::Vector2d q, Eigen::Vector2d n) {
    WallSegment s;
    s.normal = n;
    const Eigen::Vector2d d(n.y(), -n.x());  // walking direction: free space on the left
    if ((q - p).dot(d) < 0) std::swap(p, q);
    s.a = p;
    s.b = q;
    Classify(world, 0.5 * (p + q), n, &s);
    edges.push_back(s);
  };
  for (int i = 0; i <= nx; ++i) {  // vertical edges at xs[i]
    for (int j = 0; j < ny; ++j) {
      const bool left = is_free(i - 1, j), right = is_free(i, j);
      if (left == right) continue;
      add_edge({xs[i], ys[j]}, {xs[i], ys[j + 1]},
               right ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(-1, 0));
    }
  }
  for (int j = 0; j <= ny; ++j) {  // horizontal edges at ys[j]
    for (int i = 0; i < nx; ++i) {
      const bool below = is_free(i, j - 1), above = is_free(i, j);
      if (below == above) continue;
      add_edge({xs[i], ys[j]}, {xs[i + 1], ys[j]},
               above ? Eigen::Vector2d(0, 1) : Eigen::Vector2d(0, -1));
    }
  }

  // Merge collinear neighbours with the same normal and surface.
  auto key = [](const WallSegment& s) {
    const bool vertical = std::abs(s.normal.x()) > 0.5;
    const double line = vertical ? s.a.x() : s.a.y();
    const double along = vertical ? std::min(s.a.y(), s.b.y()) : std::min(s.a.x(), s.b.x());
    return std::make_tuple(s.normal.x(), s.normal.y(), line, static_cast<int>(s.kind), s.door_index,
                           along);
  };
  std::sort(edges.begin(), edges.end(),
            [&](const WallSegment& l, const WallSegment& r) { return key(l) < key(r); });
  std::vector<WallSegment> merged;
  for (const WallSegment& e : edges) {
    if (!merged.empty()) {
      WallSegment& m = merged.back();
      const auto km = key(m), ke = key(e);
      const bool same_line = std::get<0>(km) == std::get<0>(ke) &&
                             std::get<1>(km) == std::get<1>(ke) &&
                             std::abs(std::get<2>(km) - std::get<2>(ke)) < kEps &&
                             m.kind == e.kind && m.door_index == e.door_index;
      if (same_line) {
        // Segments along the same line: merge when they touch end to start.
        if ((m.b - e.a).norm() < kEps) {
          m.b = e.b;
          continue;
        }
        if ((e.b - m.a).norm() < kEps) {
          m.a = e.a;
          continue;
        }
      }
    }
    merged.push_back(e);
  }
  return merged;
}

}  // namespace signmap::sim
