// SlamServiceImpl — the gRPC adapter of signmap.v1.SlamService: a registry of
// SlamSession objects (one per robot) and the map-service client that loads
// LOCALIZATION grids and stores MAPPING results.
//
// Each unary RPC: parse names → convert (conversions.h) → call the session →
// convert → map the status. Track is a stream handler (TrackStream in the
// .cc) bound to one session for its lifetime.
//
// Persistence of a MAPPING session (grid + laser keyframes) happens on
// DeleteSession and, from the Track stream's thread, every
// options.persist_every_scans accepted scans; a failing periodic store is
// logged and retried at the next period (the stream goes on). The visual
// map (keyframes + map points) is stored on DeleteSession only: bundle
// adjustment keeps moving it while the session runs.
//
// Thread safety: gRPC calls the methods concurrently. The registry has its
// own mutex (held only for lookups and inserts); each session locks itself,
// so sessions never wait for each other.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "services/runtime/json_logger.h"
#include "services/slam/map_client.h"
#include "services/slam/slam_session.h"
#include "signmap/v1/slam_service.grpc.pb.h"

namespace signmap::slam_service {

struct SlamServiceOptions {
  SessionOptions session;
  // Most live sessions; CreateSession beyond is RESOURCE_EXHAUSTED.
  int max_sessions = 64;
  // MAPPING: store grid + new keyframes every this many accepted scans
  // (10 Hz → every ~50 s); 0 = only on DeleteSession.
  int persist_every_scans = 500;
  // Visual keyframes / map points per map-service batch (at most 10,000).
  int visual_batch_size = 5000;
  absl::Status Validate() const;
};

class SlamServiceImpl final : public v1::SlamService::Service {
 public:
  // `map_client` and `logger` are not owned and must outlive the service.
  SlamServiceImpl(MapClient* map_client, runtime::JsonLogger* logger,
                  const SlamServiceOptions& options = {})
      : map_client_(map_client), logger_(logger), options_(options) {}

  grpc::Status CreateSession(grpc::ServerContext* context, const v1::CreateSessionRequest* request,
                             v1::CreateSessionResponse* response) override;
  grpc::Status GetSession(grpc::ServerContext* context, const v1::GetSessionRequest* request,
                          v1::GetSessionResponse* response) override;
  grpc::Status ListSessions(grpc::ServerContext* context, const v1::ListSessionsRequest* request,
                            v1::ListSessionsResponse* response) override;
  grpc::Status DeleteSession(grpc::ServerContext* context, const v1::DeleteSessionRequest* request,
                             v1::DeleteSessionResponse* response) override;
  grpc::Status Track(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::TrackResponse, v1::TrackRequest>* stream) override;
  grpc::Status GetTrajectory(grpc::ServerContext* context, const v1::GetTrajectoryRequest* request,
                             v1::GetTrajectoryResponse* response) override;
  grpc::Status GetOccupancyGrid(grpc::ServerContext* context,
                                const v1::SlamServiceGetOccupancyGridRequest* request,
                                v1::SlamServiceGetOccupancyGridResponse* response) override;
  grpc::Status RecognizePlace(grpc::ServerContext* context,
                              const v1::RecognizePlaceRequest* request,
                              v1::RecognizePlaceResponse* response) override;

 private:
  // The session named "sessions/{id}" in `name`; NOT_FOUND / INVALID_ARGUMENT.
  absl::StatusOr<std::shared_ptr<SlamSession>> Find(const std::string& name,
                                                    const std::string& field) const;
  // Stores the pending results of a MAPPING session (serialised per session
  // by persist_mu_); with `include_visual` also the visual map.
  absl::Status Persist(SlamSession* session, bool include_visual);
  // FAILED_PRECONDITION "session.map: …" when `config` is MAPPING and
  // another live or pending MAPPING session maps the same map while either
  // of them has a camera (their visual map and grid would be anchored in
  // different frames). Laser-only MAPPING sessions may share a map (each
  // stores grid versions).
  absl::Status CheckNoOverlappingMapping(const SessionConfig& config) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The refusal of a MAPPING session on a map that already holds a visual
  // map (counts.visual_keyframes > 0): FAILED_PRECONDITION "session.map: …".
  absl::Status VisualMapExists(const SessionConfig& config,
                               const MapClient::MapCounts& counts) const;

  MapClient* const map_client_;
  runtime::JsonLogger* const logger_;
  const SlamServiceOptions options_;

  mutable absl::Mutex mu_;
  std::map<std::string, std::shared_ptr<SlamSession>> sessions_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::string> robot_sessions_ ABSL_GUARDED_BY(mu_);  // robot → session id
  // Ids being created (the map-service calls run outside mu_).
  struct PendingSession {
    std::string robot_id;
    std::string map_id;
    SessionMode mode = SessionMode::kMapping;
    bool camera = false;
  };
  std::map<std::string, PendingSession> pending_ ABSL_GUARDED_BY(mu_);  // by session id
  absl::Mutex persist_mu_;
};

}  // namespace signmap::slam_service
