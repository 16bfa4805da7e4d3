#include "libs/ocr/image_decode.h"

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"

namespace signmap::ocr {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

uint32_t ReadBe32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint16_t ReadBe16(const unsigned char* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

absl::Status Invalid(std::string_view prefix, std::string_view field, std::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(std::string(prefix), ".", std::string(field), ": ",
                                                 std::string(what)));
}

absl::Status CheckSize(int64_t w, int64_t h, const DecodeLimits& limits, std::string_view prefix,
                       std::string_view w_field, std::string_view h_field) {
  if (w <= 0) return Invalid(prefix, w_field, absl::StrCat("must be > 0, got ", w));
  if (h <= 0) return Invalid(prefix, h_field, absl::StrCat("must be > 0, got ", h));
  if (w > limits.max_side_px) {
    return Invalid(prefix, w_field,
                   absl::StrCat(w, " exceeds the limit of ", limits.max_side_px, " px"));
  }
  if (h > limits.max_side_px) {
    return Invalid(prefix, h_field,
                   absl::StrCat(h, " exceeds the limit of ", limits.max_side_px, " px"));
  }
  if (w * h > limits.max_pixels) {
    return Invalid(prefix, w_field,
                   absl::StrCat(w, "x", h, " = ", w * h, " pixels exceeds the limit of ",
                                limits.max_pixels));
  }
  return absl::OkStatus();
}

// PNG: signature, then the IHDR chunk (length 13) with width and height.
absl::StatusOr<EncodedImageInfo> PeekPng(const unsigned char* p, size_t n,
                                         std::string_view prefix) {
  if (n < 33 || ReadBe32(p + 8) != 13 || std::memcmp(p + 12, "IHDR", 4) != 0) {
    return Invalid(prefix, "content", "PNG header (IHDR) missing or cut off");
  }
  EncodedImageInfo info;
  info.format = EncodedImageInfo::Format::kPng;
  info.width_px = ReadBe32(p + 16);
  info.height_px = ReadBe32(p + 20);
  return info;
}

// JPEG: walk the marker segments from SOI to the first SOFn frame header.
absl::StatusOr<EncodedImageInfo> PeekJpeg(const unsigned char* p, size_t n,
                                          std::string_view prefix) {
  size_t i = 2;
  while (i + 4 <= n) {
    if (p[i] != 0xFF) return Invalid(prefix, "content", "malformed JPEG marker structure");
    const unsigned char marker = p[i + 1];
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      i += 2;  // standalone markers
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) break;  // EOI / SOS before any frame header
    const size_t len = ReadBe16(p + i + 2);
    if (len < 2) return Invalid(prefix, "content", "malformed JPEG segment length");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof) {
      if (i + 9 > n || len < 7) break;
      EncodedImageInfo info;
      info.format = EncodedImageInfo::Format::kJpeg;
      info.height_px = ReadBe16(p + i + 5);
      info.width_px = ReadBe16(p + i + 7);
      return info;
    }
    i += 2 + len;
  }
  return Invalid(prefix, "content", "JPEG frame header (SOF) missing or cut off");
}

// Whether the file's end looks complete: PNG has an IEND chunk, JPEG an EOI
// marker (possibly followed by a few padding bytes some encoders add).
bool LooksComplete(const EncodedImageInfo& info, std::string_view content) {
  if (info.format == EncodedImageInfo::Format::kPng) {
    const std::string_view tail = content.substr(content.size() > 64 ? content.size() - 64 : 0);
    return tail.find("IEND") != std::string_view::npos;
  }
  const size_t from = content.size() > 1024 ? content.size() - 1024 : 0;
  return content.rfind("\xFF\xD9") != std::string_view::npos &&
         content.rfind("\xFF\xD9") >= from;
}

}  // namespace

