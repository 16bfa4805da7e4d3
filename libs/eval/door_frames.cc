#include "libs/eval/door_frames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <mutex>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/text_texture.h"
#include "libs/sim/viewpoints.h"

namespace signmap::eval {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
// The renderer draws plate textures at this density, capped at 1024 px per
// side (camera_scene.h SceneOptions::text_px_per_m, camera_scene.cc).
constexpr double kTextPxPerM = 2400.0;

uint64_t Mix(uint64_t h, uint64_t v) {
  // splitmix64 step over the combined value.
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  h += 0x9e3779b97f4a7c15ULL;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}

uint64_t HashString(uint64_t h, const std::string& s) {
  for (unsigned char c : s) h = Mix(h, c);
  return Mix(h, s.size());
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

bool CornersInside(const std::vector<cv::Point2f>& corners, cv::Size size, double margin) {
  if (corners.size() != 4) return false;
  for (const cv::Point2f& p : corners) {
    if (!(p.x >= margin && p.y >= margin && p.x <= size.width - margin &&
          p.y <= size.height - margin)) {
      return false;
    }
  }
  return true;
}

const sim::VisibleText* FindPlate(const sim::RenderedView& view, int door_index) {
  for (const sim::VisibleText& t : view.texts) {
    if (t.source == sim::VisibleText::Source::kPlate && t.index == door_index) return &t;
  }
  return nullptr;
}

double QuadHeight(const Quad& q) {
  return 0.5 * (cv::norm(q[3] - q[0]) + cv::norm(q[2] - q[1]));
}

}  // namespace

const char* DifficultyName(sim::Difficulty d) {
  switch (d) {
    case sim::Difficulty::kClean:
      return "clean";
    case sim::Difficulty::kEasy:
      return "easy";
    case sim::Difficulty::kMedium:
      return "medium";
    case sim::Difficulty::kHard:
      return "hard";
  }
  return "?";
}

absl::StatusOr<std::vector<LineBox>> PlateLineLayout(const std::vector<std::string>& lines,
                                                     const sim::TextStyle& style, double width_m,
                                                     double height_m) {
  std::vector<std::string> text;
  for (const std::string& l : lines) {
    if (!l.empty()) text.push_back(l);
  }
  if (text.empty()) return std::vector<LineBox>{};
  static sim::FontLibrary* fonts = new sim::FontLibrary(sim::DefaultFontDirs());
  static std::mutex* mu = new std::mutex;
  std::lock_guard<std::mutex> lock(*mu);
  const double ppm = std::min(kTextPxPerM, 1024.0 / std::max(width_m, height_m));
  absl::StatusOr<cv::Mat> img = sim::MakeTextTexture(text, style, width_m, height_m, ppm, fonts);
  if (!img.ok()) return img.status();
  const int cols = img->cols, rows = img->rows;
  const int border = static_cast<int>(std::lround(std::max(0.0, style.border_m) * ppm));
  const int skip = border + 2;
  const cv::Vec3b bg(style.background.b, style.background.g, style.background.r);
  cv::Mat ink(rows, cols, CV_8U, cv::Scalar(0));
  for (int r = skip; r < rows - skip; ++r) {
    const cv::Vec3b* p = img->ptr<cv::Vec3b>(r);
    uint8_t* m = ink.ptr<uint8_t>(r);
    for (int c = skip; c < cols - skip; ++c) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(p[c][k]) - int(bg[k])));
      m[c] = d > 60 ? 1 : 0;
    }
  }
  // Row bands of ink; bands closer than 15 % of the tallest are one line
  // (the dot of an "i", accents).
  std::vector<std::pair<int, int>> bands;
  for (int r = 0; r < rows; ++r) {
    if (cv::countNonZero(ink.row(r)) == 0) continue;
    if (!bands.empty() && bands.back().second == r - 1) {
      bands.back().second = r;
    } else {
      bands.push_back({r, r});
    }
  }
  int tallest = 0;
  for (const auto& b : bands) tallest = std::max(tallest, b.second - b.first + 1);
  std::vector<std::pair<int, int>> merged;
  for (const auto& b : bands) {
    if (!merged.empty() && b.first - merged.back().second - 1 <= 0.15 * tallest) {
      merged.back().second = b.second;
    } else {
      merged.push_back(b);
    }
  }
  if (merged.size() != text.size()) {
    return absl::FailedPreconditionError(absl::StrCat("plate layout: ", merged.size(),
                                                      " ink bands for ", text.size(), " lines"));
  }
  std::vector<LineBox> out;
  for (const auto& b : merged) {
    const cv::Rect box = cv::boundingRect(ink.rowRange(b.first, b.second + 1));
    LineBox lb;
    lb.u0 = static_cast<double>(box.x) / cols;
    lb.u1 = static_cast<double>(box.x + box.width) / cols;
    lb.v0 = static_cast<double>(b.first) / rows;
    lb.v1 = static_cast<double>(b.second + 1) / rows;
    lb.aspect = static_cast<double>(rows) / cols;
    out.push_back(lb);
  }
  return out;
}

