#include "clients/cli/sim_commands.h"

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "clients/cli/args.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"
#include "libs/sim/laser.h"
#include "libs/sim/recorder.h"
#include "libs/sim/scan_plot.h"
#include "libs/sim/viewpoints.h"
#include "libs/sim/world_yaml.h"

namespace signmap::cli {
namespace {

namespace fs = std::filesystem;
using sim::World;

// Prints "signmap sim <cmd>: <msg>" and the command's usage; returns kExitUsage.
int UsageError(std::ostream& err, const std::string& cmd, const std::string& msg) {
  err << "signmap sim " << cmd << ": " << msg << "\n\n" << SimUsage();
  return kExitUsage;
}

int Failure(std::ostream& err, const std::string& cmd, const absl::Status& s) {
  err << "signmap sim " << cmd << ": " << s.message() << "\n";
  return kExitError;
}

absl::StatusOr<Pose2D> ParsePose(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  double v[3];
  bool ok = parts.size() == 3;
  for (size_t i = 0; ok && i < 3; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(parts[i].c_str(), &end);
    ok = !parts[i].empty() && *end == '\0' && std::isfinite(v[i]);
  }
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat("--pose: expected X,Y,YAW (metres, metres, radians), got \"", text, "\""));
  }
  return Pose2D{v[0], v[1], Pose2D::NormalizeAngle(v[2])};
}

int CmdList(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv, {}, {});
  if (!args.ok()) return UsageError(err, "list", std::string(args.status().message()));
  for (const std::string& name : sim::BuiltinWorldNames()) {
    const World w = sim::BuiltinWorld(name).value();
    out << absl::StrFormat("%-8s %s\n", name, w.description);
  }
  return kExitOk;
}

int CmdWorld(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv, {"world", "out"}, {});
  if (!args.ok()) return UsageError(err, "world", std::string(args.status().message()));
  auto name = args->Required("world");
  if (!name.ok()) return UsageError(err, "world", std::string(name.status().message()));
  auto world = sim::LoadWorld(*name);
  if (!world.ok()) return Failure(err, "world", world.status());
  if (auto path = args->Get("out")) {
    if (absl::Status s = sim::WriteWorldYamlFile(*world, *path); !s.ok())
      return Failure(err, "world", s);
    err << "wrote " << *path << "\n";
  } else {
    out << sim::WorldToYaml(*world);
  }
  return kExitOk;
}

