// Scene construction: turns ComputeWalls() segments and the world's doors,
// plates and signs into textured quads. Wall textures are seeded from the
// world's texture seed and the wall's own coordinates, so editing one door
// does not repaint the rest of the building.
#include "libs/sim/camera_scene.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "libs/sim/text_texture.h"

namespace signmap::sim {
namespace {

constexpr double kTextOffsetM = 0.002;  // plates and signs stand off the wall by 2 mm
constexpr double kLightSpacingM = 2.4;

uint64_t QuantisedSeed(uint64_t seed, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  uint64_t h = seed;
  for (double v : {a.x(), a.y(), b.x(), b.y()}) {
    h = HashCombine(h, static_cast<uint64_t>(static_cast<int64_t>(std::llround(v * 1000.0))));
  }
  return h;
}

Eigen::Vector3d Up() { return Eigen::Vector3d::UnitZ(); }
Eigen::Vector3d Lift(const Eigen::Vector2d& p, double z = 0) { return {p.x(), p.y(), z}; }

// Orientation shading: light comes from the ceiling, so horizontal surfaces
// facing up are brightest; two wall orientations differ a little so corners read.
float ShadeFor(const Eigen::Vector3d& n) {
  if (n.z() > 0.5) return 1.0f;
  if (n.z() < -0.5) return 0.78f;
  return std::abs(n.x()) > 0.5 ? 0.86f : 0.8f;
}

int AddTexture(Scene* scene, const cv::Mat& img, bool wrap) {
  scene->textures.push_back(MipTexture::Build(img, wrap));
  return static_cast<int>(scene->textures.size()) - 1;
}

void SetPpm(const Scene& scene, Surface* s) {
  const MipTexture& t = scene.textures[s->texture];
  s->ppm_u = t.Width(0) / std::max(1e-9, s->u_len_m);
  s->ppm_v = t.Height(0) / std::max(1e-9, s->v_len_m);
}

Rgb PaintFor(uint64_t seed) {
  static const Rgb kPaints[] = {
      {226, 222, 210}, {214, 218, 212}, {232, 226, 205}, {205, 212, 218}, {222, 210, 196}};
  return kPaints[Mix64(seed) % 5];
}

// A vertical quad on the floor segment from p (left as seen from the front)
// to q, bottom z0, top z1, facing n.
Surface VerticalQuad(SurfaceRole role, const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                     double z0, double z1, const Eigen::Vector2d& n) {
  Surface s;
  s.role = role;
  s.origin = Lift(p, z0);
  s.u = Lift((q - p).normalized());
  s.v = Up();
  s.normal = Lift(n);
  s.u_len_m = (q - p).norm();
  s.v_len_m = z1 - z0;
  s.shade = ShadeFor(s.normal);
  return s;
}

void AddLights(const World& world, Scene* scene) {
  for (const Space& sp : world.spaces) {
    const Rect& r = sp.rect;
    const bool along_x = r.Width() >= r.Height();
    const double len = along_x ? r.Width() : r.Height();
    const double across = along_x ? r.Height() : r.Width();
    const int rows = sp.kind == SpaceKind::kCorridor
                         ? 1
                         : std::max(1, static_cast<int>(across / kLightSpacingM));
    const int n = std::max(1, static_cast<int>(std::floor(len / kLightSpacingM)));
    const double start = 0.5 * (len - (n - 1) * kLightSpacingM);
    for (int j = 0; j < rows; ++j) {
      const double c = (j + 0.5) * across / rows;
      for (int i = 0; i < n; ++i) {
        const double a = start + i * kLightSpacingM;
        scene->lights.push_back(along_x ? Eigen::Vector2d(r.x_min + a, r.y_min + c)
                                        : Eigen::Vector2d(r.x_min + c, r.y_min + a));
      }
    }
  }
}

void BuildLightMap(const World& world, Scene* scene) {
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const Space& s : world.spaces) {
    x0 = std::min(x0, s.rect.x_min), y0 = std::min(y0, s.rect.y_min);
    x1 = std::max(x1, s.rect.x_max), y1 = std::max(y1, s.rect.y_max);
  }
  LightMap& lm = scene->light_map;
  // Fine cells: the renderer looks the map up without interpolation. Large
  // floors get coarser cells to bound the memory (~16 MB).
  lm.cell_m = 0.05;
  while ((x1 - x0 + 2.0) * (y1 - y0 + 2.0) / (lm.cell_m * lm.cell_m) > 4e6) lm.cell_m *= 2;
  lm.x0 = x0 - 1.0, lm.y0 = y0 - 1.0;
  const int cols = static_cast<int>(std::ceil((x1 - x0 + 2.0) / lm.cell_m)) + 1;
  const int rows = static_cast<int>(std::ceil((y1 - y0 + 2.0) / lm.cell_m)) + 1;
  cv::Mat sum(rows, cols, CV_32F, cv::Scalar(0));
  const double sigma = 1.0, reach = 4.0;  // [m]
  const int rc = static_cast<int>(reach / lm.cell_m);
  for (const Eigen::Vector2d& l : scene->lights) {
    const int ci = static_cast<int>((l.x() - lm.x0) / lm.cell_m),
              cj = static_cast<int>((l.y() - lm.y0) / lm.cell_m);
    for (int j = std::max(0, cj - rc); j <= std::min(rows - 1, cj + rc); ++j) {
      float* row = sum.ptr<float>(j);
      const double dy = lm.y0 + (j + 0.5) * lm.cell_m - l.y();  // cell centres
      for (int i = std::max(0, ci - rc); i <= std::min(cols - 1, ci + rc); ++i) {
        const double dx = lm.x0 + (i + 0.5) * lm.cell_m - l.x();
        row[i] += static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)));
      }
    }
  }
  double max_v = 0;
  cv::minMaxLoc(sum, nullptr, &max_v);
  // Indirect light keeps dark spots from going black.
  lm.value = 0.25f + 0.75f * sum / std::max(1e-6, max_v);
  cv::min(lm.value, 1.0f, lm.value);
}

