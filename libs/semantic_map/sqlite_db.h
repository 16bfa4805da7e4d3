// A thin RAII layer over the SQLite C API for SqliteMapStore: one connection,
// cached prepared statements, transactions and schema migrations.
//
// Not part of the MapStore interface; other engines have their own drivers.
// Thread-compatible: the owner (SqliteMapStore) serialises all calls.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace signmap::semantic_map::sqlite {

// Maps an SQLite result code to a status: BUSY/LOCKED → UNAVAILABLE,
// CORRUPT/NOTADB → FAILED_PRECONDITION, CONSTRAINT → ALREADY_EXISTS,
// FULL → RESOURCE_EXHAUSTED, CANTOPEN/PERM/READONLY → FAILED_PRECONDITION,
// others → INTERNAL. The message is "<what>: <sqlite message>".
absl::Status SqliteError(int rc, absl::string_view what, sqlite3* db);

// A prepared statement borrowed from the Db cache. Resets itself and clears
// its bindings when destroyed, so the cached statement can be reused.
// Bind indices start at 1, column indices at 0 (as in SQLite).
class Stmt {
 public:
  Stmt(sqlite3_stmt* stmt, sqlite3* db) : stmt_(stmt), db_(db) {}
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& Bind(int index, int64_t value);
  Stmt& Bind(int index, double value);
  Stmt& BindText(int index, absl::string_view value);  // copied by SQLite
  Stmt& BindBlob(int index, absl::string_view value);  // copied by SQLite

  // Resets for another execution and clears the bindings.
  void Reset();

  // Steps once: true when a row is available, false when done.
  absl::StatusOr<bool> Step();
  // Steps to completion, ignoring rows.
  absl::Status Run();

  int64_t Int(int column) const;
  double Double(int column) const;
  std::string Text(int column) const;
  std::string Blob(int column) const;

 private:
  sqlite3_stmt* stmt_;
  sqlite3* db_;
  int bind_rc_ = SQLITE_OK;  // first binding error, reported by Step()
};

class Db {
 public:
  // Opens (creating if missing) the database file at `path` read-write.
  static absl::StatusOr<std::unique_ptr<Db>> Open(const std::string& path);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  // Runs one or more statements that return no rows of interest.
  absl::Status Exec(const std::string& sql);
  // The cached prepared statement for `sql` (a string literal, compared by
  // value), ready to bind.
  absl::StatusOr<std::unique_ptr<Stmt>> Prepare(const char* sql);
  // First column of the first row of `sql` as text ("" when no row).
  absl::StatusOr<std::string> QueryText(const char* sql);

  sqlite3* handle() const { return db_; }

 private:
  explicit Db(sqlite3* db) : db_(db) {}
  sqlite3* db_;
  std::unordered_map<std::string, sqlite3_stmt*> cache_;
};

// BEGIN IMMEDIATE … COMMIT; rolls back in the destructor unless committed.
class Transaction {
 public:
  static absl::StatusOr<std::unique_ptr<Transaction>> Begin(Db* db);
  ~Transaction();
  absl::Status Commit();

 private:
  explicit Transaction(Db* db) : db_(db) {}
  Db* db_;
  bool done_ = false;
};

// Brings the schema to migrations.size(): table schema_version holds the
// current version v; migrations[v…] run in order, each in its own
// transaction together with the version bump. A database newer than the
// code (v > migrations.size()) is FAILED_PRECONDITION.
absl::Status Migrate(Db* db, const std::vector<std::string>& migrations);

// Little-endian packing of id lists into BLOBs.
std::string PackInt64s(const std::vector<int64_t>& values);
std::vector<int64_t> UnpackInt64s(absl::string_view blob);

}  // namespace signmap::semantic_map::sqlite
