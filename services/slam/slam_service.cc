#include "services/slam/slam_service.h"

#include <cmath>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "services/slam/camera_image.h"
#include "services/slam/conversions.h"
#include "services/slam/visual_map_check.h"

namespace signmap::slam_service {
namespace {

grpc::Status ToGrpc(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()));
}

grpc::Status Invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

// [a-z][a-z0-9-]{0,62}, not ending in '-' (map-service's map id rule).
bool IsValidId(const std::string& id) {
  if (id.empty() || id.size() > 63 || id[0] < 'a' || id[0] > 'z' || id.back() == '-') return false;
  for (char c : id) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) return false;
  }
  return true;
}

// The {id} of "<collection>/{id}".
absl::StatusOr<std::string> ParseName(const std::string& name, const std::string& collection,
                                      const std::string& field) {
  const std::string prefix = collection + "/";
  if (!absl::StartsWith(name, prefix) || !IsValidId(name.substr(prefix.size()))) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": \"", name, "\" is not \"", prefix,
                                                   "{id}\" with id [a-z][a-z0-9-]{0,62}"));
  }
  return name.substr(prefix.size());
}

bool Finite(const v1::Pose2& p) {
  return std::isfinite(p.x_m()) && std::isfinite(p.y_m()) && std::isfinite(p.yaw_rad());
}

absl::StatusOr<SessionConfig> ConfigFromRequest(const v1::CreateSessionRequest& r) {
  SessionConfig c;
  if (!IsValidId(r.session_id())) {
    return absl::InvalidArgumentError(
        absl::StrCat("session_id: \"", r.session_id(), "\" must match [a-z][a-z0-9-]{0,62}"));
  }
  c.session_id = r.session_id();
  const v1::Session& s = r.session();
  if (s.robot_id().empty() || s.robot_id().size() > 128) {
    return absl::InvalidArgumentError("session.robot_id: must be 1..128 characters");
  }
  for (char ch : s.robot_id()) {
    if (ch < 0x21 || ch > 0x7e) {
      return absl::InvalidArgumentError("session.robot_id: printable ASCII only, no spaces");
    }
  }
  c.robot_id = s.robot_id();
  if (s.mode() == v1::SESSION_MODE_MAPPING) {
    c.mode = SessionMode::kMapping;
  } else if (s.mode() == v1::SESSION_MODE_LOCALIZATION) {
    c.mode = SessionMode::kLocalization;
  } else {
    return absl::InvalidArgumentError("session.mode: must be MAPPING or LOCALIZATION");
  }
  if (!s.has_laser()) return absl::InvalidArgumentError("session.laser: required");
  if (s.laser().has_mount() && !Finite(s.laser().mount())) {
    return absl::InvalidArgumentError("session.laser.mount: not finite");
  }
  c.laser = LaserFromProto(s.laser());
  if (absl::Status st = c.laser.Validate(); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("session.", st.message()));
  }
  absl::StatusOr<std::string> map = ParseName(s.map(), "maps", "session.map");
  if (!map.ok()) return map.status();
  c.map_id = *map;
  if (s.has_initial_pose()) {
    if (c.mode == SessionMode::kMapping) {
      return absl::InvalidArgumentError(
          "session.initial_pose: must be unset for MAPPING (map = odom at the first scan)");
    }
    if (!Finite(s.initial_pose())) {
      return absl::InvalidArgumentError("session.initial_pose: not finite");
    }
    c.initial_T_map_base = PoseFromProto(s.initial_pose());
  }
  if (s.has_camera()) {
    absl::StatusOr<CameraGeometry> camera = CameraFromProto(s.camera(), "session.camera");
    if (!camera.ok()) return camera.status();
    c.camera = *camera;
    const std::string& id = s.camera().camera_id();
    if (id.size() > 128) {
      return absl::InvalidArgumentError("session.camera.camera_id: longer than 128 characters");
    }
    for (char ch : id) {
      if (ch < 0x21 || ch > 0x7e) {
        return absl::InvalidArgumentError(
            "session.camera.camera_id: printable ASCII only, no spaces");
      }
    }
    c.camera_id = id;
  }
  c.create_time_ns = absl::ToUnixNanos(absl::Now());
  return c;
}

