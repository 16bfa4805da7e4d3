#include "libs/semantic_map/pg_conn.h"

#include <cstdlib>
#include <cstring>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "libs/common/status_macros.h"

namespace signmap::semantic_map::pg {
namespace {

absl::StatusCode CodeForSqlState(absl::string_view state) {
  if (state == "23505" || state == "23P01") return absl::StatusCode::kAlreadyExists;
  if (state.substr(0, 2) == "23") return absl::StatusCode::kFailedPrecondition;
  if (state.substr(0, 2) == "22") return absl::StatusCode::kInvalidArgument;
  if (state == "40001" || state == "40P01" || state == "55P03" || state.substr(0, 2) == "08" ||
      state == "57P01" || state == "57P02" || state == "57P03") {
    return absl::StatusCode::kUnavailable;
  }
  if (state.substr(0, 2) == "53") return absl::StatusCode::kResourceExhausted;
  return absl::StatusCode::kInternal;
}

std::string Trimmed(const char* message) {
  std::string s = message != nullptr ? message : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Elements of a one-dimensional array of numbers in text form: "{1,2,3}".
std::vector<absl::string_view> ArrayElements(absl::string_view text) {
  if (text.size() < 2 || text.front() != '{' || text.back() != '}') return {};
  text = text.substr(1, text.size() - 2);
  if (text.empty()) return {};
  return absl::StrSplit(text, ',');
}

}  // namespace

absl::Status PgError(const PGresult* res, PGconn* conn, absl::string_view what) {
  if (res == nullptr) {
    return absl::UnavailableError(
        absl::StrCat(what, ": ", Trimmed(conn != nullptr ? PQerrorMessage(conn) : "no result")));
  }
  const char* state = PQresultErrorField(res, PG_DIAG_SQLSTATE);
  // No SQLSTATE: libpq's own failure, usually the connection.
  const absl::StatusCode code =
      state != nullptr ? CodeForSqlState(state) : absl::StatusCode::kUnavailable;
  std::string message = absl::StrCat(what, ": ", Trimmed(PQresultErrorMessage(res)));
  if (const char* detail = PQresultErrorField(res, PG_DIAG_MESSAGE_DETAIL)) {
    absl::StrAppend(&message, " (", detail, ")");
  }
  return absl::Status(code, message);
}

Params& Params::Int(int64_t value) {
  values_.push_back(absl::StrCat(value));
  formats_.push_back(0);
  return *this;
}

Params& Params::Double(double value) {
  values_.push_back(absl::StrFormat("%.17g", value));
  formats_.push_back(0);
  return *this;
}

Params& Params::Text(absl::string_view value) {
  if (value.find('\0') != absl::string_view::npos && status_.ok()) {
    status_ = absl::InvalidArgumentError(
        absl::StrCat("parameter $", values_.size() + 1, ": text contains a NUL character"));
  }
  values_.emplace_back(value);
  formats_.push_back(0);
  return *this;
}

Params& Params::Bytes(absl::string_view value) {
  values_.emplace_back(value);
  formats_.push_back(1);
  return *this;
}

Params& Params::IntArray(const std::vector<int64_t>& values) {
  std::string s = "{";
  for (size_t i = 0; i < values.size(); ++i) absl::StrAppend(&s, i ? "," : "", values[i]);
  values_.push_back(s + "}");
  formats_.push_back(0);
  return *this;
}

Params& Params::DoubleArray(const std::vector<double>& values) {
  std::string s = "{";
  for (size_t i = 0; i < values.size(); ++i) {
    absl::StrAppend(&s, i ? "," : "", absl::StrFormat("%.17g", values[i]));
  }
  values_.push_back(s + "}");
  formats_.push_back(0);
  return *this;
}

int64_t Result::affected() const {
  int64_t n = 0;
  return absl::SimpleAtoi(PQcmdTuples(res_.get()), &n) ? n : 0;
}

std::string Result::Text(int row, int col) const {
  return std::string(PQgetvalue(res_.get(), row, col),
                     static_cast<size_t>(PQgetlength(res_.get(), row, col)));
}

int64_t Result::Int(int row, int col) const {
  return std::strtoll(PQgetvalue(res_.get(), row, col), nullptr, 10);
}

double Result::Double(int row, int col) const {
  // strtod is correctly rounded in glibc; "Infinity"/"NaN" are understood too.
  return std::strtod(PQgetvalue(res_.get(), row, col), nullptr);
}

bool Result::Bool(int row, int col) const { return PQgetvalue(res_.get(), row, col)[0] == 't'; }

std::string Result::Bytes(int row, int col) const {
  size_t length = 0;
  unsigned char* raw = PQunescapeBytea(
      reinterpret_cast<const unsigned char*>(PQgetvalue(res_.get(), row, col)), &length);
  if (raw == nullptr) return "";
  std::string out(reinterpret_cast<const char*>(raw), length);
  PQfreemem(raw);
  return out;
}

std::vector<int64_t> Result::IntArray(int row, int col) const {
  std::vector<int64_t> out;
  for (absl::string_view e : ArrayElements(PQgetvalue(res_.get(), row, col))) {
    int64_t v = 0;
    if (absl::SimpleAtoi(e, &v)) out.push_back(v);
  }
  return out;
}

std::vector<double> Result::DoubleArray(int row, int col) const {
  std::vector<double> out;
  for (absl::string_view e : ArrayElements(PQgetvalue(res_.get(), row, col))) {
    out.push_back(std::strtod(std::string(e).c_str(), nullptr));
  }
  return out;
}

absl::StatusOr<std::unique_ptr<Conn>> Conn::Connect(const std::string& conninfo,
                                                    int connect_timeout_s,
                                                    const std::string& application_name) {
  // With expand_dbname, the dbname entry is parsed as a URI / conninfo and
  // overrides the entries before it: the caller's URL wins over defaults.
  const std::string timeout = absl::StrCat(connect_timeout_s);
  const char* keywords[] = {"connect_timeout", "application_name", "client_encoding", "dbname",
                            nullptr};
  const char* values[] = {timeout.c_str(), application_name.c_str(), "UTF8", conninfo.c_str(),
                          nullptr};
  PGconn* conn = PQconnectdbParams(keywords, values, /*expand_dbname=*/1);
  if (conn == nullptr) return absl::ResourceExhaustedError("libpq: out of memory");
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = Trimmed(PQerrorMessage(conn));
    PQfinish(conn);
    return absl::UnavailableError(absl::StrCat("cannot connect to PostgreSQL: ", message));
  }
  // libpq prints server notices ("relation … already exists, skipping") to
  // stderr by default; a library must not write there.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  std::unique_ptr<Conn> out(new Conn(conn));
  // PostgreSQL ≥ 12 prints shortest-exact doubles for any positive value.
  RETURN_IF_ERROR(out->ExecScript("SET extra_float_digits = 3", "set extra_float_digits"));
  return out;
}

Conn::~Conn() { PQfinish(conn_); }

absl::Status Conn::EnsureConnected() {
  if (PQstatus(conn_) == CONNECTION_OK) return absl::OkStatus();
  PQreset(conn_);
  if (PQstatus(conn_) != CONNECTION_OK) {
    return absl::UnavailableError(
        absl::StrCat("PostgreSQL connection lost: ", Trimmed(PQerrorMessage(conn_))));
  }
  return ExecScript("SET extra_float_digits = 3", "set extra_float_digits");
}

absl::StatusOr<Result> Conn::Exec(const std::string& sql, const Params& params,
                                  absl::string_view what) {
  if (!params.status().ok()) {
    return absl::Status(params.status().code(),
                        absl::StrCat(what, ": ", params.status().message()));
  }
  RETURN_IF_ERROR(EnsureConnected());
  std::vector<const char*> values(params.values_.size());
  std::vector<int> lengths(params.values_.size());
  for (size_t i = 0; i < values.size(); ++i) {
    values[i] = params.values_[i].c_str();
    lengths[i] = static_cast<int>(params.values_[i].size());
  }
  Result result(PQexecParams(conn_, sql.c_str(), params.size(), nullptr, values.data(),
                             lengths.data(), params.formats_.data(), /*resultFormat=*/0));
  PGresult* raw = result.res_.get();
  const ExecStatusType status = raw != nullptr ? PQresultStatus(raw) : PGRES_FATAL_ERROR;
  if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) return PgError(raw, conn_, what);
  return result;
}

