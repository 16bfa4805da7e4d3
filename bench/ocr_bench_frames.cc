#include "bench/ocr_bench_frames.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/camera.h"
#include "libs/sim/viewpoints.h"

namespace signmap::bench {
namespace {

template <typename T>
T OrDie(absl::StatusOr<T> v) {
  if (!v.ok()) {
    std::cerr << v.status() << "\n";
    std::exit(1);
  }
  return std::move(*v);
}

}  // namespace

std::vector<Frame> RenderDoorAreaFrames(int views_per_door, int max_frames, int jpeg_quality,
                                        int64_t seed) {
  const sim::World world = OrDie(sim::BuiltinWorld("hotel5"));
  std::vector<std::unique_ptr<sim::CameraRenderer>> renderers;
  for (sim::Difficulty d : {sim::Difficulty::kEasy, sim::Difficulty::kMedium}) {
    sim::CameraOptions options;
    options.difficulty = d;
    options.seed = static_cast<uint64_t>(seed);
    renderers.push_back(OrDie(sim::CameraRenderer::Create(world, options)));
  }
  std::mt19937_64 rng(static_cast<uint64_t>(seed));
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  std::vector<Frame> frames;
  uint64_t frame_index = 0;
  int dropped = 0;
  for (int view = 0; view < views_per_door; ++view) {  // views outer: a cut keeps every door
    for (size_t k = 0; k < world.doors.size(); ++k) {
      const sim::Door& door = world.doors[k];
      if (!door.plate || door.plate->lines.empty()) continue;
      const sim::CameraRenderer& renderer = *renderers[(k + view) % renderers.size()];
      const Eigen::Vector2d plate = sim::PlateCenter(door, *door.plate);
      bool kept = false;
      for (int attempt = 0; attempt < 20 && !kept; ++attempt) {
        sim::CameraMount mount;
        auto vp = sim::ViewpointForPlate(world, door.id, mount, uniform(0.55, 0.9));
        if (!vp.ok()) break;
        signmap::Pose2D base = vp->T_map_base;
        if (uniform(0, 1) < 0.5)
          base.yaw_rad = signmap::Pose2D::NormalizeAngle(base.yaw_rad + M_PI);
        const double along_m = uniform(-0.35, 0.35);
        base.x_m += along_m * std::cos(base.yaw_rad);
        base.y_m += along_m * std::sin(base.yaw_rad);
        mount.pan_rad = sim::PanToward(base, mount, plate) + uniform(-0.1, 0.1);
        const Eigen::Vector2d cam = base.Apply({mount.x_m, mount.y_m});
        mount.tilt_rad =
            std::atan2(door.plate->center_height_m - mount.height_m, (plate - cam).norm()) +
            uniform(-0.03, 0.03);
        sim::RenderedView rendered = renderer.Render(base, mount, frame_index);
        for (const sim::VisibleText& t : rendered.texts) {
          if (t.source != sim::VisibleText::Source::kPlate || t.index != static_cast<int>(k)) {
            continue;
          }
          bool inside = t.visible_fraction >= 0.9 && t.corners_px.size() == 4;
          for (const cv::Point2f& p : t.corners_px) {
            inside = inside && p.x >= 8 && p.y >= 8 && p.x <= rendered.bgr.cols - 8 &&
                     p.y <= rendered.bgr.rows - 8;
          }
          if (!inside) break;
          std::vector<uchar> jpeg;
          cv::imencode(".jpg", rendered.bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
          frames.push_back({std::string(jpeg.begin(), jpeg.end()), door.plate->lines.front()});
          kept = true;
        }
        ++frame_index;
      }
      if (!kept) ++dropped;
      if (max_frames > 0 && static_cast<int>(frames.size()) >= max_frames) return frames;
    }
  }
  if (dropped > 0) std::cerr << "note: " << dropped << " door views found no clear viewpoint\n";
  return frames;
}

}  // namespace signmap::bench