absl::StatusOr<int64_t> ParsePageToken(const std::string& token) {
  if (token.empty()) return 0;
  int64_t v = 0;
  if (!absl::SimpleAtoi(token, &v) || v < 0) {
    return absl::InvalidArgumentError("page_token: not a token from a previous page");
  }
  return v;
}

}  // namespace

namespace {

// The planar part of a 3D base pose: x, y and the heading of its x axis.
Pose2D PlanarPose(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.linear().col(0);
  return {T.translation().x(), T.translation().y(), std::atan2(x.y(), x.x())};
}

absl::StatusOr<CameraOutcome> HandleCameraFrame(SlamSession* session, const v1::CameraFrame& frame) {
  if (!session->has_camera()) {
    session->CountRejected();
    return absl::InvalidArgumentError(
        "camera_frame: the session has no camera (set session.camera in CreateSession)");
  }
  absl::StatusOr<int64_t> stamp =
      StampFromProto(frame.stamp(), frame.has_stamp(), "camera_frame.stamp");
  absl::StatusOr<cv::Mat> grey = absl::InvalidArgumentError("camera_frame.image: required");
  if (stamp.ok() && frame.has_image()) {
    const CameraIntrinsics& k = session->config().camera->intrinsics;
    grey = DecodeCameraImage(frame.image(), k.width_px, k.height_px, "camera_frame.image");
  }
  if (!stamp.ok() || !grey.ok()) {
    session->CountRejected();
    return stamp.ok() ? grey.status() : stamp.status();
  }
  return session->AddCameraFrame(*stamp, *grey);
}

}  // namespace

absl::Status SlamServiceOptions::Validate() const {
  if (absl::Status s = session.Validate(); !s.ok()) return s;
  if (max_sessions < 1) return absl::InvalidArgumentError("max_sessions: must be >= 1");
  if (visual_batch_size < 1 || visual_batch_size > 10000) {
    return absl::InvalidArgumentError("visual_batch_size: must be in [1, 10000]");
  }
  if (persist_every_scans < 0) {
    return absl::InvalidArgumentError("persist_every_scans: must be >= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<SlamSession>> SlamServiceImpl::Find(const std::string& name,
                                                                   const std::string& field) const {
  absl::StatusOr<std::string> id = ParseName(name, "sessions", field);
  if (!id.ok()) return id.status();
  absl::MutexLock lock(&mu_);
  auto it = sessions_.find(*id);
  if (it == sessions_.end()) return absl::NotFoundError(absl::StrCat(field, ": no session ", name));
  return it->second;
}

grpc::Status SlamServiceImpl::CreateSession(grpc::ServerContext*,
                                            const v1::CreateSessionRequest* request,
                                            v1::CreateSessionResponse* response) {
  absl::StatusOr<SessionConfig> config = ConfigFromRequest(*request);
  if (!config.ok()) return ToGrpc(config.status());
  {
    absl::MutexLock lock(&mu_);
    if (sessions_.count(config->session_id) || pending_.count(config->session_id)) {
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          absl::StrCat("session_id: sessions/", config->session_id, " exists"));
    }
    bool robot_busy = robot_sessions_.count(config->robot_id) > 0;
    for (const auto& [id, p] : pending_) robot_busy |= p.robot_id == config->robot_id;
    if (robot_busy) {
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          absl::StrCat("session.robot_id: robot \"", config->robot_id,
                                       "\" already has a session; delete it first"));
    }
    if (static_cast<int>(sessions_.size() + pending_.size()) >= options_.max_sessions) {
      return grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          absl::StrCat("the server holds its maximum of ", options_.max_sessions, " sessions"));
    }
    if (absl::Status s = CheckNoOverlappingMapping(*config); !s.ok()) return ToGrpc(s);
    pending_[config->session_id] = {config->robot_id, config->map_id, config->mode,
                                    config->camera.has_value()};
  }
  // map-service calls outside the registry lock.
  absl::StatusOr<std::unique_ptr<SlamSession>> session;
  if (config->mode == SessionMode::kMapping) {
    absl::StatusOr<MapClient::MapCounts> counts = map_client_->EnsureMap(config->map_id);
    if (counts.ok() && counts->visual_keyframes > 0) counts = VisualMapExists(*config, *counts);
    // Keyframe and map point ids continue after the map's existing ones.
    session = counts.ok() ? SlamSession::CreateMapping(*config, options_.session,
                                                       counts->keyframes + 1,
                                                       counts->map_points + 1)
                          : absl::StatusOr<std::unique_ptr<SlamSession>>(counts.status());
  } else {
    absl::StatusOr<MapClient::LoadedGrid> grid = map_client_->LoadGrid(config->map_id);
    // With a camera: the stored visual map too (CreateLocalization refuses an
    // empty one with FAILED_PRECONDITION naming session.camera).
    absl::StatusOr<MapClient::LoadedVisualMap> visual = MapClient::LoadedVisualMap{};
    if (grid.ok() && config->camera) visual = map_client_->LoadVisualMap(config->map_id);
    if (grid.ok() && config->camera && visual.ok()) {
      // The stored keypoints are pixels of the mapping camera.
      if (absl::Status st = CheckCameraMatchesStoredMap(config->camera->intrinsics,
                                                        config->camera_id, config->map_id,
                                                        visual->cameras);
          !st.ok()) {
        visual = st;
      }
    }
    if (!grid.ok()) {
      session = grid.status();
    } else if (!visual.ok()) {
      session = visual.status();
    } else {
      session = SlamSession::CreateLocalization(*config, options_.session, grid->grid,
                                                grid->version,
                                                config->camera ? &visual->data : nullptr);
      if (session.ok() && config->camera) {
        logger_->Info("visual map loaded",
                      {{"session", config->session_id},
                       {"map", config->map_id},
                       {"keyframes", absl::StrCat(visual->data.keyframes.size())},
                       {"map_points", absl::StrCat(visual->data.points.size())},
                       {"dropped_links", absl::StrCat(visual->dropped_links)}});
      }
    }
  }
  absl::MutexLock lock(&mu_);
  pending_.erase(config->session_id);
  if (!session.ok()) return ToGrpc(session.status());
  std::shared_ptr<SlamSession> shared = *std::move(session);
  sessions_[config->session_id] = shared;
  robot_sessions_[config->robot_id] = config->session_id;
  SessionStateToProto(shared->State(), response->mutable_session());
  logger_->Info("session created",
                {{"session", config->session_id},
                 {"robot", config->robot_id},
                 {"map", config->map_id},
                 {"mode", config->mode == SessionMode::kMapping ? "mapping" : "localization"}});
  return grpc::Status::OK;
}

