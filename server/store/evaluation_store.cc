#include "server/store/evaluation_store.h"

#include <google/protobuf/util/json_util.h>
#include <sqlite3.h>

#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/store/content_key.h"

namespace rotortrim::store {
namespace {

// Prepared statements are kept per connection and SQL text (callers hold the
// connection's lock), so each statement is parsed once per store.
std::mutex cache_mu;
std::map<std::pair<sqlite3*, std::string>, sqlite3_stmt*>& StatementCache() {
  static auto* cache = new std::map<std::pair<sqlite3*, std::string>, sqlite3_stmt*>();
  return *cache;
}
void FinalizeCached(sqlite3* db) {
  std::lock_guard lock(cache_mu);
  auto& cache = StatementCache();
  for (auto it = cache.begin(); it != cache.end();) {
    if (it->first.first == db) {
      sqlite3_finalize(it->second);
      it = cache.erase(it);
    } else {
      ++it;
    }
  }
}

// A cached prepared statement with positional binding helpers; reset and
// unbound when it goes out of scope.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    std::lock_guard lock(cache_mu);
    auto& cache = StatementCache();
    auto key = std::make_pair(db, std::string(sql));
    if (auto it = cache.find(key); it != cache.end()) {
      stmt_ = it->second;
      rc_ = SQLITE_OK;
      return;
    }
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
    if (rc_ == SQLITE_OK) cache.emplace(std::move(key), stmt_);
  }
  ~Stmt() {
    if (stmt_ == nullptr) return;
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  absl::Status status() const {
    if (rc_ == SQLITE_OK) return absl::OkStatus();
    return absl::InternalError(absl::StrCat("sqlite prepare: ", sqlite3_errmsg(db_)));
  }
  Stmt& Bind(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& BindBlob(int i, const std::string& s) {
    sqlite3_bind_blob(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& Bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& Bind(int i, int v) { return Bind(i, static_cast<int64_t>(v)); }
  Stmt& Bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  // SQLITE_ROW, SQLITE_DONE or an error code.
  int Step() { return sqlite3_step(stmt_); }
  absl::Status Run() {
    const int rc = Step();
    if (rc == SQLITE_DONE || rc == SQLITE_ROW) return absl::OkStatus();
    return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db_)));
  }
  std::string Text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? std::string(reinterpret_cast<const char*>(t), sqlite3_column_bytes(stmt_, col)) : "";
  }
  std::string Blob(int col) const {
    const void* b = sqlite3_column_blob(stmt_, col);
    return b ? std::string(static_cast<const char*>(b), sqlite3_column_bytes(stmt_, col)) : "";
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

// Schema version 1, then one forward migration per later version.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  id TEXT PRIMARY KEY,
  status INTEGER NOT NULL,
  message TEXT NOT NULL,
  created_us INTEGER NOT NULL,
  finished_us INTEGER NOT NULL,
  evaluations INTEGER NOT NULL,
  job BLOB NOT NULL            -- serialized rotortrim.v1.Job without history
);
CREATE TABLE IF NOT EXISTS iterations (
  job_id TEXT NOT NULL,
  layer INTEGER NOT NULL,
  iteration INTEGER NOT NULL,
  record BLOB NOT NULL,        -- serialized rotortrim.v1.IterationRecord
  PRIMARY KEY (job_id, layer, iteration)
);
CREATE TABLE IF NOT EXISTS evaluations (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  job_id TEXT NOT NULL,
  layer INTEGER NOT NULL,
  iteration INTEGER NOT NULL,
  point INTEGER NOT NULL,
  model TEXT NOT NULL,
  model_settings TEXT NOT NULL, -- JSON of the layer settings
  status INTEGER NOT NULL,
  controls TEXT NOT NULL,       -- JSON object: control name -> degrees
  cfx REAL, cfy REAL, cfz REAL, cmx REAL, cmy REAL, cmz REAL,
  rotor_loads BLOB,             -- serialized rotortrim.v1.Evaluation (rotor_loads and unsteady only)
  worker TEXT NOT NULL DEFAULT '',
  message TEXT NOT NULL DEFAULT '',
  dispatched_us INTEGER NOT NULL DEFAULT 0,
  finished_us INTEGER NOT NULL DEFAULT 0,
  compute_s REAL NOT NULL DEFAULT 0,
  build_id TEXT NOT NULL DEFAULT ''
);
CREATE INDEX IF NOT EXISTS evaluations_job ON evaluations (job_id, seq);
CREATE INDEX IF NOT EXISTS evaluations_status ON evaluations (status, seq);
CREATE INDEX IF NOT EXISTS evaluations_model ON evaluations (model, seq);
)sql";

