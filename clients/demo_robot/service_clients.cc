#include "clients/demo_robot/service_clients.h"

#include <grpcpp/grpcpp.h>

#include <chrono>

#include "absl/strings/str_cat.h"

namespace signmap::demo_robot {
namespace {

std::chrono::system_clock::time_point Deadline(absl::Duration timeout) {
  return std::chrono::system_clock::now() + absl::ToChronoMilliseconds(timeout);
}

std::string MapName(const std::string& map_id) { return "maps/" + map_id; }

}  // namespace

absl::Status FromGrpc(const grpc::Status& status, const std::string& what) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                      absl::StrCat(what, ": ", status.error_message()));
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> Connect(const std::string& address,
                                                       absl::Duration timeout) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
  if (!channel->WaitForConnected(Deadline(timeout))) {
    return absl::UnavailableError(
        absl::StrCat(address, ": not reachable within ", absl::FormatDuration(timeout)));
  }
  return channel;
}

// ---- MapServiceClient ----

void MapServiceClient::Prepare(grpc::ClientContext* context) const {
  context->set_deadline(Deadline(timeout_));
}

absl::Status MapServiceClient::RecreateMap(const std::string& map_id,
                                           const std::string& display_name) {
  {
    grpc::ClientContext ctx;
    Prepare(&ctx);
    v1::DeleteMapRequest req;
    req.set_name(MapName(map_id));
    v1::DeleteMapResponse resp;
    const grpc::Status s = stub_->DeleteMap(&ctx, req, &resp);
    if (!s.ok() && s.error_code() != grpc::StatusCode::NOT_FOUND) {
      return FromGrpc(s, "map-service DeleteMap(" + MapName(map_id) + ")");
    }
  }
  grpc::ClientContext ctx;
  Prepare(&ctx);
  v1::CreateMapRequest req;
  req.set_map_id(map_id);
  req.mutable_map()->set_display_name(display_name);
  v1::CreateMapResponse resp;
  return FromGrpc(stub_->CreateMap(&ctx, req, &resp), "map-service CreateMap(" + map_id + ")");
}

absl::StatusOr<v1::Map> MapServiceClient::GetMap(const std::string& map_id) {
  grpc::ClientContext ctx;
  Prepare(&ctx);
  v1::GetMapRequest req;
  req.set_name(MapName(map_id));
  v1::GetMapResponse resp;
  if (absl::Status s =
          FromGrpc(stub_->GetMap(&ctx, req, &resp), "map-service GetMap(" + req.name() + ")");
      !s.ok()) {
    return s;
  }
  return resp.map();
}

absl::StatusOr<v1::BatchCreateTextObservationsResponse> MapServiceClient::AddObservations(
    const std::string& map_id, const std::string& request_id,
    const std::vector<v1::TextObservation>& observations) {
  grpc::ClientContext ctx;
  Prepare(&ctx);
  v1::BatchCreateTextObservationsRequest req;
  req.set_parent(MapName(map_id));
  req.set_request_id(request_id);
  for (const v1::TextObservation& o : observations) *req.add_observations() = o;
  v1::BatchCreateTextObservationsResponse resp;
  if (absl::Status s = FromGrpc(stub_->BatchCreateTextObservations(&ctx, req, &resp),
                                "map-service BatchCreateTextObservations(" + req.parent() + ")");
      !s.ok()) {
    return s;
  }
  return resp;
}

absl::StatusOr<std::vector<v1::PlaceMatch>> MapServiceClient::SearchPlaces(
    const std::string& map_id, const std::string& query, int max_results) {
  grpc::ClientContext ctx;
  Prepare(&ctx);
  v1::SearchPlacesRequest req;
  req.set_parent(MapName(map_id));
  req.set_query(query);
  req.set_max_results(max_results);
  v1::SearchPlacesResponse resp;
  if (absl::Status s =
          FromGrpc(stub_->SearchPlaces(&ctx, req, &resp),
                   absl::StrCat("map-service SearchPlaces(", req.parent(), ", \"", query, "\")"));
      !s.ok()) {
    return s;
  }
  return std::vector<v1::PlaceMatch>(resp.matches().begin(), resp.matches().end());
}

