#include "server/store/evaluation_store.h"

#include <google/protobuf/util/json_util.h>
#include <sqlite3.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <variant>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "proto/convert/wire.h"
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

// v4: records a user can query with SQL alone. Jobs get their case name,
// the request as submitted (proto3 JSON) and the flight condition as typed
// columns; evaluations get their controls and per-rotor results as rows of
// child tables (radians inside); views present them for users
// (docs/store.md). Rows of older stores are decoded into them by the
// migration (BackfillRecords).
constexpr const char* kMigrationV4 = R"sql(
ALTER TABLE jobs ADD COLUMN case_name TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN request_json TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN layers INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN advance_ratio REAL;
ALTER TABLE jobs ADD COLUMN speed_m_s REAL;
ALTER TABLE jobs ADD COLUMN density_kg_m3 REAL;
ALTER TABLE jobs ADD COLUMN speed_of_sound_m_s REAL;
ALTER TABLE jobs ADD COLUMN tip_speed_m_s REAL;
CREATE INDEX IF NOT EXISTS jobs_case ON jobs (case_name, created_us);
CREATE INDEX IF NOT EXISTS jobs_created ON jobs (created_us);
CREATE INDEX IF NOT EXISTS jobs_advance_ratio ON jobs (advance_ratio);
CREATE INDEX IF NOT EXISTS jobs_speed ON jobs (speed_m_s);
CREATE INDEX IF NOT EXISTS evaluations_finished ON evaluations (finished_us);
CREATE INDEX IF NOT EXISTS evaluations_worker ON evaluations (worker, seq);
CREATE TABLE IF NOT EXISTS evaluation_controls (
  seq INTEGER NOT NULL,          -- evaluations.seq
  name TEXT NOT NULL,            -- ROTOR.VAR or a linked control
  value_rad REAL NOT NULL,
  PRIMARY KEY (seq, name)
) WITHOUT ROWID;
CREATE INDEX IF NOT EXISTS evaluation_controls_value ON evaluation_controls (name, value_rad);
CREATE TABLE IF NOT EXISTS evaluation_rotors (
  seq INTEGER NOT NULL,          -- evaluations.seq
  rotor TEXT NOT NULL,
  cfx REAL, cfy REAL, cfz REAL, cmx REAL, cmy REAL, cmz REAL,
  inflow_ratio REAL, ct REAL, cq REAL, cp REAL, figure_of_merit REAL,
  beta0_rad REAL, beta1c_rad REAL, beta1s_rad REAL, tip_loss_factor REAL,
  PRIMARY KEY (seq, rotor)
) WITHOUT ROWID;
-- Each rotor of a job: its own tip speed, tip Mach number and advance ratio
-- (they differ from the reference rotor's when the rotors do).
CREATE TABLE IF NOT EXISTS job_rotors (
  job_id TEXT NOT NULL,
  rotor TEXT NOT NULL,
  radius_m REAL NOT NULL,
  tip_speed_m_s REAL NOT NULL,
  tip_mach REAL NOT NULL,
  advance_ratio REAL NOT NULL,
  PRIMARY KEY (job_id, rotor)
) WITHOUT ROWID;
-- The control and rotor names evaluation_table has a column for.
CREATE TABLE IF NOT EXISTS view_columns (
  kind TEXT NOT NULL,            -- control | rotor
  name TEXT NOT NULL,
  PRIMARY KEY (kind, name)
) WITHOUT ROWID;
CREATE VIEW IF NOT EXISTS job_table AS
SELECT id, case_name,
  CASE status WHEN 1 THEN 'queued' WHEN 2 THEN 'running' WHEN 3 THEN 'converged'
    WHEN 4 THEN 'failed' WHEN 5 THEN 'cancelled' ELSE 'unknown' END AS status,
  message, layers, evaluations,
  strftime('%Y-%m-%dT%H:%M:%fZ', created_us / 1e6, 'unixepoch') AS created,
  CASE WHEN finished_us > 0 THEN strftime('%Y-%m-%dT%H:%M:%fZ', finished_us / 1e6, 'unixepoch')
    END AS finished,
  CASE WHEN finished_us > 0 THEN (finished_us - created_us) / 1e6 END AS wall_s,
  advance_ratio, speed_m_s, density_kg_m3, speed_of_sound_m_s, tip_speed_m_s,
  created_us, finished_us
FROM jobs;
CREATE VIEW IF NOT EXISTS control_values AS
SELECT e.id AS evaluation_id, e.job_id, e.layer + 1 AS layer, c.name,
  c.value_rad * 57.29577951308232 AS value_deg, c.value_rad
FROM evaluation_controls c JOIN evaluations e ON e.seq = c.seq;
CREATE VIEW IF NOT EXISTS rotor_results AS
SELECT e.id AS evaluation_id, e.job_id, e.layer + 1 AS layer, r.rotor,
  r.cfx AS CFX, r.cfy AS CFY, r.cfz AS CFZ, r.cmx AS CMX, r.cmy AS CMY, r.cmz AS CMZ,
  r.ct AS CT, r.cq AS CQ, r.cp AS CP, r.inflow_ratio, r.figure_of_merit,
  r.beta0_rad * 57.29577951308232 AS beta0_deg, r.beta1c_rad * 57.29577951308232 AS beta1c_deg,
  r.beta1s_rad * 57.29577951308232 AS beta1s_deg, r.tip_loss_factor
FROM evaluation_rotors r JOIN evaluations e ON e.seq = r.seq;
)sql";

