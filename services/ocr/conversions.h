// ToProto / FromProto between signmap.v1 OCR messages and signmap::ocr
// types, and the one absl::Status -> grpc::Status mapping of the service.
//
// FromProto functions validate as they convert and report INVALID_ARGUMENT
// naming the proto field, prefixed by the caller's path ("image",
// "requests[2].image", "options.roi", "regions[1]").
//
// Thread safety: free functions without shared state.
#pragma once

#include <grpcpp/grpcpp.h>

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/image_decode.h"
#include "libs/ocr/ocr_pipeline.h"
#include "signmap/v1/ocr_service.pb.h"

namespace signmap::ocr_service {

// absl and gRPC share the canonical code numbers.
grpc::Status ToGrpcStatus(const absl::Status& status);

// Validates and views `image` (no copy; valid while `image` lives).
//   field: the path of `image` in the request, e.g. "image".
absl::StatusOr<ocr::ImageInput> FromProto(const v1::Image& image, const std::string& field);

// Validates and converts options (roi presence -> std::optional).
absl::StatusOr<ocr::ReadOptions> FromProto(const v1::ReadOptions& options,
                                           const std::string& field);

// A 4-vertex quad; INVALID_ARGUMENT "<field>: ..." otherwise.
absl::StatusOr<ocr::Quad> FromProto(const v1::Quad& quad, const std::string& field);

void ToProto(const ocr::Quad& quad, v1::Quad* out);
void ToProto(const ocr::Line& line, v1::TextLine* out);
void ToProto(const ocr::Block& block, v1::TextBlock* out);

// The pipeline's stage timings plus the adapter's own measurements [ms].
void ToProto(const ocr::StageTimings& timings, double decode_ms, double queue_ms, double total_ms,
             v1::StageTimings* out);

}  // namespace signmap::ocr_service
