// Durability of acknowledged writes: starts the built signmap-map-service on
// a temporary database, sends a burst of BatchCreateTextObservations, kills
// the server with SIGKILL in the middle of the burst, restarts it on the
// same file and checks that every acknowledged observation is there, that a
// retry of the unacknowledged batch (same request_id) is stored exactly once,
// and that PRAGMA integrity_check is "ok". Repeated for several kill cycles.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "libs/semantic_map/test_util.h"
#include "signmap/v1/map_service.grpc.pb.h"

namespace signmap::map_service {
namespace {

constexpr char kBinary[] = SIGNMAP_MAP_SERVICE_BINARY;
constexpr int kReadsPerBatch = 20;

std::chrono::system_clock::time_point In(int ms) {
  return std::chrono::system_clock::now() + std::chrono::milliseconds(ms);
}

// A server child process on db_path; the port comes from --port_file.
class ServerProcess {
 public:
  ServerProcess(const std::string& dir, const std::string& db_path) {
    const std::string port_file = dir + "/port";
    unlink(port_file.c_str());
    pid_ = fork();
    if (pid_ == 0) {
      const std::string db = "--db_path=" + db_path, port = "--port_file=" + port_file;
      execl(kBinary, kBinary, db.c_str(), port.c_str(), "--listen_address=127.0.0.1:0",
            "--log_level=warn",
            // An idle client channel keeps SIGTERM waiting for the whole
            // grace period; keep it short so the test is quick.
            "--shutdown_grace_ms=300", static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 200 && port_ == 0; ++i) {  // up to 10 s
      std::ifstream in(port_file);
      if (!(in >> port_)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  ~ServerProcess() {
    if (pid_ > 0) Kill(SIGKILL);
  }

  int port() const { return port_; }
  // Sends `signal` to the child and reaps it; returns its wait status.
  int Kill(int signal) {
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }
  std::unique_ptr<v1::MapService::Stub> Stub() const {
    return v1::MapService::NewStub(
        grpc::CreateChannel(absl::StrCat("127.0.0.1:", port_), grpc::InsecureChannelCredentials()));
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

v1::BatchCreateTextObservationsRequest Batch(int cycle, int index) {
  v1::BatchCreateTextObservationsRequest request;
  request.set_parent("maps/durable");
  request.set_request_id(absl::StrCat("cycle-", cycle, "/batch-", index));
  for (int j = 0; j < kReadsPerBatch; ++j) {
    v1::TextObservation* o = request.add_observations();
    // Every room is read twice (merging and landmark writes are exercised).
    const int room = (cycle * 100000 + index * kReadsPerBatch + j) / 2;
    o->set_text(absl::StrCat("Room ", room, " #", index, "/", j));
    o->set_confidence(0.8);
    o->mutable_position()->set_x_m(2.0 * room);
    o->mutable_position()->set_y_m(1.0);
  }
  return request;
}

// Every observation text of the map, via paginated ListTextObservations.
std::multiset<std::string> AllTexts(v1::MapService::Stub* stub, int64_t* count_in_map) {
  std::multiset<std::string> texts;
  v1::ListTextObservationsRequest request;
  request.set_parent("maps/durable");
  request.set_page_size(1000);
  while (true) {
    grpc::ClientContext context;
    context.set_deadline(In(10000));
    v1::ListTextObservationsResponse response;
    const grpc::Status status = stub->ListTextObservations(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    if (!status.ok()) break;
    for (const auto& o : response.text_observations()) texts.insert(o.text());
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  grpc::ClientContext context;
  context.set_deadline(In(10000));
  v1::GetMapRequest get;
  get.set_name("maps/durable");
  v1::GetMapResponse map;
  EXPECT_TRUE(stub->GetMap(&context, get, &map).ok());
  *count_in_map = map.map().text_observation_count();
  return texts;
}

std::string IntegrityCheck(const std::string& path) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* stmt = nullptr;
  std::string result = "no result";
  if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW) {
    result = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return result;
}

TEST(MapDurabilityTest, SigkillDuringBurstLosesNoAcknowledgedObservation) {
  const std::string dir = semantic_map::testing::MakeTempDir();
  const std::string db_path = dir + "/map.db";
  std::multiset<std::string> acknowledged;
  int total_batches = 0;
  {
    ServerProcess server(dir, db_path);
    ASSERT_GT(server.port(), 0) << "server did not start";
    grpc::ClientContext context;
    context.set_deadline(In(10000));
    v1::CreateMapRequest create;
    create.set_map_id("durable");
    v1::CreateMapResponse created;
    ASSERT_TRUE(server.Stub()->CreateMap(&context, create, &created).ok());
    server.Kill(SIGTERM);
  }
  constexpr int kCycles = 3;
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    ServerProcess server(dir, db_path);
    ASSERT_GT(server.port(), 0) << "server did not restart in cycle " << cycle;
    auto stub = server.Stub();
    // A burst from a client thread; the main thread kills the server after
    // some acknowledgements, while batches are still in flight.
    std::atomic<int> acks{0};
    int failed_batch = -1;
    std::multiset<std::string> acked_this_cycle;
    std::thread client([&] {
      for (int index = 0;; ++index) {
        grpc::ClientContext context;
        context.set_deadline(In(5000));
        v1::BatchCreateTextObservationsResponse response;
        const auto request = Batch(cycle, index);
        if (!stub->BatchCreateTextObservations(&context, request, &response).ok()) {
          failed_batch = index;
          return;
        }
        for (const auto& o : request.observations()) acked_this_cycle.insert(o.text());
        acks.fetch_add(1);
      }
    });
    const int kill_after = 20 + 7 * cycle;
    while (acks.load() < kill_after) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    server.Kill(SIGKILL);
    client.join();
    ASSERT_GE(failed_batch, kill_after);
    acknowledged.insert(acked_this_cycle.begin(), acked_this_cycle.end());
    total_batches += acks.load();

    ServerProcess restarted(dir, db_path);
    ASSERT_GT(restarted.port(), 0) << "server did not restart after SIGKILL";
    auto restarted_stub = restarted.Stub();
    // The batch in flight at the kill is retried with its request id: it is
    // stored exactly once whether or not its first attempt committed.
    const auto retry = Batch(cycle, failed_batch);
    grpc::ClientContext context;
    context.set_deadline(In(10000));
    v1::BatchCreateTextObservationsResponse response;
    ASSERT_TRUE(restarted_stub->BatchCreateTextObservations(&context, retry, &response).ok());
    for (const auto& o : retry.observations()) acknowledged.insert(o.text());
    ++total_batches;

    int64_t count_in_map = 0;
    const std::multiset<std::string> stored = AllTexts(restarted_stub.get(), &count_in_map);
    EXPECT_EQ(stored, acknowledged) << "cycle " << cycle;
    EXPECT_EQ(count_in_map, static_cast<int64_t>(stored.size()));
    const int status = restarted.Kill(SIGTERM);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "wait status " << status;
  }
  EXPECT_EQ(acknowledged.size(), static_cast<size_t>(total_batches * kReadsPerBatch));
  EXPECT_EQ(IntegrityCheck(db_path), "ok");
  semantic_map::testing::RemoveTree(dir);
}

}  // namespace
}  // namespace signmap::map_service