// v5: who: the client credential that submitted each job (jobs.owner; a
// client sees only its own jobs) and the credential of the worker that
// computed each evaluation and attempt (worker_credential; `trimctl evals
// invalidate --worker-credential`). Empty for rows written without access
// control, older rows included (docs/deployment.md, "Roles").
constexpr const char* kMigrationV5 = R"sql(
ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT '';
ALTER TABLE evaluations ADD COLUMN worker_credential TEXT NOT NULL DEFAULT '';
ALTER TABLE evaluation_attempts ADD COLUMN worker_credential TEXT NOT NULL DEFAULT '';
CREATE INDEX IF NOT EXISTS jobs_owner ON jobs (owner, created_us);
CREATE INDEX IF NOT EXISTS evaluations_worker_credential ON evaluations (worker_credential, seq);
DROP VIEW IF EXISTS job_table;
CREATE VIEW job_table AS
SELECT id, case_name,
  CASE status WHEN 1 THEN 'queued' WHEN 2 THEN 'running' WHEN 3 THEN 'converged'
    WHEN 4 THEN 'failed' WHEN 5 THEN 'cancelled' ELSE 'unknown' END AS status,
  message, layers, evaluations,
  strftime('%Y-%m-%dT%H:%M:%fZ', created_us / 1e6, 'unixepoch') AS created,
  CASE WHEN finished_us > 0 THEN strftime('%Y-%m-%dT%H:%M:%fZ', finished_us / 1e6, 'unixepoch')
    END AS finished,
  CASE WHEN finished_us > 0 THEN (finished_us - created_us) / 1e6 END AS wall_s,
  advance_ratio, speed_m_s, density_kg_m3, speed_of_sound_m_s, tip_speed_m_s,
  created_us, finished_us, owner
FROM jobs;
)sql";

constexpr const char* kMigrations[] = {kSchemaV1, kMigrationV2, kMigrationV3, kMigrationV4,
                                       kMigrationV5};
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
    "build_id, content_key, cache_hit, source_id, attempts, result_sha256, worker_credential, "
    "invalidated";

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
  e.set_worker_credential(s.Text(28));
  e.set_invalidated(s.Int(29) != 0);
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

constexpr double kRadPerDeg = 0.017453292519943295;

// A job's columns of schema v4 (kMigrationV4), from its request.
struct JobRecord {
  std::string case_name, request_json;
  int layers = 0;
  std::optional<double> advance_ratio, speed_m_s, density_kg_m3, speed_of_sound_m_s, tip_speed_m_s;
  struct Rotor {
    std::string name;
    double radius_m, tip_speed_m_s;
  };
  std::vector<Rotor> rotors;  // of a case that validates
};

JobRecord JobRecordOf(const v1::Job& job) {
  JobRecord r;
  const v1::TrimRequest& req = job.request();
  r.case_name = req.case_().name();
  google::protobuf::util::JsonPrintOptions opt;
  opt.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(req, &r.request_json, opt).ok()) {
    r.request_json.clear();
  }
  r.layers = req.layers_size();
  if (!req.has_case_()) return r;
  const v1::Flight& f = req.case_().flight();
  r.density_kg_m3 = f.density_kg_m3();
  r.speed_of_sound_m_s = f.speed_of_sound_m_s();
  if (f.freestream_case() == v1::Flight::kAdvanceRatio) r.advance_ratio = f.advance_ratio();
  if (f.freestream_case() == v1::Flight::kSpeedMS) r.speed_m_s = f.speed_m_s();
  // The other of advance ratio and speed from the reference rotor's tip
  // speed, as the models see it (a case without a reference rotor or a
  // positive tip speed has none).
  const v1::Case& c = req.case_();
  const int ref = convert::ReferenceRotorIndex(c);
  if (ref >= 0) {
    const double a = f.speed_of_sound_m_s();
    const double tip = convert::RotorOmega(c.rotors(ref), a) * c.rotors(ref).radius_m();
    if (std::isfinite(tip) && tip > 0) {
      r.tip_speed_m_s = tip;
      if (!r.speed_m_s && r.advance_ratio) r.speed_m_s = *r.advance_ratio * tip;
      if (!r.advance_ratio && r.speed_m_s) r.advance_ratio = *r.speed_m_s / tip;
      for (const v1::Rotor& rotor : c.rotors()) {
        r.rotors.push_back(
            {rotor.name(), rotor.radius_m(), convert::RotorOmega(rotor, a) * rotor.radius_m()});
      }
    }
  }
  return r;
}

void BindOptional(Stmt& s, int i, const std::optional<double>& v) {
  if (v) s.Bind(i, *v);  // unbound: NULL
}

absl::Status WriteJobRecord(sqlite3* db, const std::string& id, const JobRecord& r) {
  Stmt s(db,
         "UPDATE jobs SET case_name=?2, request_json=?3, layers=?4, advance_ratio=?5, "
         "speed_m_s=?6, density_kg_m3=?7, speed_of_sound_m_s=?8, tip_speed_m_s=?9 WHERE id=?1");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, id).Bind(2, r.case_name).Bind(3, r.request_json).Bind(4, r.layers);
  BindOptional(s, 5, r.advance_ratio);
  BindOptional(s, 6, r.speed_m_s);
  BindOptional(s, 7, r.density_kg_m3);
  BindOptional(s, 8, r.speed_of_sound_m_s);
  BindOptional(s, 9, r.tip_speed_m_s);
  if (auto st = s.Run(); !st.ok()) return st;
  Stmt d(db, "DELETE FROM job_rotors WHERE job_id = ?1");
  if (auto st = d.status(); !st.ok()) return st;
  d.Bind(1, id);
  if (auto st = d.Run(); !st.ok()) return st;
  for (const JobRecord::Rotor& rotor : r.rotors) {
    Stmt ins(db,
             "INSERT INTO job_rotors (job_id, rotor, radius_m, tip_speed_m_s, tip_mach, "
             "advance_ratio) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
    if (auto st = ins.status(); !st.ok()) return st;
    ins.Bind(1, id).Bind(2, rotor.name).Bind(3, rotor.radius_m).Bind(4, rotor.tip_speed_m_s);
    const double a = r.speed_of_sound_m_s.value_or(0);
    ins.Bind(5, a > 0 ? rotor.tip_speed_m_s / a : 0.0);
    ins.Bind(6, rotor.tip_speed_m_s > 0 ? r.speed_m_s.value_or(0) / rotor.tip_speed_m_s : 0.0);
    if (auto st = ins.Run(); !st.ok()) return st;
  }
  return absl::OkStatus();
}

