// signmap-slam-service — serves signmap.v1.SlamService: per-robot laser (and
// optionally camera) SLAM sessions (mapping and localization) that store and
// load their maps in map-service.
//
//   signmap-slam-service --listen_address 0.0.0.0:50054 --map_service_address map:50053
//       --vocabulary_path libs/vslam/data/sim_orb_k8_l4.bowv   (one line)
//
// Every flag has an environment mirror (SIGNMAP_MAP_SERVICE_ADDRESS, …; see
// --help). SIGTERM/SIGINT shut down gracefully (sessions live in memory: a
// MAPPING session not deleted before shutdown keeps only what its periodic
// stores wrote). Exit codes: 0 after a clean shutdown, 1 for bad flags, 3
// when the server cannot start.
#include <grpcpp/grpcpp.h>

#include <iostream>
#include <memory>

#include "absl/time/time.h"
#include "services/runtime/flags.h"
#include "services/runtime/json_logger.h"
#include "services/runtime/serve.h"
#include "services/runtime/server_options.h"
#include "services/runtime/service_host.h"
#include "services/slam/map_client.h"
#include "libs/vslam/keyframe_bow.h"
#include "services/slam/slam_service.h"

int main(int argc, char** argv) {
  namespace rt = signmap::runtime;
  namespace svc = signmap::slam_service;

  rt::ServerOptions server;
  server.listen_address = "0.0.0.0:50054";
  svc::SlamServiceOptions options;
  std::string map_service_address = "127.0.0.1:50053";
  int64_t map_timeout_ms = 10'000;
  std::string port_file;
  std::string vocabulary_path;

  rt::FlagSet flags("signmap-slam-service",
                    "Laser SLAM sessions per robot: poses, corridor features, door events, "
                    "occupancy grids stored in map-service.");
  rt::RegisterServerFlags(&flags, &server);
  flags.AddString("map_service_address", &map_service_address,
                  "map-service host:port (plaintext) for loading and storing maps.");
  flags.AddInt64("map_service_timeout_ms", &map_timeout_ms,
                 "Deadline of each map-service call [ms].");
  flags.AddInt("max_sessions", &options.max_sessions, "Most live sessions.");
  flags.AddInt("persist_every_scans", &options.persist_every_scans,
               "MAPPING: store grid and keyframes every this many scans (0 = only at the end).");
  flags.AddDouble("keyframe_distance_m", &options.session.keyframe_distance_m,
                  "MAPPING: a new keyframe after the robot moved this far [m].");
  flags.AddDouble("keyframe_angle_rad", &options.session.keyframe_angle_rad,
                  "MAPPING: ... or turned this much [rad].");
  flags.AddDouble("mapping_min_match_score", &options.session.slam.min_match_score,
                  "MAPPING: least scan-match score [0, 1] to accept a match.");
  flags.AddDouble("localization_min_match_score", &options.session.localizer.min_match_score,
                  "LOCALIZATION: least scan-match score [0, 1] to accept a match.");
  flags.AddInt("lost_after_scans", &options.session.localizer.lost_after_scans,
               "LOCALIZATION: consecutive unmatched scans before LOST.");
  flags.AddString("vocabulary_path", &vocabulary_path,
                  "BoW vocabulary (.bowv, or DBoW3 .yml[.gz]) for camera sessions: BoW "
                  "keyframes, relocalization, RecognizePlace. Empty = none (RecognizePlace is "
                  "then FAILED_PRECONDITION).");
  flags.AddBool("rotation_aware_keyframes", &options.session.visual.keyframes.rotation_aware,
                "Camera: paper 002's rotation-aware keyframe insertion.");
  flags.AddBool("camera_loop_closing", &options.session.camera_loop_closing,
                "Camera MAPPING sessions: close visual loops (BoW detection, SE(3) pose-graph "
                "correction of the visual map before it is stored). Needs --vocabulary_path; "
                "LOCALIZATION never closes loops.");
  flags.AddString("port_file", &port_file, "If set, the bound gRPC port is written here.");
  const absl::Status parsed = flags.Parse(argc, argv);
  if (flags.help_requested()) {
    std::cout << flags.Usage();
    return 0;
  }
  if (!parsed.ok()) {
    std::cerr << "signmap-slam-service: " << parsed.message() << "\n";
    return 1;
  }

  rt::JsonLogger log("slam");
  if (absl::Status s = options.Validate(); !s.ok()) {
    log.Error("invalid options", {{"error", std::string(s.message())}});
    return 1;
  }
  if (map_timeout_ms <= 0 || map_service_address.empty()) {
    log.Error("invalid options",
              {{"error", "--map_service_address must be set and --map_service_timeout_ms > 0"}});
    return 1;
  }
  if (!vocabulary_path.empty()) {
    absl::StatusOr<std::shared_ptr<const signmap::bow::Vocabulary>> vocabulary =
        signmap::vslam::LoadVocabularyFile(vocabulary_path);
    if (!vocabulary.ok()) {
      log.Error("cannot load the vocabulary", {{"path", vocabulary_path},
                                               {"error", std::string(vocabulary.status().message())}});
      return 1;
    }
    options.session.visual.vocabulary = *std::move(vocabulary);
  }
  grpc::ChannelArguments channel_args;
  channel_args.SetMaxReceiveMessageSize(static_cast<int>(server.max_message_bytes));
  channel_args.SetMaxSendMessageSize(static_cast<int>(server.max_message_bytes));
  std::shared_ptr<signmap::v1::MapService::StubInterface> stub =
      signmap::v1::MapService::NewStub(grpc::CreateCustomChannel(
          map_service_address, grpc::InsecureChannelCredentials(), channel_args));
  svc::MapClient map_client(stub, absl::Milliseconds(map_timeout_ms));
  svc::SlamServiceImpl service(&map_client, &log, options);

  rt::ServiceHost host(server, &log);
  host.AddService(&service, signmap::v1::SlamService::service_full_name());
  log.Info("starting", {{"map_service_address", map_service_address}});
  return rt::ServeUntilSignal(&host, port_file, &log);
}
