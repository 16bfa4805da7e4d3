// A thin RAII layer over libpq for PostgresMapStore: one connection,
// parameterised statements, results, transactions and schema migrations.
//
// Not part of the MapStore interface (SQLite has sqlite_db.h). Parameters
// travel in libpq's text format except bytea (binary); results come back as
// text. Doubles are sent with 17 significant digits and PostgreSQL ≥ 12
// prints the shortest exact representation, so every double round-trips
// bit for bit.
//
// Thread-compatible: the owner (PostgresMapStore) serialises all calls.
#pragma once

#include <libpq-fe.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace signmap::semantic_map::pg {

// Maps a failed result to a status by its SQLSTATE:
//   23505 unique_violation, 23P01 → ALREADY_EXISTS; other 23 → FAILED_PRECONDITION;
//   22 data exception (bad UTF-8, NUL, out of range) → INVALID_ARGUMENT;
//   40001 / 40P01 serialization failure / deadlock, 08 connection,
//   57P01..57P03 shutdown, 55P03 lock timeout → UNAVAILABLE (retryable);
//   53 insufficient resources → RESOURCE_EXHAUSTED; others → INTERNAL.
// `res` may be null (connection lost) → UNAVAILABLE. Message:
// "<what>: <server message> (<detail>)".
absl::Status PgError(const PGresult* res, PGconn* conn, absl::string_view what);

// Statement parameters, $1… in the order added.
class Params {
 public:
  Params& Int(int64_t value);
  Params& Double(double value);
  // UTF-8 text. PostgreSQL text cannot hold NUL: a value containing one
  // makes the statement fail with INVALID_ARGUMENT instead of truncating.
  Params& Text(absl::string_view value);
  Params& Bytes(absl::string_view value);                  // bytea, sent in binary
  Params& IntArray(const std::vector<int64_t>& values);    // bigint[]
  Params& DoubleArray(const std::vector<double>& values);  // double precision[]

  int size() const { return static_cast<int>(values_.size()); }
  const absl::Status& status() const { return status_; }

 private:
  friend class Conn;
  std::vector<std::string> values_;
  std::vector<int> formats_;  // 0 text, 1 binary
  absl::Status status_;
};

// A successful query result (PGRES_TUPLES_OK or PGRES_COMMAND_OK).
class Result {
 public:
  explicit Result(PGresult* res) : res_(res, &PQclear) {}

  int rows() const { return PQntuples(res_.get()); }
  // Rows changed by INSERT/UPDATE/DELETE (PQcmdTuples).
  int64_t affected() const;

  bool IsNull(int row, int col) const { return PQgetisnull(res_.get(), row, col) != 0; }
  std::string Text(int row, int col) const;
  int64_t Int(int row, int col) const;
  double Double(int row, int col) const;
  bool Bool(int row, int col) const;                      // "t" / "f"
  std::string Bytes(int row, int col) const;              // bytea (hex output decoded)
  std::vector<int64_t> IntArray(int row, int col) const;  // "{1,2}"
  std::vector<double> DoubleArray(int row, int col) const;

 private:
  friend class Conn;
  std::unique_ptr<PGresult, void (*)(PGresult*)> res_;
};

class Conn {
 public:
  // Connects with a libpq connection string or URI
  // ("postgresql://user@host:port/db?sslmode=disable"); values in `conninfo`
  // win over `connect_timeout_s` and `application_name`.
  // Errors: UNAVAILABLE when the server cannot be reached or refuses.
  static absl::StatusOr<std::unique_ptr<Conn>> Connect(const std::string& conninfo,
                                                       int connect_timeout_s,
                                                       const std::string& application_name);
  ~Conn();
  Conn(const Conn&) = delete;
  Conn& operator=(const Conn&) = delete;

  // Runs `sql` with `params`; `what` names the operation in errors. A lost
  // connection is reset before the next call (the failed call is UNAVAILABLE).
  absl::StatusOr<Result> Exec(const std::string& sql, const Params& params, absl::string_view what);
  // Runs parameterless SQL, possibly several statements.
  absl::Status ExecScript(const std::string& sql, absl::string_view what);

  PGconn* handle() const { return conn_; }

 private:
  explicit Conn(PGconn* conn) : conn_(conn) {}
  absl::Status EnsureConnected();
  PGconn* conn_;
};

// BEGIN … COMMIT; rolls back in the destructor unless committed.
class Transaction {
 public:
  // `begin_sql`: "BEGIN" (READ COMMITTED) or e.g. "BEGIN ISOLATION LEVEL
  // REPEATABLE READ READ ONLY" for consistent multi-statement reads.
  static absl::StatusOr<std::unique_ptr<Transaction>> Begin(Conn* conn,
                                                            const char* begin_sql = "BEGIN");
  ~Transaction();
  absl::Status Commit();

 private:
  explicit Transaction(Conn* conn) : conn_(conn) {}
  Conn* conn_;
  bool done_ = false;
};

// Brings the schema to migrations.size() in one transaction: table
// schema_version holds the current version v; migrations[v…] run in order,
// then the version is bumped. A transaction-level advisory lock serialises
// replicas that start at the same time. A database newer than the code is
// FAILED_PRECONDITION.
absl::Status Migrate(Conn* conn, const std::vector<std::string>& migrations);

// "($1, $2, $3), ($4, $5, $6)" for `rows` rows of `cols` parameters.
std::string ValuesPlaceholders(int rows, int cols);

}  // namespace signmap::semantic_map::pg