std::string SqlLiteral(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

// A column name of evaluation_table: letters, digits and '_' (so it needs no
// quoting in SQL or pandas), e.g. "main.theta0" -> main_theta0.
std::string ColumnName(const std::string& name) {
  std::string out;
  for (char c : name) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

constexpr const char* kDegPerRad = "57.29577951308232";

// evaluation_table: one row per evaluation, one column per control (degrees)
// and per rotor result that view_columns lists, the job's flight condition
// joined. Recreated when a new control or rotor name is stored.
absl::Status RebuildEvaluationTable(sqlite3* db) {
  std::string sql =
      "DROP VIEW IF EXISTS evaluation_table;\n"
      "CREATE VIEW evaluation_table AS SELECT e.id, e.job_id, j.case_name, e.layer + 1 AS layer, "
      "e.iteration, e.point, e.model, CASE e.status WHEN 1 THEN 'queued' WHEN 2 THEN 'running' "
      "WHEN 3 THEN 'done' WHEN 4 THEN 'failed' WHEN 5 THEN 'cancelled' ELSE 'unknown' END AS "
      "status, e.worker, e.worker_credential, e.build_id, e.cache_hit, e.source_id AS "
      "source_evaluation_id, e.attempts, "
      "e.invalidated, CASE WHEN e.dispatched_us > 0 THEN strftime('%Y-%m-%dT%H:%M:%fZ', "
      "e.dispatched_us / 1e6, 'unixepoch') END AS dispatched, CASE WHEN e.finished_us > 0 THEN "
      "strftime('%Y-%m-%dT%H:%M:%fZ', e.finished_us / 1e6, 'unixepoch') END AS finished, "
      "e.compute_s, j.advance_ratio, j.speed_m_s, j.density_kg_m3, j.speed_of_sound_m_s";
  for (const char* l : {"cfx", "cfy", "cfz", "cmx", "cmy", "cmz"}) {
    std::string upper = l;
    for (char& c : upper) c = static_cast<char>(std::toupper(c));
    absl::StrAppend(&sql, ", CASE WHEN e.status = 3 THEN e.", l, " END AS ", upper);
  }
  Stmt names(db, "SELECT kind, name FROM view_columns ORDER BY kind, name");
  if (auto st = names.status(); !st.ok()) return st;
  std::vector<std::string> controls, rotors;
  int rc;
  while ((rc = names.Step()) == SQLITE_ROW) {
    (names.Text(0) == "control" ? controls : rotors).push_back(names.Text(1));
  }
  if (rc != SQLITE_DONE) return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db)));
  for (const std::string& c : controls) {
    absl::StrAppend(&sql, ", (SELECT c.value_rad * ", kDegPerRad,
                    " FROM evaluation_controls c WHERE c.seq = e.seq AND c.name = ", SqlLiteral(c),
                    ") AS \"", ColumnName(c), "_deg\"");
  }
  const std::pair<const char*, const char*> rotor_columns[] = {
      {"cfx", "CFX"},
      {"cfy", "CFY"},
      {"cfz", "CFZ"},
      {"cmx", "CMX"},
      {"cmy", "CMY"},
      {"cmz", "CMZ"},
      {"ct", "CT"},
      {"cq", "CQ"},
      {"cp", "CP"},
      {"inflow_ratio", "inflow_ratio"},
      {"beta0_rad * 57.29577951308232", "beta0_deg"},
      {"beta1c_rad * 57.29577951308232", "beta1c_deg"},
      {"beta1s_rad * 57.29577951308232", "beta1s_deg"}};
  for (const std::string& r : rotors) {
    for (const auto& [expr, column] : rotor_columns) {
      absl::StrAppend(&sql, ", (SELECT r.", expr,
                      " FROM evaluation_rotors r WHERE r.seq = e.seq AND r.rotor = ", SqlLiteral(r),
                      ") AS \"", ColumnName(r), "_", column, "\"");
    }
  }
  sql += " FROM evaluations e LEFT JOIN jobs j ON j.id = e.job_id;";
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    return absl::InternalError(absl::StrCat("sqlite: evaluation_table: ", msg));
  }
  return absl::OkStatus();
}

// Records that evaluation_table needs a column for this control or rotor
// (kind "control" or "rotor"); recreates the view when it is new.
absl::Status NoteViewColumn(sqlite3* db, const char* kind, const std::string& name) {
  // The view's SQL names its columns: only names of printable ASCII get one
  // (the request validator allows no other; a worker's result could).
  for (char c : name) {
    if (c < 0x20 || c > 0x7e) return absl::OkStatus();
  }
  Stmt s(db, "INSERT OR IGNORE INTO view_columns (kind, name) VALUES (?1, ?2)");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, std::string(kind)).Bind(2, name);
  if (auto st = s.Run(); !st.ok()) return st;
  if (sqlite3_changes(db) == 0) return absl::OkStatus();
  return RebuildEvaluationTable(db);
}