absl::Status WritePng(const std::string& path, const cv::Mat& img) {
  try {
    if (!cv::imwrite(path, img)) return absl::InternalError(absl::StrCat("cannot write ", path));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("cannot write ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

int CmdRender(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args =
      Args::Parse(argv, {"world", "pose", "door", "difficulty", "out", "seed"}, {"face-door", "depth"});
  if (!args.ok()) return UsageError(err, "render", std::string(args.status().message()));
  auto name = args->Required("world");
  auto out_dir = args->Required("out");
  for (const absl::Status& s : {name.status(), out_dir.status()}) {
    if (!s.ok()) return UsageError(err, "render", std::string(s.message()));
  }
  const std::string door_id = args->GetOr("door", "");
  if (door_id.empty() == !args->Has("pose")) {
    return UsageError(err, "render", "give exactly one of --pose X,Y,YAW and --door ID");
  }
  auto world = sim::LoadWorld(*name);
  if (!world.ok()) return Failure(err, "render", world.status());
  sim::CameraMount mount;
  absl::StatusOr<Pose2D> pose;
  if (!door_id.empty()) {
    auto view = sim::ViewpointForPlate(*world, door_id, mount);
    if (!view.ok()) return Failure(err, "render", view.status());
    pose = view->T_map_base;
    mount.pan_rad = view->pan_rad;
    mount.tilt_rad = view->tilt_rad;
    out << absl::StrFormat("in front of door %s: pose %.3f,%.3f,%.4f, pan %.1f deg, tilt %.1f deg\n",
                           door_id, pose->x_m, pose->y_m, pose->yaw_rad, mount.pan_rad * 180 / M_PI,
                           mount.tilt_rad * 180 / M_PI);
  } else {
    pose = ParsePose(*args->Required("pose"));
    if (!pose.ok()) return UsageError(err, "render", std::string(pose.status().message()));
  }
  auto difficulty = sim::ParseDifficulty(args->GetOr("difficulty", "easy"));
  if (!difficulty.ok())
    return UsageError(err, "render", std::string(difficulty.status().message()));
  auto seed = args->Integer("seed", 1);
  if (!seed.ok() || *seed < 0) return UsageError(err, "render", "--seed: expected an integer >= 0");
  if (!sim::IsFree(*world, {pose->x_m, pose->y_m})) {
    return UsageError(err, "render",
                      absl::StrFormat("--pose: (%g, %g) is not in the free space of world \"%s\"",
                                      pose->x_m, pose->y_m, world->name));
  }
  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec) return Failure(err, "render", absl::PermissionDeniedError("cannot create " + *out_dir));

  // Laser.
  sim::LaserOptions laser_opt;
  laser_opt.seed = static_cast<uint64_t>(*seed);
  auto laser = sim::LaserSimulator::Create(*world, laser_opt);
  if (!laser.ok()) return Failure(err, "render", laser.status());
  const LaserScan scan = laser->Scan(*pose, 0.0, 0);
  sim::ScanPlotOptions plot;
  plot.T_base_laser = laser_opt.mount;
  plot.title = absl::StrFormat("%s  pose (%.2f, %.2f, %.1f deg)  laser frame", world->name,
                               pose->x_m, pose->y_m, pose->yaw_rad * 180 / M_PI);
  const std::string laser_png = (fs::path(*out_dir) / "laser.png").string();
  if (absl::Status s = WritePng(laser_png, sim::PlotScan(scan, plot)); !s.ok())
    return Failure(err, "render", s);
  out << "wrote " << laser_png << "\n";

  // Camera.
  if (args->Has("face-door") && door_id.empty()) {
    const sim::FacingDoor f = sim::PanTowardNearestPlate(*world, *pose, mount);
    if (f.door_index < 0)
      return Failure(err, "render",
                     absl::FailedPreconditionError("--face-door: the world has no plates"));
    mount.pan_rad = f.pan_rad;
    out << absl::StrFormat("facing door %s (pan %.1f deg)\n", world->doors[f.door_index].id,
                           f.pan_rad * 180 / M_PI);
  }
  sim::CameraOptions cam_opt;
  cam_opt.difficulty = *difficulty;
  cam_opt.render_depth = args->Has("depth");
  cam_opt.seed = static_cast<uint64_t>(*seed);
  auto camera = sim::CameraRenderer::Create(*world, cam_opt);
  if (!camera.ok()) return Failure(err, "render", camera.status());
  const sim::RenderedView view = (*camera)->Render(*pose, mount, 0);
  const std::string camera_png = (fs::path(*out_dir) / "camera.png").string();
  if (absl::Status s = WritePng(camera_png, view.bgr); !s.ok()) return Failure(err, "render", s);
  out << "wrote " << camera_png << "\n";
  if (cam_opt.render_depth && !view.depth_m.empty()) {
    cv::Mat d16;
    view.depth_m.convertTo(d16, CV_16U, 5000.0);
    const std::string depth_png = (fs::path(*out_dir) / "depth.png").string();
    if (absl::Status s = WritePng(depth_png, d16); !s.ok()) return Failure(err, "render", s);
    out << "wrote " << depth_png << " (16-bit, depth [m] x 5000)\n";
  }
  for (const sim::VisibleText& t : view.texts) {
    const bool plate = t.source == sim::VisibleText::Source::kPlate;
    out << absl::StrFormat("in view: %s %s \"%s\" at %.2f m, %.0f%% visible\n",
                           plate ? "plate" : "sign",
                           plate ? world->doors[t.index].id : world->signs[t.index].id,
                           absl::StrJoin(t.lines, " / "), t.distance_m, 100 * t.visible_fraction);
  }
  return kExitOk;
}

// A one-line progress bar redrawn with '\r'.
class ProgressBar {
 public:
  explicit ProgressBar(std::ostream& os) : os_(os) {}
  void Update(int done, int total) {
    const int pct = total > 0 ? std::min(100, 100 * done / total) : 0;
    if (pct == last_pct_) return;
    last_pct_ = pct;
    constexpr int kWidth = 40;
    const int fill = pct * kWidth / 100;
    os_ << "\r[" << std::string(fill, '#') << std::string(kWidth - fill, '.') << "] "
        << absl::StrFormat("%3d%%  frame %d/~%d", pct, done, total) << std::flush;
  }
  // Redraws the bar as complete (the total was an estimate) and ends the line.
  void Finish(int done) {
    if (last_pct_ >= 0) {
      last_pct_ = -1;
      Update(done, done);
      os_ << "\n";
    }
  }

 private:
  std::ostream& os_;
  int last_pct_ = -1;
};

int CmdDrive(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv, {"world", "out", "seed", "difficulty", "rate_hz", "max_frames"},
                          {"depth", "no-images", "quiet"});
  if (!args.ok()) return UsageError(err, "drive", std::string(args.status().message()));
  auto name = args->Required("world");
  auto out_dir = args->Required("out");
  for (const absl::Status& s : {name.status(), out_dir.status()}) {
    if (!s.ok()) return UsageError(err, "drive", std::string(s.message()));
  }
  auto seed = args->Integer("seed", 1);
  auto rate = args->Double("rate_hz", 10.0);
  auto max_frames = args->Integer("max_frames", 0);
  auto difficulty = sim::ParseDifficulty(args->GetOr("difficulty", "easy"));
  for (const absl::Status& s :
       {seed.status(), rate.status(), max_frames.status(), difficulty.status()}) {
    if (!s.ok()) return UsageError(err, "drive", std::string(s.message()));
  }
  if (*seed < 0) return UsageError(err, "drive", "--seed: expected an integer >= 0");
  if (!(*rate > 0 && *rate <= 100))
    return UsageError(err, "drive", "--rate_hz: expected a number in (0, 100]");
  if (*max_frames < 0) return UsageError(err, "drive", "--max_frames: expected an integer >= 0");
  auto world = sim::LoadWorld(*name);
  if (!world.ok()) return Failure(err, "drive", world.status());

  sim::RecorderOptions opt;
  opt.out_dir = *out_dir;
  opt.seed = static_cast<uint64_t>(*seed);
  opt.difficulty = *difficulty;
  opt.rate_hz = *rate;
  opt.control_rate_hz = std::max(50.0, *rate);
  opt.max_frames = static_cast<int>(*max_frames);
  opt.write_images = !args->Has("no-images");
  opt.write_depth = args->Has("depth");
  ProgressBar bar(err);
  if (!args->Has("quiet")) opt.progress = [&bar](int done, int total) { bar.Update(done, total); };
  auto summary = sim::RecordDataset(*world, opt);
  if (!args->Has("quiet")) bar.Finish(summary.ok() ? summary->frames : 0);
  if (!summary.ok()) return Failure(err, "drive", summary.status());
  out << absl::StrFormat(
      "%s: %d frames, %.1f s, %.1f m driven%s%s -> %s\n", world->name, summary->frames,
      summary->duration_s, summary->distance_m,
      summary->tour_completed ? ", tour completed" : ", stopped before the end of the tour",
      summary->images_written ? ", with images" : ", no images", *out_dir);
  if (summary->collision_steps > 0) {
    err << "warning: the robot touched a wall in " << summary->collision_steps
        << " control steps\n";
  }
  return kExitOk;
}

}  // namespace