// Along-wall intervals (texture x, metres from the quad's origin) covered by
// plates and signs on the wall quad `s`.
std::vector<Interval> KeepClear(const World& world, const Surface& s) {
  std::vector<Interval> out;
  auto add = [&](const Eigen::Vector2d& centre, const Eigen::Vector2d& n, double width) {
    if ((Lift(n) - s.normal).norm() > 1e-6) return;
    const Eigen::Vector3d c = Lift(centre);
    if (std::abs((c - s.origin).dot(s.normal)) > 0.01) return;
    const double along = (c - s.origin).dot(s.u);
    out.push_back({along - 0.5 * width - 0.1, along + 0.5 * width + 0.1});
  };
  for (const Door& d : world.doors) {
    if (!d.plate) continue;
    const Eigen::Vector2d t(-d.normal.y(), d.normal.x());
    add(d.center + d.plate->offset_m * t, d.normal, d.plate->width_m);
    add(d.center, d.normal, d.width_m + 0.2);  // the architrave area around the opening
  }
  for (const Sign& g : world.signs) add(g.position, g.normal, g.width_m);
  return out;
}

absl::Status AddTextQuad(SurfaceRole role, int index, const Eigen::Vector2d& centre,
                         const Eigen::Vector2d& n, double centre_z, double width, double height,
                         const std::vector<std::string>& lines, const TextStyle& style,
                         const SceneOptions& options, FontLibrary* fonts, Scene* scene) {
  const Eigen::Vector2d t(-n.y(), n.x());  // the viewer's right
  const Eigen::Vector2d left = centre - 0.5 * width * t + kTextOffsetM * n;
  Surface s = VerticalQuad(role, left, left + width * t, centre_z - 0.5 * height,
                           centre_z + 0.5 * height, n);
  s.text_index = index;
  const double ppm = std::min(options.text_px_per_m, 1024.0 / std::max(width, height));
  absl::StatusOr<cv::Mat> img = MakeTextTexture(lines, style, width, height, ppm, fonts);
  if (!img.ok()) {
    return absl::Status(img.status().code(),
                        absl::StrCat(role == SurfaceRole::kPlate ? "doors[" : "signs[", index,
                                     "]: ", img.status().message()));
  }
  s.texture = AddTexture(scene, *img, false);
  SetPpm(*scene, &s);
  scene->surfaces.push_back(s);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Scene> BuildScene(const World& world, const SceneOptions& options) {
  if (world.spaces.empty()) return absl::InvalidArgumentError("world has no spaces");
  if (!(world.wall_height_m > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("wall_height_m: must be > 0 (got ", world.wall_height_m, ")"));
  }
  Scene scene;
  const double H = world.wall_height_m;
  const double wppm = options.wall_px_per_m;
  scene.wall_height_m = H;
  const uint64_t seed = world.texture_seed;

  // Floor and ceiling: 1024 px periods of 9.6 m (16 tiles of 0.6 m).
  const int kPlanePx = 1024;
  const double plane_ppm = kPlanePx / 9.6;
  for (int k = 0; k < 2; ++k) {
    Surface s;
    s.role = k == 0 ? SurfaceRole::kFloor : SurfaceRole::kCeiling;
    s.origin = Eigen::Vector3d(0, 0, k == 0 ? 0.0 : H);
    s.normal = Eigen::Vector3d(0, 0, k == 0 ? 1.0 : -1.0);
    s.shade = ShadeFor(s.normal);
    const cv::Mat img = k == 0 ? MakeFloorTexture(kPlanePx, plane_ppm, HashCombine(seed, 11))
                               : MakeCeilingTexture(kPlanePx, plane_ppm, HashCombine(seed, 12));
    s.texture = AddTexture(&scene, img, true);
    s.ppm_u = s.ppm_v = plane_ppm;
    scene.surfaces.push_back(s);
  }

  const Rgb paint = PaintFor(seed);
  const Rgb frame{205, 204, 198};
  const std::vector<WallSegment> walls = ComputeWalls(world);
  for (const WallSegment& w : walls) {
    // Walking a→b the free space is on the left, so a viewer in front sees b
    // on the left: the texture runs b → a.
    Surface s = VerticalQuad(SurfaceRole::kWall, w.b, w.a, 0.0, H, w.normal);
    const uint64_t wseed = QuantisedSeed(seed, w.a, w.b);
    const Door* door = w.door_index >= 0 ? &world.doors[w.door_index] : nullptr;
    if (w.kind == SurfaceKind::kDoorLeaf && door) {
      s.role = SurfaceRole::kDoorLeaf;
      DoorTextureSpec spec;
      spec.width_m = s.u_len_m;
      spec.door_height_m = door->height_m;
      spec.wall_height_m = H;
      spec.px_per_m = wppm;
      spec.door = door->color;
      spec.frame = frame;
      spec.paint = paint;
      spec.seed = wseed;
      s.texture = AddTexture(&scene, MakeDoorTexture(spec), false);
    } else if (w.kind == SurfaceKind::kRecessSide && door) {
      s.role = SurfaceRole::kJamb;
      s.texture = AddTexture(
          &scene, MakeJambTexture(s.u_len_m, door->height_m, H, wppm, frame, paint, wseed), false);
    } else {
      WallTextureSpec spec;
      spec.length_m = s.u_len_m;
      spec.height_m = H;
      spec.px_per_m = wppm;
      spec.paint = paint;
      spec.keep_clear = KeepClear(world, s);
      spec.seed = wseed;
      spec.furnished = s.u_len_m > 0.3;
      spec.dado_rail = Mix64(HashCombine(seed, 21)) % 2 == 0;
      s.texture = AddTexture(&scene, MakeWallTexture(spec), false);
    }
    SetPpm(scene, &s);
    scene.surfaces.push_back(s);
  }

  // Lintels above door openings and their undersides.
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& d = world.doors[i];
    if (d.height_m >= H) continue;
    const Eigen::Vector2d t(-d.normal.y(), d.normal.x());
    const Eigen::Vector2d left = d.center - 0.5 * d.width_m * t,
                          right = d.center + 0.5 * d.width_m * t;
    const uint64_t dseed = HashCombine(seed, 1000 + i);
    Surface lintel = VerticalQuad(SurfaceRole::kLintel, left, right, d.height_m, H, d.normal);
    WallTextureSpec spec;
    spec.length_m = d.width_m;
    spec.height_m = H - d.height_m;
    spec.px_per_m = wppm;
    spec.paint = paint;
    spec.furnished = false;
    spec.seed = dseed;
    cv::Mat img = MakeWallTexture(spec);
    const int band = std::min(img.rows, static_cast<int>(0.05 * wppm));  // architrave
    img.rowRange(img.rows - band, img.rows).setTo(cv::Scalar(frame.b, frame.g, frame.r));
    img.row(img.rows - band).setTo(cv::Scalar(150, 150, 150));
    lintel.texture = AddTexture(&scene, img, false);
    SetPpm(scene, &lintel);
    scene.surfaces.push_back(lintel);

    Surface soffit;
    soffit.role = SurfaceRole::kSoffit;
    soffit.origin = Lift(left - d.recess_depth_m * d.normal, d.height_m);
    soffit.u = Lift(t);
    soffit.v = Lift(d.normal);
    soffit.normal = -Up();
    soffit.u_len_m = d.width_m;
    soffit.v_len_m = d.recess_depth_m;
    soffit.shade = 0.6f;
    soffit.texture = AddTexture(
        &scene, MakePlainTexture(d.width_m, d.recess_depth_m, wppm, frame, dseed + 1), false);
    SetPpm(scene, &soffit);
    scene.surfaces.push_back(soffit);
  }

  // Ceiling light panels, 0.3 x 1.2 m along each space's long axis.
  AddLights(world, &scene);
  const int light_tex = AddTexture(&scene, MakeLightTexture(64, 256), false);
  for (const Eigen::Vector2d& l : scene.lights) {
    bool along_x = true;
    for (const Space& sp : world.spaces) {
      if (sp.rect.Contains(l)) {
        along_x = sp.rect.Width() >= sp.rect.Height();
        break;
      }
    }
    const Eigen::Vector2d long_axis = along_x ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
    const Eigen::Vector2d short_axis(-long_axis.y(), long_axis.x());
    Surface s;
    s.role = SurfaceRole::kLight;
    // Seen from below (normal -z) u = short axis, v = long axis keeps a right-handed image.
    s.u = Lift(short_axis);
    s.v = Lift(long_axis);
    s.normal = -Up();
    s.u_len_m = 0.3;
    s.v_len_m = 1.2;
    s.origin = Lift(l - 0.15 * short_axis - 0.6 * long_axis, H - 0.001);
    s.shade = 1.0f;
    s.texture = light_tex;
    SetPpm(scene, &s);
    scene.surfaces.push_back(s);
  }
  BuildLightMap(world, &scene);

  // Plates and signs last: their textures are the only ones that can fail.
  FontLibrary fonts(options.font_dirs.empty() ? DefaultFontDirs() : options.font_dirs);
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& d = world.doors[i];
    if (!d.plate) continue;
    const Plate& p = *d.plate;
    const Eigen::Vector2d t(-d.normal.y(), d.normal.x());
    const absl::Status st = AddTextQuad(
        SurfaceRole::kPlate, static_cast<int>(i), d.center + p.offset_m * t, d.normal,
        p.center_height_m, p.width_m, p.height_m, p.lines, p.style, options, &fonts, &scene);
    if (!st.ok()) return st;
  }
  for (size_t i = 0; i < world.signs.size(); ++i) {
    const Sign& g = world.signs[i];
    const absl::Status st = AddTextQuad(SurfaceRole::kSign, static_cast<int>(i), g.position,
                                        g.normal, g.center_height_m, g.width_m, g.height_m, g.lines,
                                        g.style, options, &fonts, &scene);
    if (!st.ok()) return st;
  }
  return scene;
}

}  // namespace signmap::sim
