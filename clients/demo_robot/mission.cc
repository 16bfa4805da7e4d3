// The mission's orchestration (connect, map, query, navigate), the query
// step with its ground truth, and the printed summary.
#include "clients/demo_robot/mission.h"

#include <cctype>
#include <chrono>
#include <cmath>
#include <optional>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "clients/demo_robot/mission_internal.h"
#include "libs/common/status_macros.h"
#include "libs/sim/builtin_worlds.h"

namespace signmap::demo_robot {
namespace {

// Lower case, letters and digits only, single spaces.
std::string Normalize(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    } else if (!out.empty() && out.back() != ' ') {
      out.push_back(' ');
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// The world's door whose plate answers `query`: "room 512" / "512" matches a
// plate line "512"; other text matches a plate line containing it.
const sim::Door* TruthDoor(const sim::World& world, const std::string& query) {
  std::string q = Normalize(query);
  for (const char* prefix : {"room ", "rm ", "no "}) {
    if (absl::StartsWith(q, prefix)) q = q.substr(std::string(prefix).size());
  }
  if (q.empty()) return nullptr;
  for (const sim::Door& d : world.doors) {
    if (!d.plate) continue;
    for (const std::string& line : d.plate->lines) {
      const std::string l = Normalize(line);
      if (l == q ||
          (!std::isdigit(static_cast<unsigned char>(q[0])) && l.find(q) != std::string::npos)) {
        return &d;
      }
    }
  }
  return nullptr;
}

// The door-area event beside a plate at `plate` on a wall with normal `n`:
// on the same wall line (|offset along n| < 0.3 m) and within 1.5 m along
// it; the nearest along the wall wins.
std::optional<Eigen::Vector2d> DoorBeside(const std::vector<v1::DoorAreaEvent>& events,
                                          const Eigen::Vector2d& plate, const Eigen::Vector2d& n) {
  std::optional<Eigen::Vector2d> best;
  double best_along = 1.5;
  const Eigen::Vector2d t(-n.y(), n.x());
  for (const v1::DoorAreaEvent& e : events) {
    const Eigen::Vector2d c(e.center().x_m(), e.center().y_m());
    const Eigen::Vector2d d = c - plate;
    if (std::abs(d.dot(n)) > 0.3) continue;
    const double along = std::abs(d.dot(t));
    if (along < best_along) {
      best_along = along;
      best = c;
    }
  }
  return best;
}

absl::StatusOr<QueryResult> RunQuery(const MissionOptions& opt, const sim::World& world,
                                     Services* svc, const std::vector<v1::DoorAreaEvent>& events,
                                     const std::string& query) {
  QueryResult q;
  q.query = query;
  if (const sim::Door* d = TruthDoor(world, query)) {
    q.has_truth = true;
    q.truth_door_id = d->id;
    q.true_plate_m = sim::PlateCenter(*d, *d->plate);
    q.true_door_m = d->center;
    q.true_door_normal = d->normal;
  }
  ASSIGN_OR_RETURN(std::vector<v1::PlaceMatch> matches, svc->map->SearchPlaces(opt.map_id, query));
  if (matches.empty() || matches.front().normalized_score() < opt.min_match_score) return q;
  const v1::TextLandmark& l = matches.front().landmark();
  q.found = true;
  q.text = l.text();
  q.observations = static_cast<int>(l.observation_count());
  q.normalized_score = matches.front().normalized_score();
  q.landmark_m = Eigen::Vector2d(l.position().x_m(), l.position().y_m());
  q.normal = Eigen::Vector2d(l.normal().x(), l.normal().y());
  if (q.normal.norm() > 1e-6) {
    q.normal.normalize();
  } else {
    q.normal = Eigen::Vector2d(0, 0);
  }
  q.door_m = q.landmark_m;
  if (q.normal.norm() > 0) {
    if (std::optional<Eigen::Vector2d> door = DoorBeside(events, q.landmark_m, q.normal)) {
      q.door_m = *door;
      q.door_from_events = true;
    }
  }
  if (q.has_truth) {
    q.plate_error_m = (q.landmark_m - q.true_plate_m).norm();
    q.door_error_m = (q.door_m - q.true_door_m).norm();
  }
  return q;
}

absl::StatusOr<Services> ConnectAll(const MissionOptions& opt) {
  Services s;
  ASSIGN_OR_RETURN(s.ocr_channel, Connect(opt.ocr_address, opt.connect_timeout));
  ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> map,
                   Connect(opt.map_address, opt.connect_timeout));
  ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> slam,
                   Connect(opt.slam_address, opt.connect_timeout));
  s.map = std::make_unique<MapServiceClient>(map, opt.rpc_timeout);
  s.slam = std::make_unique<SlamServiceClient>(slam, opt.rpc_timeout);
  return s;
}

std::string Xy(const Eigen::Vector2d& p) { return absl::StrFormat("(%.2f, %.2f)", p.x(), p.y()); }

}  // namespace