grpc::Status SlamServiceImpl::GetSession(grpc::ServerContext*, const v1::GetSessionRequest* request,
                                         v1::GetSessionResponse* response) {
  absl::StatusOr<std::shared_ptr<SlamSession>> session = Find(request->name(), "name");
  if (!session.ok()) return ToGrpc(session.status());
  SessionStateToProto((*session)->State(), response->mutable_session());
  return grpc::Status::OK;
}

grpc::Status SlamServiceImpl::ListSessions(grpc::ServerContext*,
                                           const v1::ListSessionsRequest* request,
                                           v1::ListSessionsResponse* response) {
  if (request->page_size() < 0) return Invalid("page_size: must be >= 0");
  const int size = request->page_size() == 0 ? 50 : std::min(request->page_size(), 1000);
  // The token is the last id of the previous page (ids sort as strings).
  if (!request->page_token().empty() && !IsValidId(request->page_token())) {
    return Invalid("page_token: not a token from a previous page");
  }
  std::vector<std::shared_ptr<SlamSession>> page;
  bool more = false;
  {
    absl::MutexLock lock(&mu_);
    auto it = request->page_token().empty() ? sessions_.begin()
                                            : sessions_.upper_bound(request->page_token());
    for (; it != sessions_.end(); ++it) {
      if (static_cast<int>(page.size()) == size) {
        more = true;
        break;
      }
      page.push_back(it->second);
    }
  }
  for (const auto& s : page) SessionStateToProto(s->State(), response->add_sessions());
  if (more) response->set_next_page_token(page.back()->config().session_id);
  return grpc::Status::OK;
}

