#include "libs/planning/grid_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace signmap::planning {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

// Octile distance between cells [cells].
double Octile(const Cell& a, const Cell& b) {
  const double dx = std::abs(a.col - b.col), dy = std::abs(a.row - b.row);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

// The nearest non-lethal cell to `c` within `radius_cells` (ring search by
// Euclidean distance), or nullopt.
std::optional<Cell> NearestFree(const Costmap& m, const Cell& c, int radius_cells) {
  std::optional<Cell> best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int dr = -radius_cells; dr <= radius_cells; ++dr) {
    for (int dc = -radius_cells; dc <= radius_cells; ++dc) {
      const double d2 = dr * dr + dc * dc;
      if (d2 > radius_cells * radius_cells || d2 >= best_d2) continue;
      const Cell n{c.col + dc, c.row + dr};
      if (m.InBounds(n) && !m.IsLethal(n)) {
        best = n;
        best_d2 = d2;
      }
    }
  }
  return best;
}

absl::StatusOr<Cell> Endpoint(const Costmap& m, const Eigen::Vector2d& p, const char* name,
                              const PlannerOptions& opt, bool* snapped) {
  std::optional<Cell> c = m.CellAt(p);
  if (!c) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: (%.3f, %.3f) m is outside the grid", name, p.x(), p.y()));
  }
  *snapped = false;
  if (!m.IsLethal(*c)) return *c;
  const int radius = static_cast<int>(std::floor(opt.snap_radius_m / m.resolution_m()));
  std::optional<Cell> n = NearestFree(m, *c, radius);
  if (!n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: (%.3f, %.3f) m is in an obstacle or closer than %.2f m to one, with no free cell "
        "within snap_radius_m = %.2f m",
        name, p.x(), p.y(), m.lethal_distance_m(), opt.snap_radius_m));
  }
  *snapped = true;
  return *n;
}

}  // namespace

absl::Status PlannerOptions::Validate() const {
  if (!std::isfinite(snap_radius_m) || snap_radius_m < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("snap_radius_m: must be finite and >= 0 (got ", snap_radius_m, ")"));
  }
  if (max_expansions < 0) return absl::InvalidArgumentError("max_expansions: must be >= 0");
  return absl::OkStatus();
}

bool SegmentIsClear(const Costmap& m, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    double min_clearance_m) {
  const double len = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.25 * m.resolution_m()))));
  for (int i = 0; i <= steps; ++i) {
    const std::optional<Cell> c = m.CellAt(a + (b - a) * (static_cast<double>(i) / steps));
    if (!c || m.IsLethal(*c) || m.ClearanceM(*c) < min_clearance_m) return false;
  }
  return true;
}

