// signmap-laser-maps --data DIR --out DIR [--resolution M] [--door-depth M]
//                    [--slam-fraction F] [--clear-no-return-m M]
//
// For the CARMEN logs ACES, MIT Infinite Corridor and Freiburg 079 (DIR is
// data/carmen_corrected or the data folder holding it): builds the occupancy
// grid with the logs' corrected poses (written as <log>.png and map_server
// <log>.pgm + <log>.yaml), runs the corridor features and door tracker on
// every scan, runs LaserSlam2D from the raw odometry increments and compares
// it with the corrected poses, and writes laser_maps.md with the figures.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "libs/datasets/carmen_log.h"
#include "libs/datasets/occupancy_map_io.h"
#include "libs/laser/corridor_tracker.h"
#include "libs/laser/laser_slam_2d.h"
#include "libs/laser/occupancy_grid_mapper.h"

namespace {

namespace fs = std::filesystem;
using signmap::Pose2D;
using namespace signmap::laser;

struct LogSpec {
  const char* name;  // output stem
  const char* file;
};
constexpr LogSpec kLogs[] = {{"aces", "aces-corrected.log.gz"},
                             {"infinite-corridor", "infinite-corridor-corrected.log.gz"},
                             {"fr079", "freiburg-079-corrected.log.gz"}};

struct Row {
  std::string name;
  size_t scans = 0;
  int beams = 0;
  double fov_deg = 0;
  std::map<PlaceClass, int> place, paper;
  int door_events = 0;
  double mean_width_m = 0;
  double ms_features = 0, ms_grid = 0, ms_slam = 0;
  double slam_rmse_m = 0, odom_rmse_m = 0;
  int grid_w = 0, grid_h = 0;
};

double Ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

int Run(const std::string& data, const std::string& out, double resolution, double door_depth,
        double slam_fraction, double clear_no_return_m) {
  fs::path dir = data;
  if (fs::is_directory(dir / "carmen_corrected")) dir /= "carmen_corrected";
  if (!fs::is_directory(dir)) {
    std::printf("signmap-laser-maps: data folder %s is absent; nothing to do (skipped)\n",
                data.c_str());
    return 0;
  }
  fs::create_directories(out);
  std::vector<Row> rows;
  for (const LogSpec& spec : kLogs) {
    const fs::path path = dir / spec.file;
    absl::StatusOr<signmap::datasets::CarmenLog> log =
        signmap::datasets::ReadCarmenLog(path.string());
    if (!log.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), std::string(log.status().message()).c_str());
      return 1;
    }
    Row row;
    row.name = spec.name;
    row.scans = log->scans.size();
    if (row.scans == 0) continue;
    const signmap::LaserScan& first = log->scans[0].scan;
    row.beams = static_cast<int>(first.ranges_m.size());
    row.fov_deg = first.ranges_m.size() * first.angle_increment_rad * 180 / M_PI;

    CorridorTrackerOptions topt;
    topt.features.expected_door_depth_m = door_depth;
    CorridorTracker tracker = CorridorTracker::Create(topt).value();
    OccupancyGridMapperOptions gopt;
    gopt.resolution_m = resolution;
    gopt.max_clear_range_m = clear_no_return_m;
    OccupancyGridMapper mapper = OccupancyGridMapper::Create(gopt).value();
    std::chrono::steady_clock::duration t_feat{}, t_grid{};
    double width_sum = 0;
    int width_n = 0;
    for (const signmap::datasets::CarmenScan& s : log->scans) {
      auto t0 = std::chrono::steady_clock::now();
      absl::StatusOr<CorridorTrackerUpdate> u = tracker.Update(s.scan, s.pose_world_base);
      auto t1 = std::chrono::steady_clock::now();
      absl::Status st = mapper.InsertScan(s.scan, s.pose_world_base);
      auto t2 = std::chrono::steady_clock::now();
      t_feat += t1 - t0;
      t_grid += t2 - t1;
      if (!st.ok()) {
        std::fprintf(stderr, "%s line %d: %s\n", spec.file, s.line,
                     std::string(st.message()).c_str());
        return 1;
      }
      if (!u.ok()) continue;  // a bad scan: counted nowhere
      row.place[u->features.place]++;
      row.paper[u->features.paper_place]++;
      row.door_events += static_cast<int>(u->events.size());
      if (u->features.has_corridor) width_sum += u->features.width_m, ++width_n;
    }
    row.door_events += static_cast<int>(tracker.Flush().size());
    row.mean_width_m = width_n ? width_sum / width_n : 0;
    row.ms_features = Ms(t_feat) / row.scans;
    row.ms_grid = Ms(t_grid) / row.scans;