absl::Status SlamServiceImpl::Persist(SlamSession* session, bool include_visual) {
  absl::MutexLock lock(&persist_mu_);
  const SessionConfig& c = session->config();
  if (include_visual && session->has_camera()) {
    // Another session (e.g. on another slam-service replica) may have stored
    // a visual map on this map since this one was created: two visual maps
    // anchored in different frames must not mix.
    absl::StatusOr<MapClient::MapCounts> counts = map_client_->GetCounts(c.map_id);
    if (!counts.ok()) return counts.status();
    const int64_t own = session->State().stored_visual_keyframe_count;
    if (counts->visual_keyframes > own) {
      return absl::FailedPreconditionError(absl::StrCat(
          "session.map: maps/", c.map_id, " now holds ", counts->visual_keyframes - own,
          " visual keyframes stored by another MAPPING session since this one started; this "
          "session's visual map is in a frame of its own and is not added (set discard_results, "
          "or DeleteMap that map and retry)"));
    }
    VisualMapExport visual = session->PendingVisualMap();
    visual.camera_id = c.camera_id.empty() ? c.robot_id + "/camera" : c.camera_id;
    visual.intrinsics = c.camera->intrinsics;
    if (absl::Status s = map_client_->PutVisualMap(
            c.map_id, "slam-" + c.session_id, visual,
            static_cast<size_t>(options_.visual_batch_size),
            [session](const std::vector<int64_t>& keyframes, const std::vector<int64_t>& points) {
              session->MarkVisualStored(keyframes, points);
            });
        !s.ok()) {
      return s;
    }
    if (!visual.keyframes.empty() || !visual.points.empty()) {
      logger_->Info("visual map stored", {{"session", c.session_id},
                                          {"map", c.map_id},
                                          {"keyframes", absl::StrCat(visual.keyframes.size())},
                                          {"map_points", absl::StrCat(visual.points.size())}});
    }
  }
  const PendingResults pending = session->Pending();
  if (pending.grid.cells.empty() && pending.keyframes.empty()) return absl::OkStatus();
  if (!pending.keyframes.empty()) {
    if (absl::Status s =
            map_client_->PutKeyframes(c.map_id, "slam-" + c.session_id, pending.keyframes);
        !s.ok()) {
      return s;
    }
  }
  int64_t version = 0;
  if (!pending.grid.cells.empty()) {
    absl::StatusOr<int64_t> v = map_client_->PutGrid(c.map_id, pending.grid);
    if (!v.ok()) return v.status();
    version = *v;
  }
  session->MarkStored(version, pending.keyframes_end);
  logger_->Info("session results stored", {{"session", c.session_id},
                                           {"map", c.map_id},
                                           {"grid_version", absl::StrCat(version)},
                                           {"keyframes", absl::StrCat(pending.keyframes.size())}});
  return absl::OkStatus();
}

grpc::Status SlamServiceImpl::DeleteSession(grpc::ServerContext*,
                                            const v1::DeleteSessionRequest* request,
                                            v1::DeleteSessionResponse* response) {
  absl::StatusOr<std::shared_ptr<SlamSession>> session = Find(request->name(), "name");
  if (!session.ok()) return ToGrpc(session.status());
  if ((*session)->config().mode == SessionMode::kMapping && !request->discard_results()) {
    if (absl::Status s = Persist(session->get(), /*include_visual=*/true); !s.ok()) {
      return ToGrpc(absl::Status(s.code(), absl::StrCat("storing the session's results failed "
                                                        "(the session is kept; retry or set "
                                                        "discard_results): ",
                                                        s.message())));
    }
  }
  {
    absl::MutexLock lock(&mu_);
    const std::string& id = (*session)->config().session_id;
    if (sessions_.erase(id) == 0) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          absl::StrCat("name: no session ", request->name()));
    }
    robot_sessions_.erase((*session)->config().robot_id);
  }
  (*session)->CancelStream();
  SessionStateToProto((*session)->State(), response->mutable_session());
  logger_->Info("session deleted", {{"session", (*session)->config().session_id}});
  return grpc::Status::OK;
}