// v2: evaluation identity and reuse, attempts, invalidation.
constexpr const char* kMigrationV2 = R"sql(
ALTER TABLE evaluations ADD COLUMN content_key TEXT NOT NULL DEFAULT '';
ALTER TABLE evaluations ADD COLUMN cache_hit INTEGER NOT NULL DEFAULT 0;
ALTER TABLE evaluations ADD COLUMN source_id TEXT NOT NULL DEFAULT '';
ALTER TABLE evaluations ADD COLUMN attempts INTEGER NOT NULL DEFAULT 0;
ALTER TABLE evaluations ADD COLUMN invalidated INTEGER NOT NULL DEFAULT 0;
CREATE INDEX IF NOT EXISTS evaluations_reusable ON evaluations (content_key)
  WHERE status = 3 AND invalidated = 0 AND cache_hit = 0;
CREATE TABLE IF NOT EXISTS evaluation_attempts (
  evaluation_id TEXT NOT NULL,
  attempt INTEGER NOT NULL,
  worker TEXT NOT NULL,
  dispatched_us INTEGER NOT NULL,
  finished_us INTEGER NOT NULL,
  outcome TEXT NOT NULL,         -- done | failed | lost | cancelled | deadline
  message TEXT NOT NULL,
  PRIMARY KEY (evaluation_id, attempt)
);
)sql";

// v3: each finished result's SHA-256 (ResultChecksum), verified on reuse;
// rows of older stores get theirs in the migration (BackfillChecksums).
// Also the resumes of a job that ended in an unclean stop (MarkResumed).
constexpr const char* kMigrationV3 = R"sql(
ALTER TABLE evaluations ADD COLUMN result_sha256 TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN unclean_resumes INTEGER NOT NULL DEFAULT 0;
)sql";

constexpr const char* kMigrations[] = {kSchemaV1, kMigrationV2, kMigrationV3};
static_assert(sizeof(kMigrations) / sizeof(kMigrations[0]) == kSchemaVersion);

std::string SettingsJson(const v1::Evaluation& e) {
  std::string out;
  google::protobuf::util::JsonPrintOptions opt;
  opt.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(e.settings(), &out, opt).ok()) return "{}";
  return out;
}

std::string ControlsJson(const v1::Evaluation& e) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& c : e.controls()) j[c.name()] = c.value_deg();
  return j.dump();
}

constexpr const char* kEvalColumns =
    "id, job_id, layer, iteration, point, model, status, controls, cfx, cfy, cfz, cmx, cmy, cmz, "
    "rotor_loads, worker, message, dispatched_us, finished_us, compute_s, seq, model_settings, "
    "build_id, content_key, cache_hit, source_id, attempts, result_sha256";

// SHA-256 of a finished result as stored: the six coefficients' bit
// patterns (little-endian) and the per-rotor blob.
std::string ResultChecksum(const double (&loads)[6], std::string_view rotor_loads) {
  std::string data = "rotortrim-result-v1";
  for (double v : loads) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; ++i) data.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
  }
  data.append(rotor_loads);
  return Sha256Hex(data);
}

// Whether a row read with kEvalColumns holds the result it was written with
// (rows that are not finished results have none to check).
bool ResultIntact(const Stmt& s) {
  if (s.Int(6) != v1::EVALUATION_STATUS_DONE) return true;
  const double loads[6] = {s.Real(8), s.Real(9), s.Real(10), s.Real(11), s.Real(12), s.Real(13)};
  return ResultChecksum(loads, s.Blob(14)) == s.Text(27);
}

v1::Evaluation EvalFromRow(const Stmt& s) {
  v1::Evaluation e;
  e.set_id(s.Text(0));
  e.set_job_id(s.Text(1));
  e.set_layer(static_cast<int>(s.Int(2)));
  e.set_iteration(static_cast<int>(s.Int(3)));
  e.set_point(static_cast<int>(s.Int(4)));
  e.set_model(s.Text(5));
  e.set_status(static_cast<v1::EvaluationStatus>(s.Int(6)));
  const auto controls = nlohmann::ordered_json::parse(s.Text(7), nullptr, false);
  if (controls.is_object()) {
    for (const auto& [name, value] : controls.items()) {
      v1::ControlValue* c = e.add_controls();
      c->set_name(name);
      c->set_value_deg(value.get<double>());
    }
  }
  v1::Loads* l = e.mutable_loads();
  l->set_cfx(s.Real(8));
  l->set_cfy(s.Real(9));
  l->set_cfz(s.Real(10));
  l->set_cmx(s.Real(11));
  l->set_cmy(s.Real(12));
  l->set_cmz(s.Real(13));
  v1::Evaluation rl;
  if (rl.ParseFromString(s.Blob(14))) {
    *e.mutable_rotor_loads() = rl.rotor_loads();
    if (rl.has_unsteady()) *e.mutable_unsteady() = rl.unsteady();
  }
  e.set_worker(s.Text(15));
  e.set_message(s.Text(16));
  e.set_dispatched_unix_us(s.Int(17));
  e.set_finished_unix_us(s.Int(18));
  e.set_compute_seconds(s.Real(19));
  (void)google::protobuf::util::JsonStringToMessage(s.Text(21), e.mutable_settings());
  e.set_build_id(s.Text(22));
  e.set_content_key(s.Text(23));
  e.set_cache_hit(s.Int(24) != 0);
  e.set_source_evaluation_id(s.Text(25));
  e.set_attempts(static_cast<int>(s.Int(26)));
  return e;
}

