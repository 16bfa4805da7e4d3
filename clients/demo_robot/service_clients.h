// Typed clients of the three services the demo robot uses, over the
// generated stubs: every unary call has a deadline and returns
// absl::Status / StatusOr with the service's status code kept and the call
// named ("map-service SearchPlaces(maps/x): …"). The two streams get small
// classes of their own: SlamTrackStream (lock-step scan → ScanResult) and
// OcrFrameStream (frames written from one thread, results read on a
// background thread, in completion order).
//
// Frames and units: as the protos (map frame REP-103, metres, radians).
// Thread safety: the unary clients are thread-safe (the stubs are);
// SlamTrackStream is for one thread; OcrFrameStream's Send/Poll/Finish are
// for one thread (its reader thread is internal).
#pragma once

#include <grpcpp/grpcpp.h>

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "signmap/v1/map_service.grpc.pb.h"
#include "signmap/v1/ocr_service.grpc.pb.h"
#include "signmap/v1/slam_service.grpc.pb.h"

namespace signmap::demo_robot {

// grpc::Status → absl::Status with the same code; `what` prefixes the message.
absl::Status FromGrpc(const grpc::Status& status, const std::string& what);

// An insecure channel to `address` ("host:port"), waited for up to `timeout`.
// UNAVAILABLE when it does not connect in time.
absl::StatusOr<std::shared_ptr<grpc::Channel>> Connect(const std::string& address,
                                                       absl::Duration timeout);

class MapServiceClient {
 public:
  MapServiceClient(std::shared_ptr<grpc::Channel> channel, absl::Duration timeout)
      : stub_(v1::MapService::NewStub(channel)), timeout_(timeout) {}

  // Deletes map `map_id` if it exists (NOT_FOUND is OK), then creates it.
  absl::Status RecreateMap(const std::string& map_id, const std::string& display_name);
  absl::StatusOr<v1::Map> GetMap(const std::string& map_id);
  absl::StatusOr<v1::BatchCreateTextObservationsResponse> AddObservations(
      const std::string& map_id, const std::string& request_id,
      const std::vector<v1::TextObservation>& observations);
  // Best matches first; empty when nothing matches.
  absl::StatusOr<std::vector<v1::PlaceMatch>> SearchPlaces(const std::string& map_id,
                                                           const std::string& query,
                                                           int max_results = 5);
  // Every landmark of the map (all pages).
  absl::StatusOr<std::vector<v1::TextLandmark>> ListLandmarks(const std::string& map_id);
  // The latest occupancy grid.
  absl::StatusOr<v1::OccupancyGrid> GetLatestGrid(const std::string& map_id);

 private:
  void Prepare(grpc::ClientContext* context) const;
  std::unique_ptr<v1::MapService::Stub> stub_;
  absl::Duration timeout_;
};

class SlamServiceClient {
 public:
  SlamServiceClient(std::shared_ptr<grpc::Channel> channel, absl::Duration timeout)
      : stub_(v1::SlamService::NewStub(channel)), timeout_(timeout) {}

  absl::StatusOr<v1::Session> CreateSession(const std::string& session_id,
                                            const v1::Session& session);
  // Ends the session; a MAPPING session stores its grid and keyframes first.
  absl::StatusOr<v1::Session> DeleteSession(const std::string& session_id);
  v1::SlamService::Stub* stub() { return stub_.get(); }

 private:
  std::unique_ptr<v1::SlamService::Stub> stub_;
  absl::Duration timeout_;
};

// One Track stream, used in lock step: Scan() writes the odometry reading and
// the scan taken at the same time and waits for the scan's result.
class SlamTrackStream {
 public:
  // Opens the stream for "sessions/{session_id}"; `stream_timeout` bounds the
  // whole stream.
  static absl::StatusOr<std::unique_ptr<SlamTrackStream>> Open(SlamServiceClient* client,
                                                               const std::string& session_id,
                                                               absl::Duration stream_timeout);
  ~SlamTrackStream();

  // Sends `odometry` then `scan` and returns the scan's result. A TrackError
  // for either comes back as its status (the stream goes on).
  absl::StatusOr<v1::ScanResult> Scan(const v1::Odometry& odometry, const v1::LaserScan& scan);
  // Half-closes, reads the StreamEnd (doors still open at the end) and the
  // final status.
  absl::StatusOr<v1::StreamEnd> Finish();

 private:
  SlamTrackStream() = default;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::TrackRequest, v1::TrackResponse>> stream_;
  std::string session_name_;
  int64_t sent_ = 0;
  bool first_ = true, finished_ = false;
};

// One StreamReadSigns stream: frames go out with Send (which blocks under
// the server's flow control), results are collected by a reader thread and
// taken with Poll (non-blocking) or Finish (all the rest).
class OcrFrameStream {
 public:
  static absl::StatusOr<std::unique_ptr<OcrFrameStream>> Open(
      std::shared_ptr<grpc::Channel> channel, absl::Duration stream_timeout);
  ~OcrFrameStream();

  // Sends one JPEG/PNG frame as request `request_id` with `options`.
  absl::Status Send(uint64_t request_id, std::string encoded_image, const v1::ReadOptions& options);
  // The responses received so far (completion order), removed from the queue.
  std::vector<v1::StreamReadSignsResponse> Poll();
  // Half-closes, waits for every pending response and the stream's status;
  // returns the responses not yet polled.
  absl::StatusOr<std::vector<v1::StreamReadSignsResponse>> Finish();

 private:
  OcrFrameStream() = default;
  void ReadLoop();

  std::unique_ptr<v1::OcrService::Stub> stub_;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::StreamReadSignsRequest, v1::StreamReadSignsResponse>>
      stream_;
  std::thread reader_;
  absl::Mutex mu_;
  std::deque<v1::StreamReadSignsResponse> received_ ABSL_GUARDED_BY(mu_);
  bool finished_ = false;
};

}  // namespace signmap::demo_robot