absl::Status Conn::ExecScript(const std::string& sql, absl::string_view what) {
  Result result(PQexec(conn_, sql.c_str()));
  PGresult* raw = result.res_.get();
  const ExecStatusType status = raw != nullptr ? PQresultStatus(raw) : PGRES_FATAL_ERROR;
  if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) return PgError(raw, conn_, what);
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<Transaction>> Transaction::Begin(Conn* conn, const char* begin_sql) {
  RETURN_IF_ERROR(conn->Exec(begin_sql, Params(), "begin").status());
  return std::unique_ptr<Transaction>(new Transaction(conn));
}

Transaction::~Transaction() {
  // Best effort: on a lost connection the server rolls back by itself.
  if (!done_) conn_->ExecScript("ROLLBACK", "rollback").IgnoreError();
}

absl::Status Transaction::Commit() {
  done_ = true;
  return conn_->ExecScript("COMMIT", "commit");
}

absl::Status Migrate(Conn* conn, const std::vector<std::string>& migrations) {
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn));
  // An arbitrary constant key: "signmap" in ASCII.
  RETURN_IF_ERROR(
      conn->ExecScript("SELECT pg_advisory_xact_lock(1936287597)", "lock for migrations"));
  RETURN_IF_ERROR(conn->ExecScript(
      "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)", "schema_version"));
  ASSIGN_OR_RETURN(Result current,
                   conn->Exec("SELECT version FROM schema_version", Params(), "schema_version"));
  int64_t version = 0;
  if (current.rows() == 0) {
    RETURN_IF_ERROR(
        conn->ExecScript("INSERT INTO schema_version (version) VALUES (0)", "schema_version"));
  } else {
    version = current.Int(0, 0);
  }
  if (version > static_cast<int64_t>(migrations.size())) {
    return absl::FailedPreconditionError(
        absl::StrCat("database schema version ", version, " is newer than this build's ",
                     migrations.size(), "; upgrade the map-service"));
  }
  for (size_t v = static_cast<size_t>(version); v < migrations.size(); ++v) {
    RETURN_IF_ERROR(conn->ExecScript(migrations[v], absl::StrCat("migration ", v + 1)));
  }
  ASSIGN_OR_RETURN(Result bumped, conn->Exec("UPDATE schema_version SET version = $1",
                                             Params().Int(static_cast<int64_t>(migrations.size())),
                                             "schema_version"));
  return txn->Commit();
}

std::string ValuesPlaceholders(int rows, int cols) {
  std::string out;
  int n = 1;
  for (int r = 0; r < rows; ++r) {
    absl::StrAppend(&out, r ? ", (" : "(");
    for (int c = 0; c < cols; ++c) absl::StrAppend(&out, c ? ", $" : "$", n++);
    out += ")";
  }
  return out;
}

}  // namespace signmap::semantic_map::pg