absl::Status WriteControls(sqlite3* db, int64_t seq,
                           const std::vector<std::pair<std::string, double>>& controls_deg) {
  for (const auto& [name, deg] : controls_deg) {
    Stmt s(db,
           "INSERT OR REPLACE INTO evaluation_controls (seq, name, value_rad) VALUES (?1, ?2, ?3)");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, seq).Bind(2, name).Bind(3, deg * kRadPerDeg);
    if (auto st = s.Run(); !st.ok()) return st;
    if (auto st = NoteViewColumn(db, "control", name); !st.ok()) return st;
  }
  return absl::OkStatus();
}

absl::Status WriteRotors(sqlite3* db, int64_t seq,
                         const google::protobuf::RepeatedPtrField<v1::RotorLoads>& rotors) {
  {
    Stmt d(db, "DELETE FROM evaluation_rotors WHERE seq = ?1");
    if (auto st = d.status(); !st.ok()) return st;
    d.Bind(1, seq);
    if (auto st = d.Run(); !st.ok()) return st;
  }
  for (const v1::RotorLoads& r : rotors) {
    Stmt s(db,
           "INSERT OR REPLACE INTO evaluation_rotors (seq, rotor, cfx, cfy, cfz, cmx, cmy, cmz, "
           "inflow_ratio, ct, cq, cp, figure_of_merit, beta0_rad, beta1c_rad, beta1s_rad, "
           "tip_loss_factor) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, "
           "?15, ?16, ?17)");
    if (auto st = s.status(); !st.ok()) return st;
    const v1::Loads& l = r.loads();
    s.Bind(1, seq).Bind(2, r.rotor()).Bind(3, l.cfx()).Bind(4, l.cfy()).Bind(5, l.cfz());
    s.Bind(6, l.cmx()).Bind(7, l.cmy()).Bind(8, l.cmz()).Bind(9, r.inflow_ratio());
    s.Bind(10, r.ct()).Bind(11, r.cq()).Bind(12, r.cp()).Bind(13, r.figure_of_merit());
    s.Bind(14, r.beta0_deg() * kRadPerDeg).Bind(15, r.beta1c_deg() * kRadPerDeg);
    s.Bind(16, r.beta1s_deg() * kRadPerDeg).Bind(17, r.tip_loss_factor());
    if (auto st = s.Run(); !st.ok()) return st;
    if (auto st = NoteViewColumn(db, "rotor", r.rotor()); !st.ok()) return st;
  }
  return absl::OkStatus();
}

std::vector<std::pair<std::string, double>> ControlsOf(const v1::Evaluation& e) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& c : e.controls()) out.emplace_back(c.name(), c.value_deg());
  return out;
}

absl::StatusOr<int64_t> SeqOf(sqlite3* db, const std::string& id) {
  Stmt s(db, "SELECT seq FROM evaluations WHERE id = ?1");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, id);
  const int rc = s.Step();
  if (rc == SQLITE_ROW) return s.Int(0);
  if (rc == SQLITE_DONE) {
    return absl::NotFoundError(absl::StrCat("evaluation '", id, "' was never dispatched"));
  }
  return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db)));
}

// Schema v4: the typed columns and child rows of what is already stored,
// decoded from the job blobs, the controls JSON and the per-rotor blobs.
absl::Status BackfillRecords(sqlite3* db) {
  {
    Stmt jobs(db, "SELECT id, job FROM jobs");
    if (auto st = jobs.status(); !st.ok()) return st;
    int rc;
    while ((rc = jobs.Step()) == SQLITE_ROW) {
      v1::Job job;
      if (!job.ParseFromString(jobs.Blob(1))) {
        return absl::DataLossError(
            absl::StrCat("job '", jobs.Text(0), "': stored record is unreadable"));
      }
      if (auto st = WriteJobRecord(db, jobs.Text(0), JobRecordOf(job)); !st.ok()) return st;
    }
    if (rc != SQLITE_DONE) return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db)));
  }
  Stmt evals(db, "SELECT seq, id, controls, rotor_loads FROM evaluations ORDER BY seq");
  if (auto st = evals.status(); !st.ok()) return st;
  int rc;
  while ((rc = evals.Step()) == SQLITE_ROW) {
    const int64_t seq = evals.Int(0);
    const auto controls = nlohmann::ordered_json::parse(evals.Text(2), nullptr, false);
    if (!controls.is_object()) {
      return absl::DataLossError(
          absl::StrCat("evaluation '", evals.Text(1), "': stored controls are not a JSON object"));
    }
    std::vector<std::pair<std::string, double>> values;
    for (const auto& [name, value] : controls.items()) {
      if (!value.is_number()) {
        return absl::DataLossError(
            absl::StrCat("evaluation '", evals.Text(1), "': control '", name, "' is not a number"));
      }
      values.emplace_back(name, value.get<double>());
    }
    if (auto st = WriteControls(db, seq, values); !st.ok()) return st;
    v1::Evaluation rl;
    if (!rl.ParseFromString(evals.Blob(3))) {
      return absl::DataLossError(
          absl::StrCat("evaluation '", evals.Text(1), "': stored rotor loads are unreadable"));
    }
    if (auto st = WriteRotors(db, seq, rl.rotor_loads()); !st.ok()) return st;
  }
  if (rc != SQLITE_DONE) return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db)));
  return RebuildEvaluationTable(db);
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
    if (s.ok() && v + 1 == 4) s = BackfillRecords(db);
    if (s.ok() && v + 1 == 5) s = RebuildEvaluationTable(db);  // with worker_credential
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
  // The typed columns come from the request, which does not change: they
  // are worked out once per job and store connection, here rather than in
  // the writer, so they delay neither the commits nor other jobs' writes.
  std::optional<JobRecord> record;
  {
    std::lock_guard lock(recorded_mu_);
    if (recorded_jobs_.insert(copy.id()).second) record = JobRecordOf(copy);
  }
  const std::string id = copy.id();
  const bool first = record.has_value();
  absl::Status written = Write([this, copy = std::move(copy),
                                record = std::move(record)]() -> absl::Status {
    Stmt s(
        db_,
        "INSERT INTO jobs (id, status, message, created_us, finished_us, evaluations, job, owner) "
        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) ON CONFLICT(id) DO UPDATE SET status=?2, "
        "message=?3, finished_us=?5, evaluations=?6, job=?7");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, copy.id()).Bind(2, static_cast<int>(copy.status())).Bind(3, copy.message());
    s.Bind(4, copy.created_unix_us()).Bind(5, copy.finished_unix_us()).Bind(6, copy.evaluations());
    s.BindBlob(7, copy.SerializeAsString()).Bind(8, copy.owner());
    if (auto st = s.Run(); !st.ok()) return st;
    return record ? WriteJobRecord(db_, copy.id(), *record) : absl::OkStatus();
  });
  if (!written.ok() && first) {  // a direct write that failed: the next one writes them
    std::lock_guard lock(recorded_mu_);
    recorded_jobs_.erase(id);
  }
  return written;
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
    job.set_case_name(job.request().case_().name());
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
  JobFilter filter;
  filter.status = status;
  return ListJobs(page_size, page_token, filter);
}

