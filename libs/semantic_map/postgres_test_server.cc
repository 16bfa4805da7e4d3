#include "libs/semantic_map/postgres_test_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/semantic_map/pg_conn.h"

namespace signmap::semantic_map::testing {
namespace {

namespace fs = std::filesystem;

// A port the OS considers free right now (bind to 0, read, close). Another
// process may take it before the server binds: Start() retries.
int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

absl::Status ChownTree(const std::string& dir, uid_t uid, gid_t gid) {
  std::error_code ec;
  if (chown(dir.c_str(), uid, gid) != 0) {
    return absl::InternalError(absl::StrCat("chown ", dir, " to postgres failed"));
  }
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (lchown(entry.path().c_str(), uid, gid) != 0) {
      return absl::InternalError(absl::StrCat("chown ", entry.path().string(), " failed"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<PostgresTestServer>> PostgresTestServer::Start() {
  std::unique_ptr<PostgresTestServer> server(new PostgresTestServer);
  const char* bin = std::getenv("SIGNMAP_PG_BIN");
  server->bin_dir_ = bin != nullptr && *bin ? bin : "/usr/lib/postgresql/15/bin";
  for (const char* tool : {"initdb", "pg_ctl", "postgres"}) {
    const std::string path = server->bin_dir_ + "/" + tool;
    if (access(path.c_str(), X_OK) != 0) {
      return absl::FailedPreconditionError(absl::StrCat(
          "PostgreSQL server binary ", path,
          " not found: run scripts/setup.sh (installs Debian's postgresql and libpq-dev)"));
    }
  }
  std::string pattern = "/tmp/signmap_pg_XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) return absl::InternalError("mkdtemp failed");
  server->dir_ = pattern;
  server->data_dir_ = server->dir_ + "/data";
  server->log_path_ = server->dir_ + "/server.log";
  std::ofstream(server->log_path_).flush();
  if (geteuid() == 0) {
    const passwd* pw = getpwnam("postgres");
    if (pw == nullptr) {
      return absl::FailedPreconditionError(
          "running as root and there is no `postgres` user: run scripts/setup.sh");
    }
    RETURN_IF_ERROR(ChownTree(server->dir_, pw->pw_uid, pw->pw_gid));
    server->run_as_ = "runuser -u postgres -- ";
  }
  RETURN_IF_ERROR(server->Run("initdb", absl::StrCat("-D ", server->data_dir_,
                                                     " -U postgres --auth=trust -E UTF8 "
                                                     "--locale=C --no-sync")));
  absl::Status started;
  for (int attempt = 0; attempt < 3; ++attempt) {
    server->port_ = FreeLoopbackPort();
    started = server->Run(
        "pg_ctl", absl::StrCat("start -w -t 60 -D ", server->data_dir_, " -l ", server->log_path_,
                               " -o \"-p ", server->port_, " -k ", server->dir_,
                               " -c listen_addresses=127.0.0.1 -c fsync=off\""));
    if (started.ok()) break;
  }
  RETURN_IF_ERROR(started);
  server->running_ = true;
  return server;
}

PostgresTestServer::~PostgresTestServer() {
  if (running_) Run("pg_ctl", absl::StrCat("stop -w -m fast -D ", data_dir_)).IgnoreError();
  if (!dir_.empty()) {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
}

absl::Status PostgresTestServer::Run(const std::string& binary, const std::string& args) const {
  // cd: the server binaries run as `postgres` and must be able to read the cwd.
  const std::string cmd = absl::StrCat("cd ", dir_, " && ", run_as_, bin_dir_, "/", binary, " ",
                                       args, " >> ", dir_, "/tools.log 2>&1");
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::ifstream in(dir_ + "/tools.log");
    std::stringstream tools;
    tools << in.rdbuf();
    return absl::InternalError(absl::StrCat("`", binary, " ", args, "` failed (", rc, "):\n",
                                            tools.str(), "\nserver log:\n", LogTail()));
  }
  return absl::OkStatus();
}

std::string PostgresTestServer::LogTail() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  return all.size() > 4000 ? all.substr(all.size() - 4000) : all;
}

absl::Status PostgresTestServer::CreateDatabase(const std::string& name) {
  ASSIGN_OR_RETURN(std::unique_ptr<pg::Conn> conn, pg::Conn::Connect(Url("postgres"), 10, "test"));
  return conn->ExecScript(absl::StrCat("CREATE DATABASE ", name), "create database");
}

std::string PostgresTestServer::Url(const std::string& name) const {
  return absl::StrCat("postgresql://postgres@127.0.0.1:", port_, "/", name);
}

std::string PostgresTestServer::SocketUrl(const std::string& name) const {
  return absl::StrCat("postgresql://postgres@/", name, "?host=", dir_, "&port=", port_);
}

}  // namespace signmap::semantic_map::testing