// Schema v3: the checksums of the finished results already stored.
absl::Status BackfillChecksums(sqlite3* db) {
  Stmt rows(db,
            "SELECT seq, cfx, cfy, cfz, cmx, cmy, cmz, rotor_loads FROM evaluations WHERE "
            "status = 3");
  if (auto st = rows.status(); !st.ok()) return st;
  while (rows.Step() == SQLITE_ROW) {
    const double loads[6] = {rows.Real(1), rows.Real(2), rows.Real(3),
                             rows.Real(4), rows.Real(5), rows.Real(6)};
    Stmt update(db, "UPDATE evaluations SET result_sha256 = ?2 WHERE seq = ?1");
    if (auto st = update.status(); !st.ok()) return st;
    update.Bind(1, rows.Int(0)).Bind(2, ResultChecksum(loads, rows.Blob(7)));
    if (auto st = update.Run(); !st.ok()) return st;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<EvaluationStore>> EvaluationStore::Open(const std::string& path) {
  absl::StatusOr<StoreLock> lock = StoreLock::Acquire(path);
  if (!lock.ok()) return lock.status();
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::FailedPreconditionError(absl::StrCat(path, ": cannot open store: ", msg));
  }
  std::unique_ptr<EvaluationStore> store(new EvaluationStore(db, std::move(*lock)));
  store->path_ = path;
  sqlite3_busy_timeout(db, 5000);
  store->network_filesystem_ = NetworkFilesystemOf(path);
  if (!store->network_filesystem_.empty()) {
    // Before WAL is entered: in exclusive locking mode SQLite keeps the WAL
    // index in heap memory instead of a shared-memory file, which a network
    // filesystem does not keep coherent.
    if (auto s = store->Exec("PRAGMA locking_mode=EXCLUSIVE"); !s.ok()) return s;
  }
  // Whose file it is, in time independent of its size (the full integrity
  // check is CheckIntegrity, which trimd runs after it listens): a rotortrim
  // store carries kApplicationId; a store from before application ids has
  // its tables; an empty file is new. Anything else is another program's.
  int64_t application_id = 0, schema_entries = 0, our_tables = 0;
  {
    Stmt id(db, "PRAGMA application_id");
    if (!id.status().ok() || id.Step() != SQLITE_ROW) {
      return absl::FailedPreconditionError(absl::StrCat(
          path, ": not a SQLite database (", sqlite3_errmsg(db), "); refusing to use it"));
    }
    application_id = id.Int(0);
    Stmt tables(db,
                "SELECT count(*), coalesce(sum(type = 'table' AND name IN ('jobs', "
                "'evaluations', 'iterations')), 0) FROM sqlite_schema");
    if (!tables.status().ok() || tables.Step() != SQLITE_ROW) {
      return absl::FailedPreconditionError(absl::StrCat(
          path, ": not a SQLite database (", sqlite3_errmsg(db), "); refusing to use it"));
    }
    schema_entries = tables.Int(0);
    our_tables = tables.Int(1);
  }
  if (application_id != kApplicationId && !(application_id == 0 && schema_entries == 0) &&
      !(application_id == 0 && our_tables == 3)) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": not a rotortrim store (SQLite application_id ", application_id, ", ",
                     schema_entries,
                     " schema entries, not rotortrim's tables); refusing to use it: give "
                     "trimd a new file or a rotortrim store"));
  }
  int version = 0;
  {
    Stmt v(db, "PRAGMA user_version");
    if (v.Step() == SQLITE_ROW) version = static_cast<int>(v.Int(0));
  }
  if (version > kSchemaVersion) {
    return absl::FailedPreconditionError(absl::StrCat(path, ": store schema version ", version,
                                                      " is newer than this trimd's (",
                                                      kSchemaVersion, "); upgrade trimd"));
  }
  // WAL survives application crashes with synchronous=NORMAL; only the last
  // transactions before an OS crash or power loss can be lost.
  if (auto s = store->Exec("PRAGMA journal_mode=WAL"); !s.ok()) return s;
  if (auto s = store->Exec("PRAGMA synchronous=NORMAL"); !s.ok()) return s;
  if (auto s = store->Exec("PRAGMA foreign_keys=ON"); !s.ok()) return s;
  // Forward migrations, each in its own transaction with its version bump.
  for (int v = version; v < kSchemaVersion; ++v) {
    if (auto s = store->Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
    absl::Status s = store->Exec(kMigrations[v]);
    if (s.ok() && v + 1 == 3) s = BackfillChecksums(db);
    if (s.ok()) s = store->Exec(absl::StrCat("PRAGMA user_version=", v + 1).c_str());
    if (s.ok()) s = store->Exec("COMMIT");
    if (!s.ok()) {
      (void)store->Exec("ROLLBACK");
      return absl::FailedPreconditionError(
          absl::StrCat(path, ": migration to schema version ", v + 1, " failed: ", s.message()));
    }
  }
  if (application_id != kApplicationId) {
    if (auto s = store->Exec(absl::StrCat("PRAGMA application_id=", kApplicationId).c_str());
        !s.ok()) {
      return s;
    }
  }
  return store;
}