absl::Status MissionOptions::Validate() const {
  if (!(scan_rate_hz > 0 && scan_rate_hz <= 50))
    return absl::InvalidArgumentError("scan_rate_hz: must be in (0, 50]");
  if (!(frame_rate_hz > 0 && frame_rate_hz <= 10))
    return absl::InvalidArgumentError("frame_rate_hz: must be in (0, 10]");
  if (!(control_rate_hz >= scan_rate_hz && control_rate_hz >= frame_rate_hz &&
        control_rate_hz <= 1000)) {
    return absl::InvalidArgumentError(
        "control_rate_hz: must be >= scan_rate_hz and frame_rate_hz, <= 1000");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return absl::InvalidArgumentError("jpeg_quality: must be in [1, 100]");
  if (!(max_drive_s > 0)) return absl::InvalidArgumentError("max_drive_s: must be > 0");
  if (goal_query.empty()) return absl::InvalidArgumentError("goal_query: must not be empty");
  if (map_id.empty()) return absl::InvalidArgumentError("map_id: must not be empty");
  if (settle_scans < 1) return absl::InvalidArgumentError("settle_scans: must be >= 1");
  if (!(min_match_score >= 0 && min_match_score <= 1)) {
    return absl::InvalidArgumentError("min_match_score: must be in [0, 1]");
  }
  if (!(goal_standoff_m >= 0)) return absl::InvalidArgumentError("goal_standoff_m: must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<MissionResult> RunMission(const MissionOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(opt.Validate());
  ASSIGN_OR_RETURN(sim::World world, sim::LoadWorld(opt.world));
  ASSIGN_OR_RETURN(Services svc, ConnectAll(opt));
  MissionResult res;
  res.world = world.name;

  if (opt.log)
    *opt.log << "== 1. mapping " << world.name << " (MAPPING session, ocr stream, map writes)\n";
  std::vector<v1::DoorAreaEvent> events;
  ASSIGN_OR_RETURN(res.mapping, RunMappingDrive(opt, world, &svc, &events));

  if (opt.log) *opt.log << "== 2. queries (SearchPlaces)\n";
  for (const std::string& query : opt.queries) {
    ASSIGN_OR_RETURN(QueryResult q, RunQuery(opt, world, &svc, events, query));
    res.queries.push_back(q);
  }
  ASSIGN_OR_RETURN(res.goal, RunQuery(opt, world, &svc, events, opt.goal_query));
  if (!res.goal.found) {
    return absl::NotFoundError(absl::StrCat("goal_query \"", opt.goal_query,
                                            "\": no landmark matches in maps/", opt.map_id));
  }
  if (opt.log) *opt.log << "== 3./4. localize and go to \"" << opt.goal_query << "\"\n";
  ASSIGN_OR_RETURN(res.navigation, RunNavigation(opt, world, &svc, res.goal));
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::string FormatSummary(const MissionOptions& opt, const MissionResult& r) {
  const MappingSummary& m = r.mapping;
  std::string s = absl::StrFormat("== demo robot summary: world %s, seed %d, map maps/%s\n",
                                  r.world, opt.seed, opt.map_id);
  absl::StrAppendFormat(
      &s,
      "mapping:      %.1f m in %.0f s (sim), %d scans (%d matched), slam-service pose "
      "error RMSE %.3f m, max %.3f m\n",
      m.distance_m, m.duration_s, m.scans, m.scans_matched, m.ate_rmse_m, m.max_error_m);
  absl::StrAppendFormat(
      &s,
      "              %d frames read by ocr-service (%d failed), %d lines, %d placed -> %d "
      "observations, %d landmarks; %d door-area events; grid v%d %dx%d @ %.2f m, %d "
      "keyframes\n",
      m.frames_sent, m.frames_failed, m.lines_read, m.lines_placed, m.observations, m.landmarks,
      m.door_events, m.grid_version, m.grid_width, m.grid_height, m.grid_resolution_m,
      m.keyframes_stored);
  for (const QueryResult& q : r.queries) {
    if (!q.found) {
      absl::StrAppendFormat(&s, "query \"%s\": no landmark matches (score >= %.2f)%s\n", q.query,
                            opt.min_match_score,
                            q.has_truth ? "" : " (no plate in the world carries it either)");
      continue;
    }
    absl::StrAppendFormat(&s, "query \"%s\": landmark \"%s\" (%d obs, score %.2f) at %s", q.query,
                          q.text, q.observations, q.normalized_score, Xy(q.landmark_m));
    if (q.has_truth) {
      absl::StrAppendFormat(&s, "; true plate of %s %s: error %.3f m\n", q.truth_door_id,
                            Xy(q.true_plate_m), q.plate_error_m);
      absl::StrAppendFormat(
          &s, "              door %s (%s): true door %s, error %.3f m\n", Xy(q.door_m),
          q.door_from_events ? "from door-area events" : "no door event: the plate",
          Xy(q.true_door_m), q.door_error_m);
    } else {
      absl::StrAppend(&s, "; no plate in the world carries this text\n");
    }
  }
  const NavigationSummary& n = r.navigation;
  absl::StrAppendFormat(
      &s,
      "localization: true start (%.2f, %.2f, %.0f deg), guess off by %.3f m / %.1f deg; "
      "after %d scans %.3f m / %.2f deg\n",
      n.start_truth.x_m, n.start_truth.y_m, n.start_truth.yaw_rad * 180 / M_PI, n.guess_error_m,
      n.guess_error_rad * 180 / M_PI, opt.settle_scans, n.settled_error_m,
      n.settled_error_rad * 180 / M_PI);
  if (!n.planned) {
    absl::StrAppendFormat(&s, "go to \"%s\": no path: %s\n", opt.goal_query, n.plan_error);
  } else {
    absl::StrAppendFormat(&s,
                          "go to \"%s\": goal %s (%.2f m in front of the door); A* path %.2f m, %d "
                          "waypoints, %ld cells expanded\n",
                          opt.goal_query, Xy(n.goal_m), opt.goal_standoff_m, n.path_length_m,
                          n.path_waypoints, n.expanded_cells);
    absl::StrAppendFormat(
        &s,
        "              %s after %.1f m / %.0f s (sim); tracked pose error RMSE %.3f m, "
        "max %.3f m, final %.3f m\n",
        n.reached ? "arrived" : "NOT arrived", n.driven_m, n.drive_s, n.track_rmse_m,
        n.track_max_error_m, n.final_error_m);
    absl::StrAppendFormat(
        &s,
        "              final position %s: %.3f m from the goal, %.3f m from the goal in "
        "front of the true door, %.3f m from the true door centre\n",
        Xy({n.final_truth.x_m, n.final_truth.y_m}), n.final_to_goal_m, n.final_to_true_goal_m,
        n.final_to_true_door_m);
  }
  absl::StrAppendFormat(&s, "wall time:    %.1f s\n", r.wall_s);
  return s;
}

}  // namespace signmap::demo_robot
