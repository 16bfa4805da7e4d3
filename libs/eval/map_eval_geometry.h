// The evaluation's wall placement is the shared one of libs/placement
// (wall_placement.h), which the demo robot client uses too; these names keep
// the evaluation code and its tests unchanged.
#pragma once

#include "libs/placement/wall_placement.h"

namespace signmap::eval {

using placement::kNoWallHit;
using placement::kOutOfRange;
using placement::PlaceOnWall;
using placement::QuadCenter;
using placement::WallPlacement;
using placement::WallPlacementOptions;

}  // namespace signmap::eval
