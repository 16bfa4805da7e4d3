// Safe decoding of caller images for signmap::ocr: JPEG/PNG bytes or raw
// pixels (rgb8 / bgr8 / mono8 with width, height and row step) into an 8-bit
// BGR cv::Mat, with caps on bytes and pixels.
//
// Hostile input never crashes and never allocates more than the caps allow:
// the image size is read from the PNG IHDR / JPEG SOF header *before*
// decoding, so a 40000x40000 header is refused without touching OpenCV;
// cv::Exception is caught; OpenCV 4.6's lenient cases are closed explicitly
// (a truncated JPEG "decodes" with a grey bottom, so a missing end-of-image
// marker is an error; a PNG without its IEND chunk too). Only JPEG and PNG
// are accepted, not every format OpenCV could read, to keep the attack
// surface small.
//
// Errors are INVALID_ARGUMENT with a message that starts with the offending
// field, prefixed by `field_prefix` (e.g. "image.content: not a decodable
// JPEG or PNG", "requests[2].image.width_px: must be > 0"). The field names
// are those of ImageInput, which match signmap.v1.Image.
//
// Thread safety: free functions without shared state.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::ocr {

// How ImageInput::content is to be read.
enum class PixelEncoding {
  kEncoded,  // JPEG or PNG file bytes (detected from the signature)
  kRgb8,     // raw, 3 bytes per pixel, R G B
  kBgr8,     // raw, 3 bytes per pixel, B G R
  kMono8,    // raw, 1 byte per pixel, grey
};

// A caller image. Views into the caller's buffer (not owned, not retained
// beyond the call).
struct ImageInput {
  std::string_view content;  // encoded file or raw pixel bytes
  PixelEncoding encoding = PixelEncoding::kEncoded;
  // Raw encodings only (ignored for kEncoded):
  int64_t width_px = 0;    // > 0
  int64_t height_px = 0;   // > 0
  int64_t step_bytes = 0;  // bytes from one row to the next; 0 = tightly packed
};

struct DecodeLimits {
  // Largest accepted content [bytes]. The gRPC message limit is usually
  // lower; this guards direct library callers.
  int64_t max_bytes = 32 * 1024 * 1024;
  // Largest accepted width x height [pixels]: 4K UHD (8.3 MP) and then some.
  // A decoded BGR image needs 3 bytes per pixel.
  int64_t max_pixels = 16'000'000;
  // Longest accepted side [px].
  int64_t max_side_px = 8192;

  // OK, or INVALID_ARGUMENT naming the first bad field.
  absl::Status Validate() const;
};

// The size recorded in an encoded file's header, and its format.
struct EncodedImageInfo {
  enum class Format { kPng, kJpeg } format = Format::kPng;
  int64_t width_px = 0;
  int64_t height_px = 0;
};

// Reads the format and size from PNG/JPEG header bytes without decoding.
// Errors: INVALID_ARGUMENT ("<prefix>.content: ...") when the bytes are not
// a PNG or JPEG or the header is cut off or malformed.
absl::StatusOr<EncodedImageInfo> PeekEncodedImage(std::string_view content,
                                                  std::string_view field_prefix = "image");

// Decodes `input` into a new CV_8UC3 BGR image (always a copy; EXIF
// orientation of JPEGs is applied).
// Errors: INVALID_ARGUMENT naming the field — empty content, content larger
// than max_bytes, unknown or corrupt format, truncated file, a side of 0,
// more than max_pixels or a side above max_side_px, a step smaller than a
// row, content shorter than step x height for raw pixels.
absl::StatusOr<cv::Mat> DecodeImage(const ImageInput& input, const DecodeLimits& limits = {},
                                    std::string_view field_prefix = "image");

}  // namespace signmap::ocr
