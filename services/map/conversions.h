// Conversions between signmap.v1 MapService messages and the domain types of
// libs/semantic_map, plus resource names and status mapping.
//
// FromProto functions check only what the domain cannot see (required
// message fields, resource-name syntax, byte layouts) and name the field in
// the API's terms; value ranges are validated by the domain
// (libs/semantic_map/validation.h). Thread safety: pure functions.
#pragma once

#include <grpcpp/grpcpp.h>

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "google/protobuf/timestamp.pb.h"
#include "libs/semantic_map/map_types.h"
#include "libs/semantic_map/semantic_map.h"
#include "signmap/v1/map_service.pb.h"

namespace signmap::map_service {

// absl::Status → grpc::Status with the same code and message.
grpc::Status ToGrpcStatus(const absl::Status& status);

// "maps/{map}" → map id. INVALID_ARGUMENT "<field>: …" otherwise (the id
// itself is validated by the domain).
absl::StatusOr<std::string> ParseMapName(absl::string_view name, absl::string_view field);
std::string MapName(absl::string_view map_id);

// Timestamps; an unset Timestamp is the Unix epoch and vice versa.
absl::Time FromProto(const google::protobuf::Timestamp& t);
void ToProto(absl::Time t, google::protobuf::Timestamp* out);

void ToProto(const semantic_map::MapInfo& map, v1::Map* out);

// `field` is the path of the message in the request, e.g. "observations[3]".
absl::StatusOr<semantic_map::TextObservation> FromProto(const v1::TextObservation& in,
                                                        absl::string_view field);
void ToProto(const semantic_map::TextObservation& in, absl::string_view map_id,
             v1::TextObservation* out);
void ToProto(const semantic_map::TextLandmark& in, absl::string_view map_id, v1::TextLandmark* out);

// Features are copied as they are (ValidateKeyframes checks them).
semantic_map::Keyframe FromProto(const v1::Keyframe& in);
void ToProto(const semantic_map::Keyframe& in, absl::string_view map_id, v1::Keyframe* out);

// `field` is the path of the point in the request, e.g. "map_points[3]";
// INVALID_ARGUMENT "<field>.position: required" without a position.
absl::StatusOr<semantic_map::MapPoint> FromProto(const v1::MapPoint& in, absl::string_view field);
void ToProto(const semantic_map::MapPoint& in, absl::string_view map_id, v1::MapPoint* out);

// Cells are copied byte for byte (as int8).
semantic_map::OccupancyGrid FromProto(const v1::OccupancyGrid& in);
void ToProto(const semantic_map::OccupancyGrid& in, v1::OccupancyGrid* out);

void ToProto(const semantic_map::TopologicalGraph& in, absl::string_view map_id,
             v1::TopologicalGraph* out);

}  // namespace signmap::map_service
