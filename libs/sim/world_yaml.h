// World files: YAML reading and writing (yaml-cpp).
//
// Schema (every length in metres, frame `map`; optional keys take the
// defaults of the structs in world.h; unknown keys are errors):
//
//   name: hotel5                       # required
//   description: "..."
//   wall_height_m: 2.6
//   texture_seed: 1
//   start: {x_m: 0.75, y_m: 0, yaw_rad: 0}
//   spaces:                            # required, at least one
//     - {id: corridor, kind: corridor|hall|room, rect: {x_min: 0, y_min: -0.925, x_max: 45, y_max:
//     0.925}}
//   doors:
//     - id: d501                       # required, unique
//       center: [1.5, 0.925]           # required
//       normal: [0, -1]                # required, axis-aligned, into the corridor
//       width_m: 0.9
//       height_m: 2.1
//       recess_depth_m: 0.15
//       color: [150, 105, 65]          # RGB 0..255
//       plate:                         # optional
//         lines: ["501"]               # required
//         width_m, height_m, center_height_m, offset_m, laser_reflectivity
//         style: {font, text_color: [r, g, b], background: [r, g, b], border: [r, g, b], border_m}
//   signs:
//     - {id, kind: exit|fire_extinguisher|poster|label, position: [x, y], normal: [nx, ny],
//        lines: [...], center_height_m, width_m, height_m, style: {...}}   # id, position, normal,
//        lines required
//   zones:
//     - {id, label, rect: {...}}       # all required
//   tour: [[44.25, 0], [0.75, 0]]      # waypoints for `signmap sim drive`
//
// Errors are INVALID_ARGUMENT with "<source>:<line>: <field path>: <what>",
// e.g. `office.yaml:14: doors[2].width_m: expected a number > 0, got "wide"`;
// the semantic checks of ValidateWorld are reported at the line of the field
// they name. Thread-safe (pure functions).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/sim/world.h"

namespace signmap::sim {

// Parses and validates a world. `source_name` (e.g. the file name) prefixes
// every error message.
absl::StatusOr<World> ParseWorldYaml(const std::string& text, const std::string& source_name);

// Reads `path` and parses it; NOT_FOUND when the file cannot be read.
absl::StatusOr<World> ReadWorldYamlFile(const std::string& path);

// Serialises every field of `world` (shortest round-trip decimal numbers), so
// ParseWorldYaml(WorldToYaml(w)) reproduces w exactly. Deterministic.
std::string WorldToYaml(const World& world);

// Writes WorldToYaml(world) to `path`.
absl::Status WriteWorldYamlFile(const World& world, const std::string& path);

}  // namespace signmap::sim
