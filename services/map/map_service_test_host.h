// A map-service for tests, in process: a SemanticMap over a SQLite file in a
// fresh temporary directory, MapServiceImpl on a ServiceHost at an OS-chosen
// port, and a stub over a real channel with the client's default limits
// (4 MiB receive). Header-only; tests only.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "libs/semantic_map/sqlite_map_store.h"
#include "libs/semantic_map/test_util.h"
#include "services/map/map_service.h"
#include "services/runtime/service_host.h"

namespace signmap::map_service::testing {

class MapServiceTestHost {
 public:
  MapServiceTestHost() : log_("map_test", runtime::LogLevel::kWarn, [](const std::string&) {}) {}
  ~MapServiceTestHost() { Stop(); }
  MapServiceTestHost(const MapServiceTestHost&) = delete;
  MapServiceTestHost& operator=(const MapServiceTestHost&) = delete;

  // Starts the service and creates map `map_id` (its display name
  // `display_name` when not empty).
  absl::Status Start(const MapServiceOptions& options, const std::string& map_id,
                     const std::string& display_name = "") {
    if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
    dir_ = semantic_map::testing::MakeTempDir();
    if (dir_.empty()) return absl::InternalError("no temporary directory");
    auto store = semantic_map::SqliteMapStore::Open({dir_ + "/map.db"});
    if (!store.ok()) return store.status();
    store_ = std::move(*store);
    auto map = semantic_map::SemanticMap::Create(store_.get(), {});
    if (!map.ok()) return map.status();
    map_ = std::move(*map);
    service_ = std::make_unique<MapServiceImpl>(map_.get(), options);
    runtime::ServerOptions server;
    server.listen_address = "127.0.0.1:0";
    host_ = std::make_unique<runtime::ServiceHost>(server, &log_);
    host_->AddService(service_.get(), v1::MapService::service_full_name());
    if (absl::Status started = host_->Start(); !started.ok()) return started;
    stub_ = v1::MapService::NewStub(grpc::CreateChannel(absl::StrCat("127.0.0.1:", host_->port()),
                                                        grpc::InsecureChannelCredentials()));
    v1::CreateMapRequest create;
    create.set_map_id(map_id);
    if (!display_name.empty()) create.mutable_map()->set_display_name(display_name);
    v1::CreateMapResponse created;
    const grpc::Status status = Call(&v1::MapService::Stub::CreateMap, create, &created);
    if (!status.ok()) return absl::InternalError(absl::StrCat("CreateMap: ", status.error_message()));
    created_ = created.map();
    return absl::OkStatus();
  }

  // Shuts the server down and removes the directory (also on destruction).
  void Stop() {
    if (host_) host_->Shutdown();
    host_.reset();
    if (!dir_.empty()) semantic_map::testing::RemoveTree(dir_);
    dir_.clear();
  }

  // One unary call with a deadline of `deadline_s` seconds.
  template <typename Method, typename Request, typename Response>
  grpc::Status Call(Method method, const Request& request, Response* response,
                    int deadline_s = 30) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(deadline_s));
    return ((*stub_).*method)(&context, request, response);
  }

  const v1::Map& created_map() const { return created_; }
  v1::MapService::Stub* stub() { return stub_.get(); }

 private:
  runtime::JsonLogger log_;
  std::string dir_;
  std::unique_ptr<semantic_map::SqliteMapStore> store_;
  std::unique_ptr<semantic_map::SemanticMap> map_;
  std::unique_ptr<MapServiceImpl> service_;
  std::unique_ptr<runtime::ServiceHost> host_;
  std::unique_ptr<v1::MapService::Stub> stub_;
  v1::Map created_;
};

}  // namespace signmap::map_service::testing