absl::StatusOr<PlannedPath> PlanPath(const Costmap& m, const Eigen::Vector2d& start_m,
                                     const Eigen::Vector2d& goal_m, const PlannerOptions& opt) {
  if (absl::Status s = opt.Validate(); !s.ok()) return s;
  PlannedPath out;
  auto start = Endpoint(m, start_m, "start", opt, &out.start_snapped);
  if (!start.ok()) return start.status();
  auto goal = Endpoint(m, goal_m, "goal", opt, &out.goal_snapped);
  if (!goal.ok()) return goal.status();

  const int w = m.width();
  const size_t n = static_cast<size_t>(w) * m.height();
  auto index = [w](const Cell& c) { return static_cast<size_t>(c.row) * w + c.col; };
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<int64_t> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  struct Entry {
    double f;
    double g;
    size_t i;
    bool operator>(const Entry& o) const { return f > o.f; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const size_t si = index(*start), gi = index(*goal);
  g[si] = 0;
  open.push({Octile(*start, *goal), 0, si});
  static const int kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool found = false;
  while (!open.empty()) {
    const Entry e = open.top();
    open.pop();
    if (closed[e.i]) continue;
    closed[e.i] = 1;
    ++out.expanded_cells;
    if (e.i == gi) {
      found = true;
      break;
    }
    if (opt.max_expansions > 0 && out.expanded_cells >= opt.max_expansions) {
      return absl::ResourceExhaustedError(
          absl::StrCat("A*: no path after max_expansions = ", opt.max_expansions, " cells"));
    }
    const Cell c{static_cast<int>(e.i % w), static_cast<int>(e.i / w)};
    for (int k = 0; k < 8; ++k) {
      const Cell nb{c.col + kDc[k], c.row + kDr[k]};
      if (!m.InBounds(nb) || m.IsLethal(nb)) continue;
      const bool diagonal = k >= 4;
      // No corner cutting: both orthogonal neighbours must be passable.
      if (diagonal &&
          (m.IsLethal({c.col + kDc[k], c.row}) || m.IsLethal({c.col, c.row + kDr[k]}))) {
        continue;
      }
      const size_t ni = index(nb);
      if (closed[ni]) continue;
      const double step = (diagonal ? kSqrt2 : 1.0) * m.CostFactor(nb);
      const double ng = e.g + step;
      if (ng < g[ni]) {
        g[ni] = ng;
        parent[ni] = static_cast<int64_t>(e.i);
        open.push({ng + Octile(nb, *goal), ng, ni});
      }
    }
  }
  if (!found) {
    return absl::NotFoundError(absl::StrFormat(
        "no path from (%.2f, %.2f) to (%.2f, %.2f) m: the goal is not reachable on the "
        "inflated grid (lethal distance %.2f m)",
        start_m.x(), start_m.y(), goal_m.x(), goal_m.y(), m.lethal_distance_m()));
  }
  std::vector<Cell> cells;
  for (int64_t i = static_cast<int64_t>(gi); i >= 0; i = parent[static_cast<size_t>(i)]) {
    cells.push_back({static_cast<int>(i % w), static_cast<int>(i / w)});
  }
  std::reverse(cells.begin(), cells.end());
  out.min_clearance_m = std::numeric_limits<double>::infinity();
  for (const Cell& c : cells) {
    out.cell_path_m.push_back(m.CellCenter(c));
    out.min_clearance_m = std::min(out.min_clearance_m, m.ClearanceM(c));
  }
  // Endpoints as given unless they were snapped.
  std::vector<Eigen::Vector2d> raw = out.cell_path_m;
  if (raw.size() == 1) raw.push_back(raw.front());  // start and goal in one cell
  if (!out.start_snapped) raw.front() = start_m;
  if (!out.goal_snapped) raw.back() = goal_m;
  if (cells.size() == 1) cells.push_back(cells.front());
  if (!opt.simplify || raw.size() <= 2) {
    out.waypoints_m = raw;
  } else {
    // Greedy shortcuts: from waypoint i, extend to i+2, i+3, … while the
    // straight segment keeps at least the least clearance of the raw cells
    // i..j; the first failure ends the stretch (linear in the path length).
    std::vector<double> clear(cells.size());
    for (size_t k = 0; k < cells.size(); ++k) clear[k] = m.ClearanceM(cells[k]);
    out.waypoints_m.push_back(raw.front());
    size_t i = 0;
    while (i + 1 < raw.size()) {
      size_t best = i + 1;
      double least = std::min(clear[i], clear[i + 1]);
      for (size_t j = i + 2; j < raw.size(); ++j) {
        least = std::min(least, clear[j]);
        if (!SegmentIsClear(m, raw[i], raw[j], least - 1e-6)) break;
        best = j;
      }
      out.waypoints_m.push_back(raw[best]);
      i = best;
    }
  }
  for (size_t k = 1; k < out.waypoints_m.size(); ++k) {
    out.length_m += (out.waypoints_m[k] - out.waypoints_m[k - 1]).norm();
  }
  return out;
}

}  // namespace signmap::planning
