// The hotel5 door-area frames the OCR benchmarks send (ocr_fleet_bench):
// views d501..d530, `views_per_door` each, 640x480, easy/medium
// alternating, JPEG as a robot sends them. A view starts from
// sim::ViewpointForPlate and varies the wall standoff (0.55-0.9 m), the
// position along the wall (+-0.35 m), the driving direction, pan (+-6 deg)
// and tilt jitter; it is kept when the plate is >= 90 % visible, corners
// 8 px inside. Truth: the plate number ("517").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace signmap::bench {

struct Frame {
  std::string jpeg;
  std::string room;  // ground truth, e.g. "517"
};

// Views outer, doors inner, so a cut at `max_frames` (0 = all) keeps every
// door. Deterministic for a `seed`. Exits the process when the world or
// renderer cannot be created.
std::vector<Frame> RenderDoorAreaFrames(int views_per_door, int max_frames, int jpeg_quality,
                                        int64_t seed);

}  // namespace signmap::bench