absl::StatusOr<JobPage> EvaluationStore::ListJobs(int page_size, const std::string& page_token,
                                                  const JobFilter& filter) {
  FlushForRead();
  if (page_size <= 0) page_size = 100;
  int64_t after = 0;
  if (!page_token.empty() && !absl::SimpleAtoi(page_token, &after)) {
    return absl::InvalidArgumentError("page_token: not a token returned by ListTrims");
  }
  std::lock_guard lock(mu_);
  Stmt s(db_,
         "SELECT rowid, job, case_name FROM jobs WHERE rowid > ?1 AND (?3 = 0 OR status = ?3) "
         "AND (?4 = '' OR case_name = ?4 OR (case_name >= ?4 || ' [' AND case_name < ?4 || "
         "' \\')) AND (?5 = 0 OR created_us >= ?5) AND (?6 = 0 OR "
         "created_us < ?6) AND (?7 = 0 OR owner = ?8) ORDER BY rowid LIMIT ?2");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, after).Bind(2, page_size + 1).Bind(3, static_cast<int64_t>(filter.status));
  s.Bind(4, filter.case_name).Bind(5, filter.created_since_us).Bind(6, filter.created_until_us);
  s.Bind(7, filter.owner ? 1 : 0).Bind(8, filter.owner.value_or(""));
  JobPage page;
  int64_t last = 0;
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    if (static_cast<int>(page.jobs.size()) == page_size) {
      page.next_page_token = absl::StrCat(last);
      break;
    }
    last = s.Int(0);
    v1::Job job;
    if (!job.ParseFromString(s.Blob(1))) return absl::DataLossError("stored job is unreadable");
    job.clear_request();
    job.set_case_name(s.Text(2));
    page.jobs.push_back(std::move(job));
  }
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
    return absl::InternalError(absl::StrCat("store ", path_, ": sqlite: ", sqlite3_errmsg(db_)));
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
           "status, controls, worker, dispatched_us, content_key, cache_hit, source_id, attempts, "
           "worker_credential) "
           "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16) "
           "ON CONFLICT(id) DO UPDATE SET status=?8, worker=?10, dispatched_us=?11, attempts=?15, "
           "worker_credential=?16, invalidated=0");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, e.id()).Bind(2, e.job_id()).Bind(3, e.layer()).Bind(4, e.iteration());
    s.Bind(5, e.point()).Bind(6, e.model()).Bind(7, SettingsJson(e));
    s.Bind(8, static_cast<int>(e.status())).Bind(9, ControlsJson(e)).Bind(10, e.worker());
    s.Bind(11, e.dispatched_unix_us()).Bind(12, e.content_key()).Bind(13, e.cache_hit() ? 1 : 0);
    s.Bind(14, e.source_evaluation_id()).Bind(15, e.attempts()).Bind(16, e.worker_credential());
    if (auto st = s.Run(); !st.ok()) return st;
    absl::StatusOr<int64_t> seq = SeqOf(db_, e.id());
    if (!seq.ok()) return seq.status();
    return WriteControls(db_, *seq, ControlsOf(e));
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
           "cache_hit=?15, source_id=?16, attempts=?17, result_sha256=?18, worker_credential=?19 "
           "WHERE id=?1");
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
    s.Bind(19, e.worker_credential());
    if (auto st = s.Run(); !st.ok()) return st;
    // (Direct writes only: in a group commit the row is in the same batch.)
    if (!group_commit_ && sqlite3_changes(db_) != 1) {
      return absl::NotFoundError(absl::StrCat("evaluation '", e.id(), "' was never dispatched"));
    }
    absl::StatusOr<int64_t> seq = SeqOf(db_, e.id());
    if (absl::IsNotFound(seq.status())) return absl::OkStatus();  // see above
    if (!seq.ok()) return seq.status();
    return WriteRotors(db_, *seq, e.rotor_loads());
  });
}

