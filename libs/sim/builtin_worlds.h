// The simulator's built-in worlds, each with a corridor-midline tour
// (World::tour) for `signmap sim drive`. Frame `map`, metres.
//
//   hotel5  Paper 000's hotel floor, the symmetric case: one corridor
//           45 m x 1.85 m along +x (x in [0, 45], midline y = 0), 30 identical
//           doors (0.9 m wide, recessed 0.15 m), 15 per side in opposite
//           pairs every 3 m (x = 1.5, 4.5, ..., 43.5). Plates carry the room
//           number only: odd numbers 501, 503, ..., 529 on the north wall
//           (y = +0.925, from west to east), even numbers 502, ..., 530 on the
//           south wall (y = -0.925); door k of each pair is 501 + 2k / 502 + 2k.
//           Every plate sits at offset_m = +0.75 along its wall tangent, so the
//           floor is exactly symmetric under a 180° turn about (22.5, 0).
//           Door ids are "d<number>".
//   office  Paper 001's setting: 2 m corridors, a main corridor (x 0..36), a
//           branch north from a T junction at (18, 0) and an L junction at
//           (18, 17) turning east. 28 doors with two-line plates (room number
//           and occupant, e.g. {"512", "Dr. Anna Weber"}, {"514", "John Smith"},
//           some functional rooms such as "Kitchen"), and distractor text:
//           EXIT signs, FIRE EXTINGUISHER labels, posters.
//   loop    A square corridor loop like the ACES building: 20 m x 20 m outer,
//           2 m wide corridors, 20 doors with room-number plates 101..120.
//   scenes  Scene zones (paper 002): a corridor with a laboratory and a toilet
//           reached through open 1.2 m doorways and a hall at its east end;
//           Zone labels "corridor", "laboratory", "toilet", "hall".
//
// Thread-safe (pure functions).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/sim/world.h"

namespace signmap::sim {

// The names of the built-in worlds, in a stable order.
std::vector<std::string> BuiltinWorldNames();

// The built-in world `name`; NOT_FOUND (listing the names) for an unknown one.
// Every built-in world passes ValidateWorld.
absl::StatusOr<World> BuiltinWorld(std::string_view name);

// A built-in world name, or a path to a world YAML file (anything ending in
// ".yaml"/".yml" or containing a '/'), read and validated.
absl::StatusOr<World> LoadWorld(const std::string& name_or_path);

}  // namespace signmap::sim
