// The camera's view of a World: every visible surface as a textured planar
// quad (walls, door leaves, jambs, lintels, ceiling lights, plates, signs)
// plus the floor and ceiling planes, their textures with mip pyramids, and a
// light map of the ceiling lights. Built once by CameraRenderer::Create and
// read-only afterwards (safe to share between threads).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/sim/textures.h"
#include "libs/sim/world.h"

namespace signmap::sim {

enum class SurfaceRole : uint8_t {
  kFloor,    // the plane z = 0 (surface 0)
  kCeiling,  // the plane z = wall_height_m (surface 1)
  kWall,
  kDoorLeaf,
  kJamb,    // side of a door recess
  kLintel,  // wall face above a door opening, on the corridor wall line
  kSoffit,  // underside of the lintel
  kLight,   // ceiling light panel, emissive
  kPlate,   // doorplate, 2 mm in front of the wall
  kSign,    // distractor sign, 2 mm in front of the wall
};

// A planar rectangle {origin + s u + w v : s in [0, u_len], w in [0, v_len]},
// visible from the side its normal points to. Texture column = s * ppm_u;
// texture row = (v_len - w) * ppm_v, so v is "up" in the image.
struct Surface {
  SurfaceRole role = SurfaceRole::kWall;
  Eigen::Vector3d origin{0, 0, 0};  // map [m]
  Eigen::Vector3d u{1, 0, 0};       // unit, texture x
  Eigen::Vector3d v{0, 0, 1};       // unit, texture up
  Eigen::Vector3d normal{0, 1, 0};  // unit, towards the viewer
  double u_len_m = 0, v_len_m = 0;
  int texture = -1;             // index into Scene::textures
  double ppm_u = 0, ppm_v = 0;  // texels per metre at mip level 0
  float shade = 1.0f;           // brightness by orientation (1 = floor under a light)
  int text_index = -1;          // World::doors index (kPlate) or World::signs index (kSign)
};

// Ceiling-light illumination on the floor plan, relative to the brightest
// point: a grid of `cell_m` cells with origin at (x0, y0). Empty = uniform.
struct LightMap {
  double x0 = 0, y0 = 0, cell_m = 0.1;
  cv::Mat value;  // CV_32F in (0, 1]
};

struct Scene {
  double wall_height_m = 2.6;
  std::vector<Surface> surfaces;        // [0] floor, [1] ceiling, then quads
  std::vector<MipTexture> textures;     // surfaces' textures; floor and ceiling wrap
  std::vector<Eigen::Vector2d> lights;  // ceiling light centres [m, map]
  LightMap light_map;
};

struct SceneOptions {
  double wall_px_per_m = 128.0;        // walls, doors, jambs
  double text_px_per_m = 2400.0;       // plates and signs (capped at 1024 px per side)
  std::vector<std::string> font_dirs;  // searched for TextStyle::font
};

// Builds the scene. INVALID_ARGUMENT for a world without spaces or with a
// non-positive wall height, NOT_FOUND when a plate's font is missing.
absl::StatusOr<Scene> BuildScene(const World& world, const SceneOptions& options);

// Light map value at a floor position (nearest cell; 1 outside the map).
// Inline: it runs once per pixel.
inline float SampleLightMap(const LightMap& map, float x, float y) {
  const float fx = (x - static_cast<float>(map.x0)) * static_cast<float>(1.0 / map.cell_m);
  const float fy = (y - static_cast<float>(map.y0)) * static_cast<float>(1.0 / map.cell_m);
  if (!(fx >= 0.0f) || !(fy >= 0.0f)) return 1.0f;
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  if (i >= map.value.cols || j >= map.value.rows) return 1.0f;
  return map.value.ptr<float>(j)[i];
}

}  // namespace signmap::sim