absl::Status EvaluationStore::CheckIntegrity() const {
  if (!network_filesystem_.empty()) {
    return absl::OkStatus();  // the connection holds the file exclusively: no second reader
  }
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::UnavailableError(absl::StrCat(path_, ": cannot open to check: ", msg));
  }
  sqlite3_busy_timeout(db, 5000);
  absl::Status result = absl::OkStatus();
  {
    Stmt check(db, "PRAGMA quick_check");
    if (!check.status().ok() || check.Step() != SQLITE_ROW || check.Text(0) != "ok") {
      result = absl::DataLossError(absl::StrCat(
          path_, ": SQLite's integrity check fails (",
          check.status().ok() ? check.Text(0) : sqlite3_errmsg(db),
          "): keep a copy of the file and its -wal, stop trimd, and recover with sqlite3 "
          "FILE .recover"));
    }
  }
  FinalizeCached(db);
  sqlite3_close(db);
  return result;
}

EvaluationStore::~EvaluationStore() {
  StopGroupCommit();
  FinalizeCached(db_);
  sqlite3_close(db_);
}

absl::Status EvaluationStore::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    return absl::InternalError(absl::StrCat("sqlite: ", msg));
  }
  return absl::OkStatus();
}

absl::Status EvaluationStore::PutJob(const v1::Job& job) {
  v1::Job copy = job;
  copy.clear_history();
  return Write([this, copy = std::move(copy)]() -> absl::Status {
    Stmt s(db_,
           "INSERT INTO jobs (id, status, message, created_us, finished_us, evaluations, job) "
           "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) ON CONFLICT(id) DO UPDATE SET status=?2, "
           "message=?3, finished_us=?5, evaluations=?6, job=?7");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, copy.id()).Bind(2, static_cast<int>(copy.status())).Bind(3, copy.message());
    s.Bind(4, copy.created_unix_us()).Bind(5, copy.finished_unix_us()).Bind(6, copy.evaluations());
    s.BindBlob(7, copy.SerializeAsString());
    return s.Run();
  });
}

absl::StatusOr<v1::Job> EvaluationStore::GetJob(const std::string& id) {
  FlushForRead();
  std::lock_guard lock(mu_);
  v1::Job job;
  {
    Stmt s(db_, "SELECT job FROM jobs WHERE id = ?1");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, id);
    if (s.Step() != SQLITE_ROW)
      return absl::NotFoundError(absl::StrCat("job '", id, "' not found"));
    if (!job.ParseFromString(s.Blob(0))) {
      return absl::DataLossError(absl::StrCat("job '", id, "': stored record is unreadable"));
    }
  }
  Stmt h(db_, "SELECT record FROM iterations WHERE job_id = ?1 ORDER BY layer, iteration");
  if (auto st = h.status(); !st.ok()) return st;
  h.Bind(1, id);
  while (h.Step() == SQLITE_ROW) {
    if (!job.add_history()->ParseFromString(h.Blob(0))) {
      return absl::DataLossError(absl::StrCat("job '", id, "': stored iteration is unreadable"));
    }
  }
  return job;
}

absl::StatusOr<JobPage> EvaluationStore::ListJobs(int page_size, const std::string& page_token,
                                                  v1::JobStatus status) {
  FlushForRead();
  if (page_size <= 0) page_size = 100;
  int64_t after = 0;
  if (!page_token.empty() && !absl::SimpleAtoi(page_token, &after)) {
    return absl::InvalidArgumentError("page_token: not a token returned by ListTrims");
  }
  std::lock_guard lock(mu_);
  Stmt s(db_,
         "SELECT rowid, job FROM jobs WHERE rowid > ?1 AND (?3 = 0 OR status = ?3) "
         "ORDER BY rowid LIMIT ?2");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, after).Bind(2, page_size + 1).Bind(3, static_cast<int64_t>(status));
  JobPage page;
  int64_t last = 0;
  while (s.Step() == SQLITE_ROW) {
    if (static_cast<int>(page.jobs.size()) == page_size) {
      page.next_page_token = absl::StrCat(last);
      break;
    }
    last = s.Int(0);
    v1::Job job;
    if (!job.ParseFromString(s.Blob(1))) return absl::DataLossError("stored job is unreadable");
    job.clear_request();
    page.jobs.push_back(std::move(job));
  }
  return page;
}