namespace {

// A query's WHERE clause and what it binds, in order ('?' placeholders).
struct Sql {
  std::string text;
  std::vector<std::variant<int64_t, double, std::string>> binds;
  void Bind(Stmt& s) const {
    for (size_t i = 0; i < binds.size(); ++i) {
      const int n = static_cast<int>(i) + 1;
      std::visit([&](const auto& v) { s.Bind(n, v); }, binds[i]);
    }
  }
};

constexpr const char* kFlightColumns[] = {"advance_ratio", "speed_m_s", "density_kg_m3",
                                          "speed_of_sound_m_s"};
constexpr const char* kLoadNames[] = {"CFX", "CFY", "CFZ", "CMX", "CMY", "CMZ"};
constexpr const char* kRotorResults[][2] = {{"CFX", "cfx"},
                                            {"CFY", "cfy"},
                                            {"CFZ", "cfz"},
                                            {"CMX", "cmx"},
                                            {"CMY", "cmy"},
                                            {"CMZ", "cmz"},
                                            {"CT", "ct"},
                                            {"CQ", "cq"},
                                            {"CP", "cp"},
                                            {"inflow_ratio", "inflow_ratio"},
                                            {"figure_of_merit", "figure_of_merit"}};

// A quantity of an evaluation as SQL on `evaluations e`, with its binds,
// and the factor from the caller's unit to the stored one.
struct Quantity {
  std::string expr;
  std::vector<std::variant<int64_t, double, std::string>> binds;
  double scale = 1;
};

absl::StatusOr<Quantity> ResolveQuantity(sqlite3* db, const std::string& field,
                                         const std::string& what) {
  for (const char* c : kFlightColumns) {
    if (field == c)
      return Quantity{absl::StrCat("(SELECT j.", c, " FROM jobs j WHERE j.id = e.job_id)"), {}};
  }
  for (const char* l : kLoadNames) {
    if (field == l) {
      std::string lower = l;
      for (char& ch : lower) ch = static_cast<char>(std::tolower(ch));
      return Quantity{absl::StrCat("(CASE WHEN e.status = 3 THEN e.", lower, " END)"), {}};
    }
  }
  if (field == "compute_s") return Quantity{"e.compute_s", {}};
  if (field == "dispatched") return Quantity{"e.dispatched_us", {}};
  if (field == "finished") return Quantity{"e.finished_us", {}};
  if (const size_t dot = field.find('.'); dot != std::string::npos) {
    const std::string rotor = field.substr(0, dot), load = field.substr(dot + 1);
    for (const auto& [name, column] : kRotorResults) {
      if (load == name) {
        return Quantity{absl::StrCat("(SELECT r.", column,
                                     " FROM evaluation_rotors r WHERE r.seq = e.seq AND r.rotor = "
                                     "? AND e.status = 3)"),
                        {rotor}};
      }
    }
  }
  Stmt known(db, "SELECT 1 FROM view_columns WHERE kind = 'control' AND name = ?1");
  if (auto st = known.status(); !st.ok()) return st;
  known.Bind(1, field);
  const int rc = known.Step();
  if (rc == SQLITE_ROW) {
    return Quantity{
        "(SELECT c.value_rad FROM evaluation_controls c WHERE c.seq = e.seq AND c.name = ?)",
        {field},
        kRadPerDeg};
  }
  if (rc != SQLITE_DONE) return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db)));
  return absl::InvalidArgumentError(absl::StrCat(
      what, ": '", field,
      "' is not a stored quantity (flight: advance_ratio, speed_m_s, density_kg_m3, "
      "speed_of_sound_m_s; loads: CFX .. CMZ; rotor results: ROTOR.CFX .. ROTOR.CMZ, ROTOR.CT, "
      "ROTOR.CQ, ROTOR.CP, ROTOR.inflow_ratio, ROTOR.figure_of_merit; compute_s; or a control "
      "name of a stored evaluation, e.g. main.theta0)"));
}

