// `signmap map …`: commands that read a map store directly (no service
// needed), e.g. to export a map for other tools:
//
//   signmap map export --db map.db --map hotel-5f --format png --out hotel-5f.png
//   signmap map export --db postgresql://signmap@db/signmap --map hotel-5f
//       --format pgm --out /tmp/hotel-5f        (writes hotel-5f.yaml + .pgm)
//
// Formats (libs/semantic_map/exports.h): pgm (map_server PGM + YAML; --out is
// a prefix or the .yaml path), geojson (landmarks and graph; --graph_only for
// a Nav2 route graph), tum (keyframe trajectory), pcd (map points, ASCII),
// png (a picture for people). An SQLite file must exist: export never creates
// one.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace signmap::cli {

// Runs `signmap map <args…>` (args start after "map"). Writes results to
// `out` and messages to `err`; returns kExitOk, kExitError or kExitUsage.
int RunMap(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The usage text of `signmap map`.
std::string MapUsage();

}  // namespace signmap::cli