absl::StatusOr<std::vector<std::string>> EvaluationStore::UnfinishedJobIds() {
  FlushForRead();
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT id FROM jobs WHERE status IN (?1, ?2) ORDER BY rowid");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, static_cast<int>(v1::JOB_STATUS_QUEUED))
      .Bind(2, static_cast<int>(v1::JOB_STATUS_RUNNING));
  std::vector<std::string> ids;
  while (s.Step() == SQLITE_ROW) ids.push_back(s.Text(0));
  return ids;
}

absl::StatusOr<int> EvaluationStore::MarkResumed(const std::string& job_id) {
  absl::Status w = Write([this, job_id]() -> absl::Status {
    Stmt s(db_, "UPDATE jobs SET unclean_resumes = unclean_resumes + 1 WHERE id = ?1");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, job_id);
    return s.Run();
  });
  if (!w.ok()) return w;
  Flush();  // committed before the job runs: a crash in it is then counted
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT unclean_resumes FROM jobs WHERE id = ?1");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, job_id);
  if (s.Step() != SQLITE_ROW) return absl::NotFoundError(absl::StrCat("job '", job_id, "'"));
  return static_cast<int>(s.Int(0));
}

absl::Status EvaluationStore::ClearResumed(const std::string& job_id) {
  return Write([this, job_id]() -> absl::Status {
    Stmt s(db_, "UPDATE jobs SET unclean_resumes = 0 WHERE id = ?1 AND unclean_resumes != 0");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, job_id);
    return s.Run();
  });
}

absl::Status EvaluationStore::RecordIteration(const std::string& job_id,
                                              const v1::IterationRecord& record) {
  return Write([this, job_id, record] { return InsertIteration(job_id, record); });
}

absl::Status EvaluationStore::InsertIteration(const std::string& job_id,
                                              const v1::IterationRecord& record) {
  Stmt s(db_,
         "INSERT OR REPLACE INTO iterations (job_id, layer, iteration, record) VALUES (?1, ?2, ?3, "
         "?4)");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, job_id).Bind(2, record.layer()).Bind(3, record.iteration());
  s.BindBlob(4, record.SerializeAsString());
  return s.Run();
}

absl::Status EvaluationStore::RecordDispatched(const v1::Evaluation& ev) {
  return Write([this, e = ev]() -> absl::Status {
    Stmt s(db_,
           "INSERT INTO evaluations (id, job_id, layer, iteration, point, model, model_settings, "
           "status, controls, worker, dispatched_us, content_key, cache_hit, source_id, attempts) "
           "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15) "
           "ON CONFLICT(id) DO UPDATE SET status=?8, worker=?10, dispatched_us=?11, attempts=?15");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, e.id()).Bind(2, e.job_id()).Bind(3, e.layer()).Bind(4, e.iteration());
    s.Bind(5, e.point()).Bind(6, e.model()).Bind(7, SettingsJson(e));
    s.Bind(8, static_cast<int>(e.status())).Bind(9, ControlsJson(e)).Bind(10, e.worker());
    s.Bind(11, e.dispatched_unix_us()).Bind(12, e.content_key()).Bind(13, e.cache_hit() ? 1 : 0);
    s.Bind(14, e.source_evaluation_id()).Bind(15, e.attempts());
    return s.Run();
  });
}

absl::Status EvaluationStore::RecordFinished(const v1::Evaluation& ev) {
  return Write([this, e = ev]() -> absl::Status {
    v1::Evaluation rl;
    *rl.mutable_rotor_loads() = e.rotor_loads();
    if (e.has_unsteady()) *rl.mutable_unsteady() = e.unsteady();
    Stmt s(db_,
           "UPDATE evaluations SET status=?2, cfx=?3, cfy=?4, cfz=?5, cmx=?6, cmy=?7, cmz=?8, "
           "rotor_loads=?9, worker=?10, message=?11, finished_us=?12, compute_s=?13, build_id=?14, "
           "cache_hit=?15, source_id=?16, attempts=?17, result_sha256=?18 WHERE id=?1");
    if (auto st = s.status(); !st.ok()) return st;
    const v1::Loads& l = e.loads();
    s.Bind(1, e.id()).Bind(2, static_cast<int>(e.status()));
    s.Bind(3, l.cfx())
        .Bind(4, l.cfy())
        .Bind(5, l.cfz())
        .Bind(6, l.cmx())
        .Bind(7, l.cmy())
        .Bind(8, l.cmz());
    const std::string blob = rl.SerializeAsString();
    const double loads[6] = {l.cfx(), l.cfy(), l.cfz(), l.cmx(), l.cmy(), l.cmz()};
    s.BindBlob(9, blob).Bind(10, e.worker()).Bind(11, e.message());
    s.Bind(18, e.status() == v1::EVALUATION_STATUS_DONE ? ResultChecksum(loads, blob) : "");
    s.Bind(12, e.finished_unix_us()).Bind(13, e.compute_seconds()).Bind(14, e.build_id());
    s.Bind(15, e.cache_hit() ? 1 : 0).Bind(16, e.source_evaluation_id()).Bind(17, e.attempts());
    if (auto st = s.Run(); !st.ok()) return st;
    // (Direct writes only: in a group commit the row is in the same batch.)
    if (!group_commit_ && sqlite3_changes(db_) != 1) {
      return absl::NotFoundError(absl::StrCat("evaluation '", e.id(), "' was never dispatched"));
    }
    return absl::OkStatus();
  });
}

