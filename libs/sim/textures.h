// Procedural textures for the simulator's camera: painted walls with skirting,
// scuffs and wall furniture, doors, tiled floors and ceilings, ceiling lights;
// and the mip pyramids they are sampled from.
//
// Every generator is deterministic: the same arguments (including the seed)
// give the same bytes. Images are CV_8UC3 in BGR order; row 0 is the top of
// the surface as seen by a person standing in front of it, column 0 its left.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "libs/sim/world.h"

namespace signmap::sim {

// SplitMix64 finaliser: a good 64-bit mixing function for seeds and hashes.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Combines two values into one seed.
inline uint64_t HashCombine(uint64_t a, uint64_t b) { return Mix64(a ^ Mix64(b)); }

// A small deterministic random generator (SplitMix64 stream). Not thread-safe;
// create one per use.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() { return Mix64(state_++); }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int UniformInt(int lo, int hi_inclusive) {
    return lo + static_cast<int>(Next() % static_cast<uint64_t>(hi_inclusive - lo + 1));
  }
  // Standard normal (Box-Muller).
  double Normal();

 private:
  uint64_t state_;
};

// A texture with its mip pyramid, stored for fast bilinear sampling. Level 0
// is the full resolution; each further level halves both sides (rounding up)
// with a box filter, down to a few pixels. `wrap` textures repeat and have
// power-of-two sides.
//
// Storage: CV_8UC4 (B, G, R, 255) with one extra column on the right that
// repeats column 0 (wrap) or the last column (clamp), so a sampler can always
// load two horizontal neighbours with one 8-byte read.
struct MipTexture {
  std::vector<cv::Mat> levels;
  bool wrap = false;

  // Builds the pyramid from `level0` (CV_8UC3, BGR).
  static MipTexture Build(const cv::Mat& level0, bool wrap);
  int NumLevels() const { return static_cast<int>(levels.size()); }
  int Width(int level) const { return levels[level].cols - 1; }
  int Height(int level) const { return levels[level].rows; }
};

// An interval [first, second] along a wall [m] to keep free of decorations
// (doorplates and signs are drawn there).
using Interval = std::pair<double, double>;

// A painted wall face `length_m` wide and `height_m` tall at `px_per_m`:
// paint unevenness, darkening near floor and ceiling, and, when `furnished`,
// a skirting board, scuffs and occasional light switches, sockets, posters,
// picture frames and notice boards at random positions outside `keep_clear`.
struct WallTextureSpec {
  double length_m = 1.0;
  double height_m = 2.6;
  double px_per_m = 128.0;
  Rgb paint{226, 222, 210};
  Rgb skirting{90, 86, 80};
  bool furnished = true;
  bool dado_rail = false;            // a rail at 0.95 m (a building-wide choice)
  std::vector<Interval> keep_clear;  // along the texture's x axis [m]
  uint64_t seed = 1;
};
cv::Mat MakeWallTexture(const WallTextureSpec& spec);

// The back of a door recess, `width_m` wide and `wall_height_m` tall: the
// door leaf (colour, wood grain, frame, panels, handle, kick plate) below
// `door_height_m`, paint above.
struct DoorTextureSpec {
  double width_m = 0.9;
  double door_height_m = 2.1;
  double wall_height_m = 2.6;
  double px_per_m = 128.0;
  Rgb door{150, 105, 65};
  Rgb frame{200, 200, 195};
  Rgb paint{226, 222, 210};
  uint64_t seed = 1;
};
cv::Mat MakeDoorTexture(const DoorTextureSpec& spec);

// A side of a door recess (the jamb), `depth_m` wide: frame colour below the
// door height, paint above.
cv::Mat MakeJambTexture(double depth_m, double door_height_m, double wall_height_m, double px_per_m,
                        Rgb frame, Rgb paint, uint64_t seed);

// A plain, slightly noisy surface (lintel underside and similar).
cv::Mat MakePlainTexture(double width_m, double height_m, double px_per_m, Rgb color,
                         uint64_t seed);

// Repeating floor (tiles with grout, speckle and wear) and ceiling (acoustic
// tiles on a T-bar grid, vents, detectors) textures with power-of-two sides.
// Their period is size_px / px_per_m metres.
cv::Mat MakeFloorTexture(int size_px, double px_per_m, uint64_t seed);
cv::Mat MakeCeilingTexture(int size_px, double px_per_m, uint64_t seed);

// A ceiling light panel: diffuser with a frame; meant to be drawn emissive.
cv::Mat MakeLightTexture(int width_px, int height_px);

}  // namespace signmap::sim