grpc::Status SlamServiceImpl::Track(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::TrackResponse, v1::TrackRequest>* stream) {
  std::shared_ptr<SlamSession> session;
  std::string name;
  struct Detach {
    std::shared_ptr<SlamSession>* s;
    ~Detach() {
      if (*s) (*s)->DetachStream();
    }
  } detach{&session};
  v1::TrackRequest request;
  int64_t index = 0;
  for (; stream->Read(&request); ++index) {
    v1::TrackResponse response;
    response.set_request_index(index);
    auto reject = [&](const absl::Status& s) {
      response.mutable_error()->set_code(static_cast<int>(s.code()));
      response.mutable_error()->set_message(std::string(s.message()));
    };
    if (!session) {
      if (request.session().empty()) {
        return Invalid("session: required in the first TrackRequest");
      }
      absl::StatusOr<std::shared_ptr<SlamSession>> found = Find(request.session(), "session");
      if (!found.ok()) return ToGrpc(found.status());
      if (!(*found)->AttachStream([context] { context->TryCancel(); })) {
        return grpc::Status(
            grpc::StatusCode::FAILED_PRECONDITION,
            absl::StrCat("session: ", request.session(), " already has a Track stream"));
      }
      session = *std::move(found);
      name = request.session();
    }
    if (!request.session().empty() && request.session() != name) {
      session->CountRejected();
      reject(absl::InvalidArgumentError(
          absl::StrCat("session: \"", request.session(), "\" but this stream is ", name)));
    } else if (request.has_odometry()) {
      absl::StatusOr<OdometryInput> odom = OdometryFromProto(request.odometry());
      absl::Status s = odom.status();
      if (odom.ok()) {
        s = session->AddOdometry(*odom);
      } else {
        session->CountRejected();
      }
      if (s.ok()) continue;  // accepted odometry is not answered
      reject(s);
    } else if (request.has_scan()) {
      absl::StatusOr<ScanInput> scan = ScanFromProto(request.scan());
      absl::StatusOr<ScanOutcome> outcome =
          scan.ok() ? session->AddScan(*scan) : absl::StatusOr<ScanOutcome>(scan.status());
      if (!scan.ok()) session->CountRejected();
      if (outcome.ok()) {
        ScanOutcomeToProto(*outcome, response.mutable_scan_result());
      } else {
        reject(outcome.status());
      }
    } else if (request.has_camera_frame()) {
      absl::StatusOr<CameraOutcome> outcome = HandleCameraFrame(session.get(), request.camera_frame());
      if (outcome.ok()) {
        CameraOutcomeToProto(*outcome, response.mutable_camera_result());
        if (outcome->loop_closure) {
          const LoopClosure& c = *outcome->loop_closure;
          logger_->Info("visual loop closed",
                        {{"session", session->config().session_id},
                         {"keyframe", absl::StrCat(c.keyframe_id)},
                         {"loop_keyframe", absl::StrCat(c.loop_keyframe_id)},
                         {"correction_m", absl::StrFormat("%.3f", c.correction_m)},
                         {"correction_deg", absl::StrFormat("%.2f", c.correction_deg)}});
        }
      } else {
        reject(outcome.status());
      }
    } else {
      continue;  // nothing to answer
    }
    if (!stream->Write(response)) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
    }
    if (response.has_scan_result() && session->config().mode == SessionMode::kMapping &&
        options_.persist_every_scans > 0 &&
        session->ScansSinceStored() >= options_.persist_every_scans) {
      if (absl::Status s = Persist(session.get(), /*include_visual=*/false); !s.ok()) {
        logger_->Warn("periodic store failed; retrying at the next period",
                      {{"session", session->config().session_id}, {"error", s.ToString()}});
      }
    }
  }
  if (context->IsCancelled()) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the stream was cancelled");
  }
  if (session) {
    v1::TrackResponse end;
    end.set_request_index(index);
    v1::StreamEnd* stream_end = end.mutable_stream_end();
    for (const DoorAreaEvent& d : session->FlushDoors()) {
      DoorEventToProto(d, stream_end->add_door_events());
    }
    stream->Write(end);
  }
  return grpc::Status::OK;
}