namespace {
std::string FilterSql(const EvaluationFilter& f) {
  std::string where = " WHERE seq > ?1";
  if (!f.job_id.empty()) where += " AND job_id = ?2";
  if (f.status != v1::EVALUATION_STATUS_UNSPECIFIED) where += " AND status = ?3";
  if (!f.model.empty()) where += " AND model = ?4";
  return where;
}
void BindFilter(Stmt& s, const EvaluationFilter& f, int64_t after) {
  s.Bind(1, after);
  if (!f.job_id.empty()) s.Bind(2, f.job_id);
  if (f.status != v1::EVALUATION_STATUS_UNSPECIFIED) s.Bind(3, static_cast<int>(f.status));
  if (!f.model.empty()) s.Bind(4, f.model);
}
}  // namespace

absl::StatusOr<EvaluationPage> EvaluationStore::QueryEvaluations(const EvaluationFilter& filter,
                                                                 int page_size,
                                                                 const std::string& page_token) {
  FlushForRead();
  if (page_size <= 0) page_size = 100;
  if (page_size > 10000) {
    return absl::InvalidArgumentError(
        absl::StrCat("page_size: at most 10000 (got ", page_size, ")"));
  }
  int64_t after = 0;
  if (!page_token.empty() && !absl::SimpleAtoi(page_token, &after)) {
    return absl::InvalidArgumentError("page_token: not a token returned by QueryEvaluations");
  }
  std::lock_guard lock(mu_);
  const std::string sql = absl::StrCat("SELECT ", kEvalColumns, " FROM evaluations",
                                       FilterSql(filter), " ORDER BY seq LIMIT ?5");
  Stmt s(db_, sql.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  BindFilter(s, filter, after);
  s.Bind(5, page_size + 1);
  EvaluationPage page;
  int64_t last = 0;
  while (s.Step() == SQLITE_ROW) {
    if (static_cast<int>(page.evaluations.size()) == page_size) {
      page.next_page_token = absl::StrCat(last);
      break;
    }
    last = s.Int(20);
    page.evaluations.push_back(EvalFromRow(s));
  }
  return page;
}

absl::StatusOr<int64_t> EvaluationStore::CountEvaluations(const EvaluationFilter& filter) {
  FlushForRead();
  std::lock_guard lock(mu_);
  const std::string sql = absl::StrCat("SELECT COUNT(*) FROM evaluations", FilterSql(filter));
  Stmt s(db_, sql.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  BindFilter(s, filter, 0);
  if (s.Step() != SQLITE_ROW) return absl::InternalError(sqlite3_errmsg(db_));
  return s.Int(0);
}

absl::StatusOr<std::optional<v1::Evaluation>> EvaluationStore::GetEvaluation(
    const std::string& id) {
  std::lock_guard lock(mu_);
  const std::string sql = absl::StrCat("SELECT ", kEvalColumns, " FROM evaluations WHERE id = ?1");
  Stmt s(db_, sql.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, id);
  if (s.Step() != SQLITE_ROW) return std::optional<v1::Evaluation>();
  if (!ResultIntact(s)) {
    ReportDamaged(s.Text(0));
    return std::optional<v1::Evaluation>();  // computed again, its row rewritten
  }
  return std::optional<v1::Evaluation>(EvalFromRow(s));
}

void EvaluationStore::ReportDamaged(const std::string& id) {
  if (writer_options_.log) {
    writer_options_.log(absl::StrCat("store ", path_, ": evaluation ", id,
                                     "'s stored result fails its checksum (changed since it was "
                                     "written): not reused, computed again"));
  }
}

absl::StatusOr<std::optional<v1::Evaluation>> EvaluationStore::FindReusable(
    const std::string& content_key) {
  std::lock_guard lock(mu_);
  const std::string sql = absl::StrCat(
      "SELECT ", kEvalColumns,
      " FROM evaluations WHERE content_key = ?1 AND status = 3 AND invalidated = 0 AND "
      "cache_hit = 0 ORDER BY seq DESC");
  Stmt s(db_, sql.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, content_key);
  while (s.Step() == SQLITE_ROW) {
    if (ResultIntact(s)) return std::optional<v1::Evaluation>(EvalFromRow(s));
    ReportDamaged(s.Text(0));  // the next older copy, if any, or computed again
  }
  return std::optional<v1::Evaluation>();
}

absl::Status EvaluationStore::RecordAttempt(const AttemptRecord& attempt) {
  return Write([this, a = attempt]() -> absl::Status {
    Stmt s(db_,
           "INSERT OR REPLACE INTO evaluation_attempts (evaluation_id, attempt, worker, "
           "dispatched_us, "
           "finished_us, outcome, message) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, a.evaluation_id).Bind(2, a.attempt).Bind(3, a.worker).Bind(4, a.dispatched_us);
    s.Bind(5, a.finished_us).Bind(6, a.outcome).Bind(7, a.message);
    return s.Run();
  });
}

absl::StatusOr<std::vector<AttemptRecord>> EvaluationStore::Attempts(const std::string& job_id) {
  FlushForRead();
  std::lock_guard lock(mu_);
  Stmt s(db_,
         "SELECT a.evaluation_id, a.attempt, a.worker, a.dispatched_us, a.finished_us, a.outcome, "
         "a.message FROM evaluation_attempts a JOIN evaluations e ON e.id = a.evaluation_id "
         "WHERE e.job_id = ?1 ORDER BY e.seq, a.attempt");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, job_id);
  std::vector<AttemptRecord> out;
  while (s.Step() == SQLITE_ROW) {
    out.push_back({s.Text(0), static_cast<int>(s.Int(1)), s.Text(2), s.Int(3), s.Int(4), s.Text(5),
                   s.Text(6)});
  }
  return out;
}

absl::StatusOr<int64_t> EvaluationStore::Invalidate(const std::string& job_id,
                                                    const std::string& model,
                                                    const std::string& build_id) {
  if (job_id.empty() && model.empty() && build_id.empty()) {
    return absl::InvalidArgumentError("invalidate: give a job, a model or a build id");
  }
  FlushForRead();
  std::string sql =
      "UPDATE evaluations SET invalidated = 1 WHERE invalidated = 0 AND cache_hit = 0 AND status = "
      "3";
  if (!job_id.empty()) sql += " AND job_id = ?1";
  if (!model.empty()) sql += " AND model = ?2";
  if (!build_id.empty()) sql += " AND build_id = ?3";
  std::lock_guard lock(mu_);
  Stmt s(db_, sql.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  if (!job_id.empty()) s.Bind(1, job_id);
  if (!model.empty()) s.Bind(2, model);
  if (!build_id.empty()) s.Bind(3, build_id);
  if (auto st = s.Run(); !st.ok()) return st;
  return static_cast<int64_t>(sqlite3_changes(db_));
}

absl::Status EvaluationStore::Checkpoint(const v1::Job& job, const v1::IterationRecord& record) {
  v1::Job copy = job;
  copy.clear_history();
  // One transaction: a group commit is one already; a direct write makes one.
  return Write(
      [this, copy = std::move(copy), record]() -> absl::Status {
        if (auto st = InsertIteration(copy.id(), record); !st.ok()) return st;
        Stmt j(db_, "UPDATE jobs SET status=?2, message=?3, evaluations=?4, job=?5 WHERE id=?1");
        if (auto st = j.status(); !st.ok()) return st;
        j.Bind(1, copy.id()).Bind(2, static_cast<int>(copy.status())).Bind(3, copy.message());
        j.Bind(4, copy.evaluations()).BindBlob(5, copy.SerializeAsString());
        return j.Run();
      },
      /*transaction=*/true);
}

absl::Status EvaluationStore::Write(std::function<absl::Status()> op, bool transaction) {
  if (!group_commit_) {
    std::lock_guard lock(mu_);
    if (!transaction) return op();
    if (auto st = Exec("BEGIN IMMEDIATE"); !st.ok()) return st;
    absl::Status st = op();
    if (!st.ok()) {
      (void)Exec("ROLLBACK");
      return st;
    }
    return Exec("COMMIT");
  }
  {
    std::lock_guard q(queue_mu_);
    pending_.push_back(std::move(op));
    ++enqueued_;
  }
  queue_cv_.notify_one();
  return absl::OkStatus();
}

void EvaluationStore::Flush() {
  if (!group_commit_) return;
  std::unique_lock q(queue_mu_);
  const uint64_t target = enqueued_;
  flushed_cv_.wait(q, [&] { return committed_ >= target; });
}

bool EvaluationStore::FlushFor(std::chrono::milliseconds timeout) {
  if (!group_commit_) return true;
  std::unique_lock q(queue_mu_);
  const uint64_t target = enqueued_;
  return flushed_cv_.wait_for(q, timeout, [&] { return committed_ >= target; });
}

void EvaluationStore::FlushForRead() {
  if (!group_commit_) return;
  std::unique_lock q(queue_mu_);
  const uint64_t target = enqueued_;
  flushed_cv_.wait(q, [&] { return committed_ >= target || !write_error_.ok(); });
}

absl::Status EvaluationStore::WriteError() {
  std::lock_guard q(queue_mu_);
  return write_error_;
}

absl::Status EvaluationStore::WaitUntilWritable(const std::function<bool()>& stop,
                                                std::chrono::milliseconds poll) {
  std::unique_lock q(queue_mu_);
  while (!write_error_.ok()) {
    if (stop()) return write_error_;
    flushed_cv_.wait_for(q, poll);
  }
  return absl::OkStatus();
}

void EvaluationStore::WriterLoop() {
  std::unique_lock q(queue_mu_);
  std::vector<std::function<absl::Status()>> ops;  // the batch being committed
  std::vector<std::function<void()>> after;
  uint64_t batch_end = 0;
  std::chrono::milliseconds retry = writer_options_.first_retry;
  int failures = 0;
  auto first_failure = std::chrono::steady_clock::now();
  auto log = [this](const std::string& line) {
    if (writer_options_.log) writer_options_.log(line);
  };
  while (true) {
    if (ops.empty()) {
      queue_cv_.wait(q, [&] { return stop_ || !pending_.empty(); });
      if (pending_.empty()) break;  // stopping, all written
    }
    // Writes queued since a failed batch join it: one transaction for all.
    for (auto& op : pending_) ops.push_back(std::move(op));
    for (auto& fn : pending_after_) after.push_back(std::move(fn));
    pending_.clear();
    pending_after_.clear();
    batch_end = enqueued_;
    q.unlock();
    absl::Status error;
    {
      std::lock_guard lock(mu_);
      error = Exec("BEGIN IMMEDIATE");
      for (auto& op : ops) {
        if (!error.ok()) break;
        error = op();
      }
      if (error.ok()) {
        error = Exec("COMMIT");
        if (!error.ok()) (void)Exec("ROLLBACK");  // a failed COMMIT may leave it open
      } else {
        (void)Exec("ROLLBACK");
      }
    }
    if (error.ok()) {
      for (auto& fn : after) fn();
      q.lock();
      if (!write_error_.ok()) {
        const auto down =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - first_failure);
        log(absl::StrCat("store ", path_, ": writes succeed again after ", failures,
                         failures == 1 ? " failed commit" : " failed commits", " (",
                         absl::StrFormat("%.1f", down.count()), " s); nothing was lost"));
      }
      write_error_ = absl::OkStatus();
      failures = 0;
      retry = writer_options_.first_retry;
      ops.clear();
      after.clear();
      committed_ = batch_end;
      flushed_cv_.notify_all();
      continue;
    }
    // Nothing of the batch is committed: keep it, say so, retry with backoff.
    q.lock();
    if (failures++ == 0) first_failure = std::chrono::steady_clock::now();
    write_error_ = absl::UnavailableError(
        absl::StrCat("store ", path_, ": cannot write (", error.message(), "); ", ops.size(),
                     " writes held in memory and retried (at least every ",
                     absl::StrFormat("%.1f", writer_options_.max_retry.count() / 1000.0),
                     " s) until they succeed"));
    if (failures == 1 || (failures & (failures - 1)) == 0) {  // 1st, 2nd, 4th, 8th, ...
      log(absl::StrCat(write_error_.message(), " [failure ", failures, "]"));
    }
    flushed_cv_.notify_all();  // readers stop waiting for these writes
    if (stop_) {
      log(absl::StrCat("store ", path_, ": stopping with ", ops.size(), " writes not committed (",
                       error.message(), "); the next trimd redoes their evaluations"));
      break;
    }
    queue_cv_.wait_for(q, retry, [&] { return stop_; });
    retry = std::min(retry * 2, writer_options_.max_retry);
  }
}

void EvaluationStore::AfterCommit(std::function<void()> fn) {
  {
    std::lock_guard q(queue_mu_);
    if (group_commit_) {
      pending_after_.push_back(std::move(fn));
      pending_.push_back([] { return absl::OkStatus(); });  // wakes the writer
      ++enqueued_;
      fn = nullptr;
    }
  }
  if (fn) {
    fn();
  } else {
    queue_cv_.notify_one();
  }
}

void EvaluationStore::EnableGroupCommit(StoreWriterOptions options) {
  if (group_commit_) return;
  writer_options_ = std::move(options);
  stop_ = false;
  group_commit_ = true;
  writer_ = std::thread([this] { WriterLoop(); });
}

void EvaluationStore::StopGroupCommit() {
  if (!writer_.joinable()) return;
  {
    std::lock_guard q(queue_mu_);
    stop_ = true;
  }
  queue_cv_.notify_all();
  writer_.join();
  std::lock_guard q(queue_mu_);
  group_commit_ = false;
  // Writes that failed for good: nobody waits for them any more.
  pending_.clear();
  pending_after_.clear();
  committed_ = enqueued_;
  flushed_cv_.notify_all();
}

}  // namespace rotortrim::store