absl::StatusOr<std::vector<v1::TextLandmark>> MapServiceClient::ListLandmarks(
    const std::string& map_id) {
  std::vector<v1::TextLandmark> out;
  std::string token;
  do {
    grpc::ClientContext ctx;
    Prepare(&ctx);
    v1::ListTextLandmarksRequest req;
    req.set_parent(MapName(map_id));
    req.set_page_size(1000);
    req.set_page_token(token);
    v1::ListTextLandmarksResponse resp;
    if (absl::Status s = FromGrpc(stub_->ListTextLandmarks(&ctx, req, &resp),
                                  "map-service ListTextLandmarks(" + req.parent() + ")");
        !s.ok()) {
      return s;
    }
    out.insert(out.end(), resp.text_landmarks().begin(), resp.text_landmarks().end());
    token = resp.next_page_token();
  } while (!token.empty());
  return out;
}

absl::StatusOr<v1::OccupancyGrid> MapServiceClient::GetLatestGrid(const std::string& map_id) {
  grpc::ClientContext ctx;
  Prepare(&ctx);
  v1::GetOccupancyGridRequest req;
  req.set_parent(MapName(map_id));
  v1::GetOccupancyGridResponse resp;
  if (absl::Status s = FromGrpc(stub_->GetOccupancyGrid(&ctx, req, &resp),
                                "map-service GetOccupancyGrid(" + req.parent() + ")");
      !s.ok()) {
    return s;
  }
  return resp.grid();
}

// ---- SlamServiceClient ----

absl::StatusOr<v1::Session> SlamServiceClient::CreateSession(const std::string& session_id,
                                                             const v1::Session& session) {
  grpc::ClientContext ctx;
  ctx.set_deadline(Deadline(timeout_));
  v1::CreateSessionRequest req;
  req.set_session_id(session_id);
  *req.mutable_session() = session;
  v1::CreateSessionResponse resp;
  if (absl::Status s = FromGrpc(stub_->CreateSession(&ctx, req, &resp),
                                "slam-service CreateSession(" + session_id + ")");
      !s.ok()) {
    return s;
  }
  return resp.session();
}

absl::StatusOr<v1::Session> SlamServiceClient::DeleteSession(const std::string& session_id) {
  grpc::ClientContext ctx;
  ctx.set_deadline(Deadline(timeout_));
  v1::DeleteSessionRequest req;
  req.set_name("sessions/" + session_id);
  v1::DeleteSessionResponse resp;
  if (absl::Status s = FromGrpc(stub_->DeleteSession(&ctx, req, &resp),
                                "slam-service DeleteSession(" + req.name() + ")");
      !s.ok()) {
    return s;
  }
  return resp.session();
}

// ---- SlamTrackStream ----

absl::StatusOr<std::unique_ptr<SlamTrackStream>> SlamTrackStream::Open(
    SlamServiceClient* client, const std::string& session_id, absl::Duration stream_timeout) {
  std::unique_ptr<SlamTrackStream> s(new SlamTrackStream());
  s->context_.set_deadline(Deadline(stream_timeout));
  s->session_name_ = "sessions/" + session_id;
  s->stream_ = client->stub()->Track(&s->context_);
  if (!s->stream_) return absl::InternalError("slam-service Track: no stream");
  return s;
}

SlamTrackStream::~SlamTrackStream() {
  if (stream_ && !finished_) {
    context_.TryCancel();
    stream_->Finish().ok();
  }
}

