#include "services/ocr/conversions.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"

namespace signmap::ocr_service {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

absl::StatusOr<ocr::ImageInput> FromProto(const v1::Image& image, const std::string& field) {
  ocr::ImageInput in;
  in.content = image.content();
  switch (image.encoding()) {
    case v1::PIXEL_ENCODING_UNSPECIFIED:
    case v1::PIXEL_ENCODING_JPEG_OR_PNG: in.encoding = ocr::PixelEncoding::kEncoded; break;
    case v1::PIXEL_ENCODING_RGB8: in.encoding = ocr::PixelEncoding::kRgb8; break;
    case v1::PIXEL_ENCODING_BGR8: in.encoding = ocr::PixelEncoding::kBgr8; break;
    case v1::PIXEL_ENCODING_MONO8: in.encoding = ocr::PixelEncoding::kMono8; break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".encoding: unknown value ", static_cast<int>(image.encoding())));
  }
  in.width_px = image.width_px();
  in.height_px = image.height_px();
  in.step_bytes = image.step_bytes();
  return in;
}

absl::StatusOr<ocr::ReadOptions> FromProto(const v1::ReadOptions& options,
                                           const std::string& field) {
  ocr::ReadOptions out;
  out.detector = options.detector();
  out.recognizer = options.recognizer();
  out.digits_only = options.digits_only();
  if (options.has_roi()) {
    const v1::PixelRect& r = options.roi();
    constexpr uint32_t kMax = 1u << 20;  // beyond any accepted image; keeps int math safe
    if (r.x_px() > kMax || r.y_px() > kMax || r.width_px() > kMax || r.height_px() > kMax) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".roi: not inside the image"));
    }
    if (r.width_px() == 0 || r.height_px() == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".roi: width_px and height_px must be > 0"));
    }
    out.roi = cv::Rect(static_cast<int>(r.x_px()), static_cast<int>(r.y_px()),
                       static_cast<int>(r.width_px()), static_cast<int>(r.height_px()));
  }
  return out;
}

absl::StatusOr<ocr::Quad> FromProto(const v1::Quad& quad, const std::string& field) {
  if (quad.vertices_size() != 4) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".vertices: need exactly 4, got ", quad.vertices_size()));
  }
  ocr::Quad out;
  for (int i = 0; i < 4; ++i) {
    const float x = quad.vertices(i).x_px();
    const float y = quad.vertices(i).y_px();
    if (!std::isfinite(x) || !std::isfinite(y)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".vertices[", i, "]: non-finite coordinate"));
    }
    out[i] = cv::Point2f(x, y);
  }
  return out;
}

void ToProto(const ocr::Quad& quad, v1::Quad* out) {
  for (const cv::Point2f& p : quad) {
    v1::PixelPoint* v = out->add_vertices();
    v->set_x_px(p.x);
    v->set_y_px(p.y);
  }
}

void ToProto(const ocr::Line& line, v1::TextLine* out) {
  out->set_text(line.text);
  ToProto(line.quad_px, out->mutable_bounding_quad());
  out->set_confidence(line.confidence);
  out->set_detection_score(line.detection_score);
  for (const ocr::Word& w : line.words) {
    v1::TextWord* word = out->add_words();
    word->set_text(w.text);
    ToProto(w.quad_px, word->mutable_bounding_quad());
    word->set_confidence(w.confidence);
  }
}

void ToProto(const ocr::Block& block, v1::TextBlock* out) {
  ToProto(block.quad_px, out->mutable_bounding_quad());
  out->set_confidence(block.confidence);
  for (const ocr::Line& line : block.lines) ToProto(line, out->add_lines());
}

void ToProto(const ocr::StageTimings& timings, double decode_ms, double queue_ms, double total_ms,
             v1::StageTimings* out) {
  out->set_decode_ms(decode_ms);
  out->set_queue_ms(queue_ms);
  out->set_detect_ms(timings.detect_ms);
  out->set_recognize_ms(timings.recognize_ms);
  out->set_total_ms(total_ms);
}

}  // namespace signmap::ocr_service
