#include "services/slam/camera_image.h"

#include <algorithm>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"

namespace signmap::slam_service {
namespace {

struct HeaderSize {
  int width = 0, height = 0;
};

uint32_t Be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint16_t Be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// Size from a PNG IHDR or the first JPEG SOFn marker; INVALID_ARGUMENT when
// the bytes are neither or the file is cut short.
absl::StatusOr<HeaderSize> PeekSize(const std::string& b, const std::string& field) {
  const auto* p = reinterpret_cast<const uint8_t*>(b.data());
  const size_t n = b.size();
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 8 && std::equal(kPng, kPng + 8, p)) {
    if (n < 24 || Be32(p + 8) != 13 || std::string(b.data() + 12, 4) != "IHDR") {
      return absl::InvalidArgumentError(absl::StrCat(field, ".content: PNG without a header"));
    }
    // OpenCV 4.6 decodes a PNG cut short without complaint (grey rows at
    // the bottom): require the IEND chunk at the end.
    if (n < 12 + 24 || std::string(b.data() + n - 8, 4) != "IEND") {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".content: truncated PNG (no IEND chunk at the end)"));
    }
    return HeaderSize{static_cast<int>(std::min<uint32_t>(Be32(p + 16), 1u << 30)),
                      static_cast<int>(std::min<uint32_t>(Be32(p + 20), 1u << 30))};
  }
  if (n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff) {
    // Likewise a JPEG without its end-of-image marker (trailing zero
    // padding allowed).
    size_t last = n;
    while (last > 0 && p[last - 1] == 0) --last;
    if (last < 4 || p[last - 2] != 0xff || p[last - 1] != 0xd9) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".content: truncated JPEG (no end-of-image marker)"));
    }
    size_t i = 2;
    while (i + 4 <= n) {
      if (p[i] != 0xff) break;
      const uint8_t m = p[i + 1];
      if (m == 0xff) {  // fill byte
        ++i;
        continue;
      }
      if (m == 0xd8 || (m >= 0xd0 && m <= 0xd7) || m == 0x01) {  // no length
        i += 2;
        continue;
      }
      const uint16_t len = Be16(p + i + 2);
      if (len < 2) break;
      const bool sof = m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc;
      if (sof) {
        if (i + 9 > n) break;
        return HeaderSize{Be16(p + i + 7), Be16(p + i + 5)};
      }
      i += 2 + len;
    }
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".content: JPEG without a readable frame header"));
  }
  return absl::InvalidArgumentError(absl::StrCat(field, ".content: not a JPEG or PNG file"));
}

}  // namespace

absl::StatusOr<cv::Mat> DecodeCameraImage(const v1::Image& image, int width, int height,
                                          const std::string& field) {
  const std::string& content = image.content();
  if (content.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".content: empty"));
  if (content.size() > kMaxImageBytes) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".content: ", content.size(),
                                                   " bytes, more than ", kMaxImageBytes));
  }
  const auto wrong_size = [&](int64_t w, int64_t h) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", w, " x ", h,
                                                   " px, the session's camera is ", width, " x ",
                                                   height, " px"));
  };
  switch (image.encoding()) {
    case v1::PIXEL_ENCODING_UNSPECIFIED:
    case v1::PIXEL_ENCODING_JPEG_OR_PNG: {
      absl::StatusOr<HeaderSize> size = PeekSize(content, field);
      if (!size.ok()) return size.status();
      if (size->width != width || size->height != height) {
        return wrong_size(size->width, size->height);
      }
      cv::Mat grey;
      try {
        const cv::Mat buffer(1, static_cast<int>(content.size()), CV_8UC1,
                             const_cast<char*>(content.data()));
        grey = cv::imdecode(buffer, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception& e) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".content: not decodable (", e.what(), ")"));
      }
      if (grey.empty()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".content: not decodable"));
      }
      if (grey.cols != width || grey.rows != height) return wrong_size(grey.cols, grey.rows);
      return grey;
    }
    case v1::PIXEL_ENCODING_MONO8:
    case v1::PIXEL_ENCODING_RGB8:
    case v1::PIXEL_ENCODING_BGR8: {
      const int channels = image.encoding() == v1::PIXEL_ENCODING_MONO8 ? 1 : 3;
      if (image.width_px() == 0) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".width_px: must be > 0"));
      }
      if (image.height_px() == 0) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".height_px: must be > 0"));
      }
      if (image.width_px() != static_cast<uint32_t>(width) ||
          image.height_px() != static_cast<uint32_t>(height)) {
        return wrong_size(image.width_px(), image.height_px());
      }
      const size_t row = static_cast<size_t>(width) * channels;
      const size_t step = image.step_bytes() == 0 ? row : image.step_bytes();
      if (step < row) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".step_bytes: ", step, " is less than a row (", row, " bytes)"));
      }
      const size_t need = step * (height - 1) + row;
      if (content.size() < need) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".content: ", content.size(),
                                                       " bytes, the image needs ", need));
      }
      const cv::Mat view(height, width, channels == 1 ? CV_8UC1 : CV_8UC3,
                         const_cast<char*>(content.data()), step);
      cv::Mat grey;
      if (channels == 1) {
        grey = view.clone();
      } else {
        cv::cvtColor(view, grey,
                     image.encoding() == v1::PIXEL_ENCODING_RGB8 ? cv::COLOR_RGB2GRAY
                                                                 : cv::COLOR_BGR2GRAY);
      }
      return grey;
    }
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".encoding: unknown value ", static_cast<int>(image.encoding())));
  }
}

}  // namespace signmap::slam_service