absl::StatusOr<v1::ScanResult> SlamTrackStream::Scan(const v1::Odometry& odometry,
                                                     const v1::LaserScan& scan) {
  v1::TrackRequest odo_req;
  if (first_) odo_req.set_session(session_name_);
  first_ = false;
  *odo_req.mutable_odometry() = odometry;
  v1::TrackRequest scan_req;
  *scan_req.mutable_scan() = scan;
  const int64_t odo_index = sent_, scan_index = sent_ + 1;
  if (!stream_->Write(odo_req) || !stream_->Write(scan_req)) {
    finished_ = true;
    return FromGrpc(stream_->Finish(), "slam-service Track (write)");
  }
  sent_ += 2;
  absl::Status odometry_error = absl::OkStatus();
  v1::TrackResponse resp;
  while (stream_->Read(&resp)) {
    if (resp.has_error()) {
      const absl::Status e(static_cast<absl::StatusCode>(resp.error().code()),
                           "slam-service Track: " + resp.error().message());
      if (resp.request_index() == odo_index) {
        odometry_error = e;
        continue;
      }
      if (resp.request_index() == scan_index) return e;
      continue;
    }
    if (resp.has_scan_result() && resp.request_index() == scan_index) {
      if (!odometry_error.ok()) return odometry_error;
      return resp.scan_result();
    }
  }
  finished_ = true;
  return FromGrpc(stream_->Finish(), "slam-service Track (read)");
}

absl::StatusOr<v1::StreamEnd> SlamTrackStream::Finish() {
  if (finished_) return absl::FailedPreconditionError("slam-service Track: stream already ended");
  finished_ = true;
  stream_->WritesDone();
  v1::StreamEnd end;
  v1::TrackResponse resp;
  while (stream_->Read(&resp)) {
    if (resp.has_stream_end()) end = resp.stream_end();
  }
  if (absl::Status s = FromGrpc(stream_->Finish(), "slam-service Track"); !s.ok()) return s;
  return end;
}

// ---- OcrFrameStream ----

absl::StatusOr<std::unique_ptr<OcrFrameStream>> OcrFrameStream::Open(
    std::shared_ptr<grpc::Channel> channel, absl::Duration stream_timeout) {
  std::unique_ptr<OcrFrameStream> s(new OcrFrameStream());
  s->stub_ = v1::OcrService::NewStub(channel);
  s->context_.set_deadline(Deadline(stream_timeout));
  s->stream_ = s->stub_->StreamReadSigns(&s->context_);
  if (!s->stream_) return absl::InternalError("ocr-service StreamReadSigns: no stream");
  s->reader_ = std::thread([p = s.get()] { p->ReadLoop(); });
  return s;
}

OcrFrameStream::~OcrFrameStream() {
  if (!finished_ && stream_) {
    context_.TryCancel();
    if (reader_.joinable()) reader_.join();
    stream_->Finish().ok();
  } else if (reader_.joinable()) {
    reader_.join();
  }
}

void OcrFrameStream::ReadLoop() {
  v1::StreamReadSignsResponse resp;
  while (stream_->Read(&resp)) {
    absl::MutexLock lock(&mu_);
    received_.push_back(std::move(resp));
    resp = v1::StreamReadSignsResponse();
  }
}

absl::Status OcrFrameStream::Send(uint64_t request_id, std::string encoded_image,
                                  const v1::ReadOptions& options) {
  v1::StreamReadSignsRequest req;
  req.set_request_id(request_id);
  req.mutable_read()->mutable_image()->set_content(std::move(encoded_image));
  req.mutable_read()->mutable_image()->set_encoding(v1::PIXEL_ENCODING_JPEG_OR_PNG);
  *req.mutable_read()->mutable_options() = options;
  if (!stream_->Write(req)) {
    return absl::UnavailableError("ocr-service StreamReadSigns: the stream ended while writing");
  }
  return absl::OkStatus();
}

std::vector<v1::StreamReadSignsResponse> OcrFrameStream::Poll() {
  absl::MutexLock lock(&mu_);
  std::vector<v1::StreamReadSignsResponse> out(std::make_move_iterator(received_.begin()),
                                               std::make_move_iterator(received_.end()));
  received_.clear();
  return out;
}

absl::StatusOr<std::vector<v1::StreamReadSignsResponse>> OcrFrameStream::Finish() {
  if (finished_)
    return absl::FailedPreconditionError("ocr-service StreamReadSigns: already finished");
  finished_ = true;
  stream_->WritesDone();
  reader_.join();
  if (absl::Status s = FromGrpc(stream_->Finish(), "ocr-service StreamReadSigns"); !s.ok())
    return s;
  return Poll();
}

}  // namespace signmap::demo_robot