Quad LineQuadInImage(const std::vector<cv::Point2f>& plate_corners_px, const LineBox& box,
                     double pad_ratio) {
  const std::vector<cv::Point2f> unit = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const cv::Mat H = cv::getPerspectiveTransform(unit, plate_corners_px);
  const double dv = pad_ratio * (box.v1 - box.v0);
  const double du = dv * box.aspect;
  const double u0 = std::max(0.0, box.u0 - du), u1 = std::min(1.0, box.u1 + du);
  const double v0 = std::max(0.0, box.v0 - dv), v1 = std::min(1.0, box.v1 + dv);
  std::vector<cv::Point2f> src = {cv::Point2f(u0, v0), cv::Point2f(u1, v0), cv::Point2f(u1, v1),
                                  cv::Point2f(u0, v1)};
  std::vector<cv::Point2f> dst;
  cv::perspectiveTransform(src, dst, H);
  return {dst[0], dst[1], dst[2], dst[3]};
}

absl::Status DoorFrameOptions::Validate() const {
  auto bad = [](const char* field, const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
  };
  if (worlds.empty()) return bad("worlds", "at least one world is needed");
  if (difficulties.empty()) return bad("difficulties", "at least one level is needed");
  if (views_per_door < 1) return bad("views_per_door", "must be >= 1");
  if (max_frames < 0) return bad("max_frames", "must be >= 0");
  if (!(min_standoff_m > 0) || !(max_standoff_m >= min_standoff_m)) {
    return bad("min_standoff_m", "need 0 < min_standoff_m <= max_standoff_m");
  }
  if (!(max_view_angle_deg >= 0 && max_view_angle_deg < 80)) {
    return bad("max_view_angle_deg", "must be in [0, 80)");
  }
  if (!(pan_jitter_deg >= 0) || !(tilt_jitter_deg >= 0)) return bad("pan_jitter_deg", "must be >= 0");
  if (!(wall_clearance_m >= 0)) return bad("wall_clearance_m", "must be >= 0");
  if (!(min_visible_fraction >= 0 && min_visible_fraction <= 1)) {
    return bad("min_visible_fraction", "must be in [0, 1]");
  }
  if (max_attempts < 1) return bad("max_attempts", "must be >= 1");
  if (!(line_pad_ratio >= 0)) return bad("line_pad_ratio", "must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<DoorFrameGenerator>> DoorFrameGenerator::Create(
    const DoorFrameOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::unique_ptr<DoorFrameGenerator> g(new DoorFrameGenerator());
  g->options_ = options;
  for (const std::string& name : options.worlds) {
    absl::StatusOr<sim::World> w = sim::LoadWorld(name);
    if (!w.ok()) return w.status();
    g->worlds_.push_back(std::move(*w));
  }
  g->renderers_.resize(g->worlds_.size());
  g->layouts_.resize(g->worlds_.size());
  for (size_t wi = 0; wi < g->worlds_.size(); ++wi) {
    const sim::World& world = g->worlds_[wi];
    for (sim::Difficulty d : options.difficulties) {
      sim::CameraOptions co;
      co.difficulty = d;
      co.seed = options.seed;
      absl::StatusOr<std::unique_ptr<sim::CameraRenderer>> r = sim::CameraRenderer::Create(world, co);
      if (!r.ok()) return r.status();
      g->renderers_[wi].push_back(std::move(*r));
    }
    // Line layouts of every plate and sign (a failed layout leaves no line
    // quads for that text; detection then uses its plate quad only).
    for (size_t i = 0; i < world.doors.size(); ++i) {
      if (!world.doors[i].plate) continue;
      const sim::Plate& p = *world.doors[i].plate;
      absl::StatusOr<std::vector<LineBox>> l = PlateLineLayout(p.lines, p.style, p.width_m, p.height_m);
      g->layouts_[wi][{0, static_cast<int>(i)}] = l.ok() ? *l : std::vector<LineBox>{};
    }
    for (size_t i = 0; i < world.signs.size(); ++i) {
      const sim::Sign& s = world.signs[i];
      absl::StatusOr<std::vector<LineBox>> l = PlateLineLayout(s.lines, s.style, s.width_m, s.height_m);
      g->layouts_[wi][{1, static_cast<int>(i)}] = l.ok() ? *l : std::vector<LineBox>{};
    }
  }

  // Frame order: round outer, then plated door k, then world.
  std::vector<std::vector<int>> plated(g->worlds_.size());
  for (size_t wi = 0; wi < g->worlds_.size(); ++wi) {
    for (size_t i = 0; i < g->worlds_[wi].doors.size(); ++i) {
      if (g->worlds_[wi].doors[i].plate) plated[wi].push_back(static_cast<int>(i));
    }
  }
  const int n_diff = static_cast<int>(options.difficulties.size());
  size_t most = 0;
  for (const auto& p : plated) most = std::max(most, p.size());
  for (int v = 0; v < options.views_per_door; ++v) {
    for (size_t k = 0; k < most; ++k) {
      for (size_t wi = 0; wi < g->worlds_.size(); ++wi) {
        if (k >= plated[wi].size()) continue;
        if (options.max_frames > 0 && static_cast<int>(g->specs_.size()) >= options.max_frames) {
          break;
        }
        const sim::World& world = g->worlds_[wi];
        const int di = plated[wi][k];
        const sim::Door& door = world.doors[di];
        const sim::Plate& plate = *door.plate;
        DoorFrameSpec spec;
        spec.frame_index = static_cast<int>(g->specs_.size());
        spec.world = world.name;
        spec.world_index = static_cast<int>(wi);
        spec.door_id = door.id;
        spec.door_index = di;
        spec.view = v;
        const int level = static_cast<int>((k + v) % n_diff);
        spec.difficulty = options.difficulties[level];
        const sim::CameraRenderer& renderer = *g->renderers_[wi][level];

        const Eigen::Vector2d n = door.normal;
        const Eigen::Vector2d t = sim::WallTangent(n);
        const Eigen::Vector2d pc = sim::PlateCenter(door, plate);
        double free_m = 0.0;
        while (free_m < 20.0 && sim::IsFree(world, pc + (free_m + 0.01) * n)) free_m += 0.01;
        std::mt19937_64 rng(HashString(Mix(HashString(Mix(options.seed, 0x5eed), world.name), v),
                                       door.id));
        bool accepted = false;
        for (int attempt = 1; attempt <= options.max_attempts && !accepted; ++attempt) {
          const double s = Uniform(rng, options.min_standoff_m, options.max_standoff_m);
          const double a = Uniform(rng, -options.max_view_angle_deg, options.max_view_angle_deg) *
                           kDegToRad;
          const bool forward = Uniform(rng, 0.0, 1.0) < 0.5;
          const double pan_j = Uniform(rng, -options.pan_jitter_deg, options.pan_jitter_deg);
          const double tilt_j = Uniform(rng, -options.tilt_jitter_deg, options.tilt_jitter_deg);
          const double dn = s * std::cos(a), dl = s * std::sin(a);
          if (dn > free_m - options.wall_clearance_m) continue;
          const Eigen::Vector2d cam = pc + dn * n + dl * t;
          const Eigen::Vector2d heading = forward ? t : Eigen::Vector2d(-t);
          const double yaw = std::atan2(heading.y(), heading.x());
          const Eigen::Vector2d left(-heading.y(), heading.x());
          const Eigen::Vector2d base = cam - options.mount.x_m * heading - options.mount.y_m * left;
          if (!sim::IsFree(world, cam) || !sim::IsFree(world, base)) continue;
          spec.T_map_base = {base.x(), base.y(), yaw};
          spec.mount = options.mount;
          spec.mount.pan_rad = sim::PanToward(spec.T_map_base, options.mount, pc) + pan_j * kDegToRad;
          spec.mount.tilt_rad =
              std::atan2(plate.center_height_m - options.mount.height_m, s) + tilt_j * kDegToRad;
          spec.standoff_m = s;
          spec.view_angle_deg = a / kDegToRad;
          spec.attempts = attempt;
          const sim::RenderedView view =
              renderer.Render(spec.T_map_base, spec.mount, static_cast<uint64_t>(spec.frame_index));
          const sim::VisibleText* target = FindPlate(view, di);
          if (target == nullptr || target->visible_fraction < options.min_visible_fraction) continue;
          if (!CornersInside(target->corners_px, view.bgr.size(), options.min_corner_margin_px)) {
            continue;
          }
          accepted = true;
        }
        if (!accepted) {
          return absl::InternalError(absl::StrCat("no acceptable viewpoint for door ", door.id,
                                                  " of ", world.name, " (round ", v, ") after ",
                                                  options.max_attempts, " draws"));
        }
        g->specs_.push_back(spec);
      }
    }
  }
  return g;
}

absl::StatusOr<DoorFrame> DoorFrameGenerator::Render(int i) const {
  if (i < 0 || i >= size()) {
    return absl::OutOfRangeError(absl::StrCat("frame ", i, " of ", size()));
  }
  return RenderSpec(specs_[i]);
}

absl::StatusOr<DoorFrame> DoorFrameGenerator::RenderSpec(const DoorFrameSpec& spec) const {
  int level = 0;
  for (size_t l = 0; l < options_.difficulties.size(); ++l) {
    if (options_.difficulties[l] == spec.difficulty) level = static_cast<int>(l);
  }
  const sim::World& world = worlds_[spec.world_index];
  const sim::RenderedView view = renderers_[spec.world_index][level]->Render(
      spec.T_map_base, spec.mount, static_cast<uint64_t>(spec.frame_index));
  DoorFrame f;
  f.spec = spec;
  f.bgr = view.bgr;
  for (const sim::VisibleText& vt : view.texts) {
    if (vt.corners_px.size() != 4) continue;
    TextTruth t;
    t.source = vt.source;
    t.index = vt.index;
    const bool plate = vt.source == sim::VisibleText::Source::kPlate;
    t.id = plate ? world.doors[vt.index].id : world.signs[vt.index].id;
    for (const std::string& l : vt.lines) {
      if (!l.empty()) t.lines.push_back(l);
    }
    for (int k = 0; k < 4; ++k) t.plate_quad[k] = vt.corners_px[k];
    auto it = layouts_[spec.world_index].find({plate ? 0 : 1, vt.index});
    if (it != layouts_[spec.world_index].end() && it->second.size() == t.lines.size()) {
      for (const LineBox& b : it->second) {
        t.line_quads.push_back(LineQuadInImage(vt.corners_px, b, options_.line_pad_ratio));
      }
    }
    t.distance_m = vt.distance_m;
    t.visible_fraction = vt.visible_fraction;
    double min_line_h = 1e9;
    for (const Quad& q : t.line_quads) min_line_h = std::min(min_line_h, QuadHeight(q));
    if (t.line_quads.empty()) min_line_h = 0.5 * QuadHeight(t.plate_quad);
    t.care = vt.visible_fraction >= 0.5 && CornersInside(vt.corners_px, view.bgr.size(), 0.0) &&
             min_line_h >= 6.0;
    if (plate && vt.index == spec.door_index) f.target = static_cast<int>(f.texts.size());
    f.texts.push_back(std::move(t));
  }
  if (f.target < 0) {
    return absl::InternalError(absl::StrCat("frame ", spec.frame_index, ": door ", spec.door_id,
                                            " not in view"));
  }
  return f;
}

absl::Status WriteTextdetList(const DoorFrameGenerator& generator, const std::string& dir,
                              int* frames_written) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", dir, ": ", ec.message()));
  const std::string list_path = (std::filesystem::path(dir) / "list.txt").string();
  std::ofstream list(list_path);
  if (!list) return absl::InternalError(absl::StrCat("cannot write ", list_path));
  list << "# signmap eval textdet-list: simulator door-area frames (libs/eval/door_frames.h)\n"
          "# <image> then 8 numbers (TL, TR, BR, BL x y) per text-line quad, derived from the\n"
          "# plate corners and the plate layout (PlateLineLayout)\n";
  int written = 0;
  for (int i = 0; i < generator.size(); ++i) {
    absl::StatusOr<DoorFrame> f = generator.Render(i);
    if (!f.ok()) return f.status();
    const std::string name = absl::StrFormat("frame_%04d.png", i);
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (!cv::imwrite(path, f->bgr)) return absl::InternalError(absl::StrCat("cannot write ", path));
    list << name;
    for (const TextTruth& t : f->texts) {
      for (const Quad& q : t.line_quads) {
        for (const cv::Point2f& p : q) list << absl::StrFormat(" %.2f %.2f", p.x, p.y);
      }
    }
    list << "\n";
    ++written;
  }
  list.close();
  if (!list) return absl::InternalError(absl::StrCat("cannot write ", list_path));
  if (frames_written != nullptr) *frames_written = written;
  return absl::OkStatus();
}

}  // namespace signmap::eval