grpc::Status SlamServiceImpl::GetTrajectory(grpc::ServerContext*,
                                            const v1::GetTrajectoryRequest* request,
                                            v1::GetTrajectoryResponse* response) {
  absl::StatusOr<std::shared_ptr<SlamSession>> session = Find(request->name(), "name");
  if (!session.ok()) return ToGrpc(session.status());
  if (request->page_size() < 0) return Invalid("page_size: must be >= 0");
  const int size = request->page_size() == 0 ? 1000 : std::min(request->page_size(), 10000);
  absl::StatusOr<int64_t> start = ParsePageToken(request->page_token());
  if (!start.ok()) return ToGrpc(start.status());
  int64_t next = -1;
  if (request->source() == v1::TRAJECTORY_SOURCE_CAMERA) {
    if (!(*session)->has_camera()) {
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                          "source: CAMERA but the session has no camera");
    }
    for (const CameraTrajectoryEntry& e :
         (*session)->CameraTrajectory(*start, size, request->keyframes_only(), &next)) {
      v1::TrajectoryPose* p = response->add_poses();
      *p->mutable_stamp() = StampToProto(e.stamp_ns);
      PoseToProto(PlanarPose(e.T_map_base), p->mutable_pose());
      p->set_matched(e.ok);
      p->set_keyframe(e.keyframe);
      Pose3ToProto(e.T_map_camera, p->mutable_camera_pose());
    }
    if (next >= 0) response->set_next_page_token(absl::StrCat(next));
    return grpc::Status::OK;
  }
  if (request->source() != v1::TRAJECTORY_SOURCE_UNSPECIFIED &&
      request->source() != v1::TRAJECTORY_SOURCE_LASER) {
    return Invalid(absl::StrCat("source: unknown value ", static_cast<int>(request->source())));
  }
  for (const TrajectoryEntry& e :
       (*session)->Trajectory(*start, size, request->keyframes_only(), &next)) {
    v1::TrajectoryPose* p = response->add_poses();
    *p->mutable_stamp() = StampToProto(e.stamp_ns);
    PoseToProto(e.T_map_base, p->mutable_pose());
    p->set_match_score(e.match_score);
    p->set_matched(e.matched);
    p->set_keyframe(e.keyframe_id > 0);
  }
  if (next >= 0) response->set_next_page_token(absl::StrCat(next));
  return grpc::Status::OK;
}

grpc::Status SlamServiceImpl::GetOccupancyGrid(
    grpc::ServerContext*, const v1::SlamServiceGetOccupancyGridRequest* request,
    v1::SlamServiceGetOccupancyGridResponse* response) {
  absl::StatusOr<std::shared_ptr<SlamSession>> session = Find(request->name(), "name");
  if (!session.ok()) return ToGrpc(session.status());
  const datasets::OccupancyGrid grid = (*session)->Grid();
  GridToProto(grid, response->mutable_grid());
  response->mutable_grid()->set_version((*session)->State().grid_version);
  response->set_occupied_threshold(0.65);
  response->set_free_threshold(0.25);
  if (request->include_pgm()) response->set_pgm(GridToPgm(grid));
  return grpc::Status::OK;
}

grpc::Status SlamServiceImpl::RecognizePlace(grpc::ServerContext*,
                                             const v1::RecognizePlaceRequest* request,
                                             v1::RecognizePlaceResponse* response) {
  absl::StatusOr<std::shared_ptr<SlamSession>> session = Find(request->name(), "name");
  if (!session.ok()) return ToGrpc(session.status());
  if (!(*session)->has_camera()) {
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        absl::StrCat("name: ", request->name(), " has no camera"));
  }
  if (request->max_results() < 0) return Invalid("max_results: must be >= 0");
  if (!(request->min_score() >= 0 && request->min_score() <= 1)) {
    return Invalid("min_score: must be in [0, 1]");
  }
  if (!request->has_image()) return Invalid("image: required");
  const CameraIntrinsics& k = (*session)->config().camera->intrinsics;
  absl::StatusOr<cv::Mat> grey = DecodeCameraImage(request->image(), k.width_px, k.height_px, "image");
  if (!grey.ok()) return ToGrpc(grey.status());
  const int max_results = request->max_results() == 0 ? 5 : std::min(request->max_results(), 100);
  absl::StatusOr<PlaceQueryResult> result =
      (*session)->RecognizePlace(*grey, max_results, request->min_score());
  if (!result.ok()) return ToGrpc(result.status());
  for (const PlaceCandidate& c : result->candidates) {
    v1::PlaceCandidate* p = response->add_candidates();
    p->set_keyframe_id(c.keyframe_id);
    p->set_score(c.score);
    Pose3ToProto(c.T_map_camera, p->mutable_camera_pose());
    Pose3ToProto(c.T_map_base, p->mutable_base_pose());
    *p->mutable_stamp() = StampToProto(c.stamp_ns);
  }
  response->set_feature_count(result->feature_count);
  response->set_keyframe_count(result->database_size);
  return grpc::Status::OK;
}

}  // namespace signmap::slam_service