absl::Status DecodeLimits::Validate() const {
  if (max_bytes <= 0) return absl::InvalidArgumentError("max_bytes must be > 0");
  if (max_pixels <= 0) return absl::InvalidArgumentError("max_pixels must be > 0");
  if (max_side_px <= 0) return absl::InvalidArgumentError("max_side_px must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<EncodedImageInfo> PeekEncodedImage(std::string_view content,
                                                  std::string_view field_prefix) {
  const auto* p = reinterpret_cast<const unsigned char*>(content.data());
  const size_t n = content.size();
  if (n >= 8 && std::memcmp(p, kPngSignature, 8) == 0) return PeekPng(p, n, field_prefix);
  if (n >= 3 && p[0] == 0xFF && p[1] == 0xD8 && p[2] == 0xFF) return PeekJpeg(p, n, field_prefix);
  return Invalid(field_prefix, "content", "not a decodable JPEG or PNG");
}

absl::StatusOr<cv::Mat> DecodeImage(const ImageInput& input, const DecodeLimits& limits,
                                    std::string_view prefix) {
  if (absl::Status s = limits.Validate(); !s.ok()) return s;
  if (input.content.empty()) return Invalid(prefix, "content", "empty");
  if (static_cast<int64_t>(input.content.size()) > limits.max_bytes) {
    return Invalid(prefix, "content",
                   absl::StrCat(input.content.size(), " bytes exceeds the limit of ",
                                limits.max_bytes));
  }

  if (input.encoding == PixelEncoding::kEncoded) {
    auto info = PeekEncodedImage(input.content, prefix);
    if (!info.ok()) return info.status();
    // The header's size, checked before OpenCV allocates anything.
    const int64_t w = info->width_px, h = info->height_px;
    if (w <= 0 || h <= 0 || w > limits.max_side_px || h > limits.max_side_px ||
        w * h > limits.max_pixels) {
      return Invalid(prefix, "content",
                     absl::StrCat("the file header declares ", w, "x", h,
                                  " pixels; accepted are sides 1..", limits.max_side_px,
                                  " and at most ", limits.max_pixels, " pixels"));
    }
    const char* kind = info->format == EncodedImageInfo::Format::kPng ? "PNG" : "JPEG";
    if (!LooksComplete(*info, input.content)) {
      return Invalid(prefix, "content", absl::StrCat("truncated ", kind, " (no end marker)"));
    }
    cv::Mat decoded;
    try {
      const cv::Mat buf(1, static_cast<int>(input.content.size()), CV_8UC1,
                        const_cast<char*>(input.content.data()));
      decoded = cv::imdecode(buf, cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      return Invalid(prefix, "content", absl::StrCat("not a decodable JPEG or PNG (", kind,
                                                     " decoder: ", e.err, ")"));
    }
    if (decoded.empty() || decoded.type() != CV_8UC3) {
      return Invalid(prefix, "content",
                     absl::StrCat("not a decodable JPEG or PNG (corrupt ", kind, " data)"));
    }
    return decoded;
  }

  int channels = 0;
  switch (input.encoding) {
    case PixelEncoding::kRgb8:
    case PixelEncoding::kBgr8: channels = 3; break;
    case PixelEncoding::kMono8: channels = 1; break;
    default: return Invalid(prefix, "encoding", "unknown pixel encoding");
  }
  if (absl::Status s =
          CheckSize(input.width_px, input.height_px, limits, prefix, "width_px", "height_px");
      !s.ok()) {
    return s;
  }
  const int64_t row_bytes = input.width_px * channels;
  const int64_t step = input.step_bytes == 0 ? row_bytes : input.step_bytes;
  if (step < row_bytes) {
    return Invalid(prefix, "step_bytes",
                   absl::StrCat(step, " is smaller than one row (", input.width_px, " px x ",
                                channels, " bytes = ", row_bytes, ")"));
  }
  // The last row need not be padded to the full step.
  const int64_t needed = step * (input.height_px - 1) + row_bytes;
  if (static_cast<int64_t>(input.content.size()) < needed) {
    return Invalid(prefix, "content",
                   absl::StrCat(input.content.size(), " bytes, expected at least ", needed,
                                " for ", input.width_px, "x", input.height_px, " with step ",
                                step));
  }
  try {
    const cv::Mat view(static_cast<int>(input.height_px), static_cast<int>(input.width_px),
                       channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<char*>(input.content.data()),
                       static_cast<size_t>(step));
    cv::Mat bgr;
    if (input.encoding == PixelEncoding::kRgb8) {
      cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
    } else if (input.encoding == PixelEncoding::kMono8) {
      cv::cvtColor(view, bgr, cv::COLOR_GRAY2BGR);
    } else {
      bgr = view.clone();
    }
    return bgr;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("raw image conversion failed: ", e.what()));
  }
}

}  // namespace signmap::ocr