    // Laser SLAM from raw odometry, against the corrected poses (a reference,
    // not ground truth): the first slam_fraction of the log.
    const std::vector<Pose2D> inc = signmap::datasets::OdometryIncrements(*log);
    LaserSlam2DOptions sopt;
    sopt.grid.resolution_m = resolution;
    sopt.grid.max_clear_range_m = clear_no_return_m;
    sopt.max_match_range_m = 20.0;
    sopt.field_radius_m = 22.0;
    auto slam = LaserSlam2D::Create(sopt).value();
    const size_t n_slam = std::max<size_t>(2, static_cast<size_t>(slam_fraction * row.scans));
    Pose2D odom = log->scans[0].pose_world_base;
    const Pose2D T0 = odom;
    double se_slam = 0, se_odom = 0;
    std::chrono::steady_clock::duration t_slam{};
    for (size_t i = 0; i < n_slam && i < row.scans; ++i) {
      if (i > 0) odom = odom * inc[i - 1];
      // SLAM's map frame is anchored at the first corrected pose.
      auto t0 = std::chrono::steady_clock::now();
      absl::StatusOr<signmap::laser::SlamUpdate> u =
          slam->AddScan(log->scans[i].scan, T0.Inverse() * odom);
      t_slam += std::chrono::steady_clock::now() - t0;
      if (!u.ok()) continue;
      const Pose2D est = T0 * u->T_map_base, ref = log->scans[i].pose_world_base;
      se_slam += std::pow(est.x_m - ref.x_m, 2) + std::pow(est.y_m - ref.y_m, 2);
      se_odom += std::pow(odom.x_m - ref.x_m, 2) + std::pow(odom.y_m - ref.y_m, 2);
    }
    const size_t used = std::min(n_slam, row.scans);
    row.slam_rmse_m = std::sqrt(se_slam / used);
    row.odom_rmse_m = std::sqrt(se_odom / used);
    row.ms_slam = Ms(t_slam) / used;

    const signmap::datasets::OccupancyGrid grid = mapper.ToOccupancyGrid();
    row.grid_w = grid.width;
    row.grid_h = grid.height;
    const std::string stem = (fs::path(out) / spec.name).string();
    cv::imwrite(stem + ".png", RenderOccupancyGrid(grid));
    if (absl::Status st = signmap::datasets::WriteMapServerMap(grid, stem + ".yaml"); !st.ok()) {
      std::fprintf(stderr, "%s\n", std::string(st.message()).c_str());
      return 1;
    }
    std::printf("%s: %zu scans, grid %dx%d, %s.png/.pgm/.yaml\n", spec.name, row.scans, grid.width,
                grid.height, stem.c_str());
    rows.push_back(row);
  }

  std::string md = absl::StrFormat(
      "# Laser maps of the CARMEN logs\n\nGrids at %.3f m/cell built with the logs' corrected "
      "poses (PNG: black occupied, white free, grey unknown); no-return beams clear %.1f m (0 = "
      "off). Door depth d_door = %.2f m. Times per scan on this machine (one core, shared).\n\n"
      "| log | scans | beams / FOV | middle | door area | end | junction | open | paper "
      "middle / end / unknown | door events | mean w [m] | features ms | grid ms | SLAM ms | "
      "SLAM vs corrected RMSE [m] (odometry) | grid |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      resolution, clear_no_return_m, door_depth);
  for (const Row& r : rows) {
    auto get = [](const std::map<PlaceClass, int>& m, PlaceClass c) {
      auto it = m.find(c);
      return it == m.end() ? 0 : it->second;
    };
    md += absl::StrFormat(
        "| %s | %d | %d / %.0f° | %d | %d | %d | %d | %d | %d / %d / %d | %d | %.2f | %.3f | %.3f "
        "| %.2f | %.2f (%.2f) over %.0f%% | %dx%d |\n",
        r.name, r.scans, r.beams, r.fov_deg, get(r.place, PlaceClass::kCorridorMiddle),
        get(r.place, PlaceClass::kDoorArea), get(r.place, PlaceClass::kCorridorEnd),
        get(r.place, PlaceClass::kJunction), get(r.place, PlaceClass::kOpenArea),
        get(r.paper, PlaceClass::kCorridorMiddle), get(r.paper, PlaceClass::kCorridorEnd),
        get(r.paper, PlaceClass::kUnknown), r.door_events, r.mean_width_m, r.ms_features, r.ms_grid,
        r.ms_slam, r.slam_rmse_m, r.odom_rmse_m, 100 * slam_fraction, r.grid_w, r.grid_h);
  }
  md +=
      "\nThe paper's rule needs a 360° scan: with a 180° FOV only the region ahead is seen, so "
      "it can only say \"end\" or \"unknown\".\n";
  std::ofstream(fs::path(out) / "laser_maps.md") << md;
  std::printf("%s", md.c_str());
  return 0;
}

int Usage() {
  std::fprintf(stderr,
               "usage: signmap-laser-maps --data DIR --out DIR [--resolution 0.05] "
               "[--door-depth 0.15] [--slam-fraction 1.0] [--clear-no-return-m 0]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> flags;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0) return Usage();
    a = a.substr(2);
    const size_t eq = a.find('=');
    if (eq != std::string::npos) {
      flags[a.substr(0, eq)] = a.substr(eq + 1);
    } else if (i + 1 < argc) {
      flags[a] = argv[++i];
    } else {
      return Usage();
    }
  }
  if (!flags.count("data") || !flags.count("out")) return Usage();
  try {
    const double res = flags.count("resolution") ? std::stod(flags["resolution"]) : 0.05;
    const double depth = flags.count("door-depth") ? std::stod(flags["door-depth"]) : 0.15;
    const double frac = flags.count("slam-fraction") ? std::stod(flags["slam-fraction"]) : 1.0;
    // No-return beams do not clear by default here: the SICK logs report "no
    // return" through glass and on dark surfaces too, which clears a halo of
    // tens of metres around the building (seen on fr079 with 30 m).
    const double clear =
        flags.count("clear-no-return-m") ? std::stod(flags["clear-no-return-m"]) : 0.0;
    if (!(res > 0) || !(depth > 0) || !(frac > 0 && frac <= 1) || !(clear >= 0)) return Usage();
    return Run(flags["data"], flags["out"], res, depth, frac, clear);
  } catch (const std::exception&) {
    return Usage();
  }
}