absl::StatusOr<Sql> FilterSql(sqlite3* db, const EvaluationFilter& f) {
  Sql q;
  q.text = " WHERE 1";
  if (!f.job_id.empty()) {
    q.text += " AND e.job_id = ?";
    q.binds.emplace_back(f.job_id);
  }
  if (!f.job_ids.empty()) {
    if (f.job_ids.size() > kMaxFilterJobIds) {
      return absl::InvalidArgumentError(absl::StrCat("job_ids: at most ", kMaxFilterJobIds,
                                                     " job ids (got ", f.job_ids.size(), ")"));
    }
    q.text += " AND e.job_id IN (?";
    for (size_t i = 1; i < f.job_ids.size(); ++i) q.text += ", ?";
    q.text += ")";
    for (const std::string& id : f.job_ids) q.binds.emplace_back(id);
  }
  if (f.status != v1::EVALUATION_STATUS_UNSPECIFIED) {
    q.text += " AND e.status = ?";
    q.binds.emplace_back(static_cast<int64_t>(f.status));
  }
  if (!f.model.empty()) {
    q.text += " AND e.model = ?";
    q.binds.emplace_back(f.model);
  }
  if (!f.case_name.empty()) {
    // The case, and the points of a sweep of it ("NAME [KEY=VALUE ...]").
    q.text +=
        " AND e.job_id IN (SELECT id FROM jobs WHERE case_name = ? OR (case_name >= ? AND "
        "case_name < ?))";
    q.binds.emplace_back(f.case_name);
    q.binds.emplace_back(f.case_name + " [");
    q.binds.emplace_back(f.case_name + " \\");
  }
  if (f.layer >= 0) {
    q.text += " AND e.layer = ?";
    q.binds.emplace_back(static_cast<int64_t>(f.layer));
  }
  if (!f.worker.empty()) {
    q.text += " AND e.worker = ?";
    q.binds.emplace_back(f.worker);
  }
  if (!f.worker_credential.empty()) {
    q.text += " AND e.worker_credential = ?";
    q.binds.emplace_back(f.worker_credential);
  }
  if (f.owner) {
    q.text += " AND e.job_id IN (SELECT id FROM jobs WHERE owner = ?)";
    q.binds.emplace_back(*f.owner);
  }
  if (f.finished_since_us > 0) {
    q.text += " AND e.finished_us >= ?";
    q.binds.emplace_back(f.finished_since_us);
  }
  if (f.finished_until_us > 0) {
    q.text += " AND e.finished_us > 0 AND e.finished_us < ?";
    q.binds.emplace_back(f.finished_until_us);
  }
  // Whether a job, case or flight condition narrows the rows to a few jobs'
  // evaluations (found by evaluations_job): control ranges are then checked
  // row by row instead of listing every evaluation in them.
  bool narrowed = !f.job_id.empty() || !f.job_ids.empty() || !f.case_name.empty() || f.owner;
  for (const RangeFilter& r : f.ranges) {
    for (const char* c : kFlightColumns) narrowed = narrowed || r.field == c;
  }
  for (const RangeFilter& r : f.ranges) {
    if (!r.min && !r.max) {
      return absl::InvalidArgumentError(absl::StrCat("ranges: '", r.field, "' has no bound"));
    }
    if ((r.min && !std::isfinite(*r.min)) || (r.max && !std::isfinite(*r.max))) {
      return absl::InvalidArgumentError(
          absl::StrCat("ranges: '", r.field, "': bounds must be finite numbers"));
    }
    // Flight conditions go through the jobs' indexes, controls through
    // evaluation_controls_value: the evaluations then by evaluations_job.
    bool flight = false;
    for (const char* c : kFlightColumns) flight = flight || r.field == c;
    absl::StatusOr<Quantity> quantity = ResolveQuantity(db, r.field, "ranges");
    if (!quantity.ok()) return quantity.status();
    std::string cond;
    std::vector<std::variant<int64_t, double, std::string>> bounds;
    if (r.min) {
      cond += r.min_inclusive ? " >= ?" : " > ?";
      bounds.emplace_back(*r.min * quantity->scale);
    }
    if (r.max) {
      if (r.min) cond += " AND {}";
      cond += r.max_inclusive ? " <= ?" : " < ?";
      bounds.emplace_back(*r.max * quantity->scale);
    }
    auto expand = [&](const std::string& lhs) {
      std::string out = cond;
      for (size_t p; (p = out.find("{}")) != std::string::npos;) out.replace(p, 2, lhs);
      return lhs + out;
    };
    if (flight) {
      q.text += absl::StrCat(" AND e.job_id IN (SELECT id FROM jobs WHERE ", expand(r.field), ")");
    } else if (quantity->scale != 1) {  // a control
      q.text += narrowed ? absl::StrCat(
                               " AND EXISTS (SELECT 1 FROM evaluation_controls c WHERE c.seq = "
                               "e.seq AND c.name = ? AND ",
                               expand("c.value_rad"), ")")
                         : absl::StrCat(
                               " AND e.seq IN (SELECT seq FROM evaluation_controls WHERE name = "
                               "? AND ",
                               expand("value_rad"), ")");
      q.binds.insert(q.binds.end(), quantity->binds.begin(), quantity->binds.end());
      q.binds.insert(q.binds.end(), bounds.begin(), bounds.end());
      continue;
    } else {
      q.text += absl::StrCat(" AND ", expand(quantity->expr));
      // The expression's binds come once per use of it.
      for (int i = 0; i < (r.min && r.max ? 2 : 1); ++i) {
        q.binds.insert(q.binds.end(), quantity->binds.begin(), quantity->binds.end());
        q.binds.push_back(bounds[i]);
      }
      continue;
    }
    q.binds.insert(q.binds.end(), bounds.begin(), bounds.end());
  }
  return q;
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
  // Store order pages by seq (the last one seen); a sorted query by offset.
  int64_t after = 0;
  if (!page_token.empty() && !absl::SimpleAtoi(page_token, &after)) {
    return absl::InvalidArgumentError("page_token: not a token returned by QueryEvaluations");
  }
  std::lock_guard lock(mu_);
  absl::StatusOr<Sql> where = FilterSql(db_, filter);
  if (!where.ok()) return where.status();
  std::string order = " ORDER BY e.seq";
  std::vector<std::variant<int64_t, double, std::string>> order_binds;
  if (!filter.sort.empty()) {
    const bool descending = filter.sort[0] == '-';
    const std::string field = descending ? filter.sort.substr(1) : filter.sort;
    absl::StatusOr<Quantity> q = ResolveQuantity(db_, field, "sort");
    if (!q.ok()) return q.status();
    order = absl::StrCat(" ORDER BY ", q->expr, descending ? " DESC" : " ASC", ", e.seq");
    order_binds = q->binds;
  } else {
    where->text += " AND e.seq > ?";
    where->binds.emplace_back(after);
  }
  Sql sql = *where;
  sql.text = absl::StrCat("SELECT ", kEvalColumns, " FROM evaluations e", where->text, order,
                          " LIMIT ? OFFSET ?");
  sql.binds.insert(sql.binds.end(), order_binds.begin(), order_binds.end());
  sql.binds.emplace_back(static_cast<int64_t>(page_size + 1));
  sql.binds.emplace_back(filter.sort.empty() ? int64_t{0} : after);
  Stmt s(db_, sql.text.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  sql.Bind(s);
  EvaluationPage page;
  int64_t last = 0;
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    if (static_cast<int>(page.evaluations.size()) == page_size) {
      page.next_page_token = absl::StrCat(filter.sort.empty() ? last : after + page_size);
      break;
    }
    last = s.Int(20);
    page.evaluations.push_back(EvalFromRow(s));
  }
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
    return absl::InternalError(absl::StrCat("store ", path_, ": sqlite: ", sqlite3_errmsg(db_)));
  }
  return page;
}