std::string SimUsage() {
  return "signmap sim commands:\n"
         "  list                                   the built-in worlds\n"
         "  world  --world W [--out FILE]          write world W as YAML (stdout by default)\n"
         "  render --world W (--pose X,Y,YAW | --door ID) --out DIR [--face-door] [--difficulty D] [--seed S] "
         "[--depth]\n"
         "                                         DIR/camera.png and DIR/laser.png at a pose\n"
         "                                         (metres, metres, radians; map frame)\n"
         "  drive  --world W --out DIR [--seed S] [--difficulty D] [--rate_hz 10] [--max_frames "
         "N]\n"
         "         [--depth] [--no-images] [--quiet]\n"
         "                                         record a TUM-style data set along W's tour\n"
         "W is a built-in world name (see `signmap sim list`) or a path to a .yaml world file;\n"
         "D is clean, easy (default), medium or hard.\n"
         "Exit codes: 0 success, 1 failure, 2 usage error.\n";
}

int RunSim(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    err << "signmap sim: missing command\n\n" << SimUsage();
    return kExitUsage;
  }
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (cmd == "list") return CmdList(rest, out, err);
  if (cmd == "world") return CmdWorld(rest, out, err);
  if (cmd == "render") return CmdRender(rest, out, err);
  if (cmd == "drive") return CmdDrive(rest, out, err);
  if (cmd == "help" || cmd == "--help") {
    out << SimUsage();
    return kExitOk;
  }
  err << "signmap sim: unknown command \"" << cmd << "\"\n\n" << SimUsage();
  return kExitUsage;
}

}  // namespace signmap::cli
