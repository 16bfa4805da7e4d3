// PostgresTestServer — a throw-away PostgreSQL server for integration tests
// (tests only; compiled into the test binaries that need it).
//
// Start() creates a temporary directory under /tmp (short: the Unix socket
// path must stay below 108 bytes), runs `initdb` (trust authentication,
// superuser "postgres", UTF8, C locale) and `pg_ctl start` from Debian's
// PostgreSQL 15 package on a free loopback port, with the Unix socket in the
// same directory. PostgreSQL refuses to run as root: when the effective uid
// is 0 the directory is chowned to the `postgres` system user (created by the
// Debian package) and the server binaries run through `runuser -u postgres --`.
// The server runs with fsync=off: tests kill processes, never the machine,
// and a clean shutdown of a server that created many databases otherwise
// spends tens of seconds flushing. The destructor stops the server (`pg_ctl stop -m fast`) and
// removes the directory; a gtest Environment holding the server makes that happen even when tests
// fail.
//
// Binaries are looked up in $SIGNMAP_PG_BIN or /usr/lib/postgresql/15/bin;
// when missing, Start() fails with FAILED_PRECONDITION telling to run
// scripts/setup.sh.
//
// Thread-compatible.
#pragma once

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::semantic_map::testing {

class PostgresTestServer {
 public:
  static absl::StatusOr<std::unique_ptr<PostgresTestServer>> Start();
  ~PostgresTestServer();
  PostgresTestServer(const PostgresTestServer&) = delete;
  PostgresTestServer& operator=(const PostgresTestServer&) = delete;

  // Creates an empty database `name` ([a-z0-9_]+).
  absl::Status CreateDatabase(const std::string& name);
  // TCP URL of database `name`: "postgresql://postgres@127.0.0.1:<port>/<name>".
  std::string Url(const std::string& name) const;
  // The same database over the Unix socket in the temporary directory.
  std::string SocketUrl(const std::string& name) const;

  int port() const { return port_; }
  // Server log (for failure messages).
  std::string LogTail() const;

 private:
  PostgresTestServer() = default;
  // Runs a server binary (as `postgres` when root), output to the log.
  absl::Status Run(const std::string& binary, const std::string& args) const;

  std::string bin_dir_;
  std::string dir_;       // temporary root; also the socket directory
  std::string data_dir_;  // dir_/data
  std::string log_path_;  // dir_/server.log
  std::string run_as_;    // "runuser -u postgres -- " when root, else ""
  int port_ = 0;
  bool running_ = false;
};

}  // namespace signmap::semantic_map::testing