absl::StatusOr<int64_t> EvaluationStore::CountEvaluations(const EvaluationFilter& filter) {
  FlushForRead();
  std::lock_guard lock(mu_);
  absl::StatusOr<Sql> where = FilterSql(db_, filter);
  if (!where.ok()) return where.status();
  const std::string sql = absl::StrCat("SELECT COUNT(*) FROM evaluations e", where->text);
  Stmt s(db_, sql.c_str());
  if (auto st = s.status(); !st.ok()) return st;
  where->Bind(s);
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
           "dispatched_us, finished_us, outcome, message, worker_credential) VALUES (?1, ?2, ?3, "
           "?4, ?5, ?6, ?7, ?8)");
    if (auto st = s.status(); !st.ok()) return st;
    s.Bind(1, a.evaluation_id).Bind(2, a.attempt).Bind(3, a.worker).Bind(4, a.dispatched_us);
    s.Bind(5, a.finished_us).Bind(6, a.outcome).Bind(7, a.message).Bind(8, a.worker_credential);
    return s.Run();
  });
}

absl::StatusOr<std::vector<AttemptRecord>> EvaluationStore::Attempts(const std::string& job_id) {
  FlushForRead();
  std::lock_guard lock(mu_);
  Stmt s(db_,
         "SELECT a.evaluation_id, a.attempt, a.worker, a.dispatched_us, a.finished_us, a.outcome, "
         "a.message, a.worker_credential FROM evaluation_attempts a JOIN evaluations e ON e.id = "
         "a.evaluation_id "
         "WHERE e.job_id = ?1 ORDER BY e.seq, a.attempt");
  if (auto st = s.status(); !st.ok()) return st;
  s.Bind(1, job_id);
  std::vector<AttemptRecord> out;
  while (s.Step() == SQLITE_ROW) {
    out.push_back({s.Text(0), static_cast<int>(s.Int(1)), s.Text(2), s.Int(3), s.Int(4), s.Text(5),
                   s.Text(6), s.Text(7)});
  }
  return out;
}

absl::StatusOr<InvalidateResult> EvaluationStore::Invalidate(const InvalidateFilter& f) {
  if (f.job_id.empty() && f.model.empty() && f.build_id.empty() && f.worker.empty() &&
      f.worker_credential.empty()) {
    return absl::InvalidArgumentError(
        "invalidate: give a job, a model, a build id, a worker or a worker credential");
  }
  FlushForRead();
  std::string where = "invalidated = 0 AND cache_hit = 0 AND status = 3";
  if (!f.job_id.empty()) where += " AND job_id = ?1";
  if (!f.model.empty()) where += " AND model = ?2";
  if (!f.build_id.empty()) where += " AND build_id = ?3";
  if (!f.worker.empty()) where += " AND worker = ?4";
  if (!f.worker_credential.empty()) where += " AND worker_credential = ?5";
  std::lock_guard lock(mu_);
  if (auto st = Exec("BEGIN IMMEDIATE"); !st.ok()) return st;
  InvalidateResult result;
  absl::Status st = [&]() -> absl::Status {
    if (auto e = Exec("CREATE TEMP TABLE IF NOT EXISTS invalidating (id TEXT PRIMARY KEY); "
                      "DELETE FROM invalidating");
        !e.ok()) {
      return e;
    }
    Stmt pick(
        db_,
        absl::StrCat("INSERT INTO invalidating SELECT id FROM evaluations WHERE ", where).c_str());
    if (auto e = pick.status(); !e.ok()) return e;
    if (!f.job_id.empty()) pick.Bind(1, f.job_id);
    if (!f.model.empty()) pick.Bind(2, f.model);
    if (!f.build_id.empty()) pick.Bind(3, f.build_id);
    if (!f.worker.empty()) pick.Bind(4, f.worker);
    if (!f.worker_credential.empty()) pick.Bind(5, f.worker_credential);
    if (auto e = pick.Run(); !e.ok()) return e;
    if (auto e = Exec("UPDATE evaluations SET invalidated = 1 WHERE id IN (SELECT id FROM "
                      "invalidating)");
        !e.ok()) {
      return e;
    }
    result.invalidated = sqlite3_changes(db_);
    // The jobs whose answers rest on them: those that computed them and
    // those that reused them.
    Stmt jobs(db_,
              "SELECT job_id FROM evaluations WHERE id IN (SELECT id FROM invalidating) OR "
              "source_id IN (SELECT id FROM invalidating) GROUP BY job_id ORDER BY MIN(seq) "
              "LIMIT ?1");
    if (auto e = jobs.status(); !e.ok()) return e;
    jobs.Bind(1, static_cast<int64_t>(kMaxAffectedJobs));
    int rc;
    while ((rc = jobs.Step()) == SQLITE_ROW) result.affected_job_ids.push_back(jobs.Text(0));
    if (rc != SQLITE_DONE) {
      return absl::InternalError(absl::StrCat("store ", path_, ": sqlite: ", sqlite3_errmsg(db_)));
    }
    return Exec("DELETE FROM invalidating");
  }();
  if (st.ok()) st = Exec("COMMIT");
  if (!st.ok()) {
    (void)Exec("ROLLBACK");  // the error to report is st's
    return st;
  }
  return result;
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
