// Camera images of the Track stream and RecognizePlace (signmap.v1.Image)
// into the grey cv::Mat the visual SLAM needs, checked against the session's
// camera size.
//
// Encoded files (JPEG or PNG) have their size read from the header (PNG
// IHDR, JPEG SOFn) BEFORE decoding, so a wrong-size or huge image is refused
// without allocating it; decoding errors (cv::Exception included) become
// INVALID_ARGUMENT. Raw encodings (mono8, rgb8, bgr8) must state the
// camera's width and height and carry at least step × (height − 1) + row
// bytes. Colour is converted to grey.
//
// Errors: INVALID_ARGUMENT whose message starts with `field` + ".content",
// ".encoding", ".width_px", … (e.g. "camera_frame.image.content: not a JPEG
// or PNG file"). Thread safety: a free function without shared state.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "signmap/v1/image.pb.h"

namespace signmap::slam_service {

// Largest accepted Image.content [bytes].
inline constexpr size_t kMaxImageBytes = 32u << 20;

// `image` as a new CV_8UC1 image of width × height pixels.
absl::StatusOr<cv::Mat> DecodeCameraImage(const v1::Image& image, int width, int height,
                                          const std::string& field);

}  // namespace signmap::slam_service
