#include "client/store_backup.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace rotortrim::client {
namespace {

// Closes a connection when it goes out of scope.
struct Db {
  sqlite3* db = nullptr;
  ~Db() {
    if (db != nullptr) sqlite3_close(db);
  }
  std::string Error() const { return db != nullptr ? sqlite3_errmsg(db) : "out of memory"; }
};

// The first column of every row of `sql`.
absl::StatusOr<std::vector<std::string>> Column(const Db& d, const std::string& file,
                                                const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(d.db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    return absl::InternalError(absl::StrCat(file, ": ", sql, ": ", d.Error()));
  }
  std::vector<std::string> out;
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out.emplace_back(t != nullptr ? reinterpret_cast<const char*>(t) : "");
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) return absl::InternalError(absl::StrCat(file, ": ", sql, ": ", d.Error()));
  return out;
}

absl::StatusOr<int64_t> Count(const Db& d, const std::string& file, const std::string& table) {
  absl::StatusOr<std::vector<std::string>> rows =
      Column(d, file, absl::StrCat("SELECT COUNT(*) FROM ", table));
  if (!rows.ok()) return rows.status();
  return rows->empty() ? 0 : std::stoll(rows->front());
}

absl::Status SyncPath(const std::string& path, int flags) {
  const int fd = open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return absl::InternalError(absl::StrCat(path, ": ", std::strerror(errno)));
  const int rc = fsync(fd);
  const int err = errno;
  close(fd);
  if (rc != 0) return absl::InternalError(absl::StrCat(path, ": fsync: ", std::strerror(err)));
  return absl::OkStatus();
}

void RemoveCopy(const std::string& tmp) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::remove((tmp + suffix).c_str());
  }
}

// The copy into `tmp`: backup, integrity check, counts.
absl::StatusOr<BackupSummary> Copy(const std::string& store, const std::string& tmp) {
  Db src, dst;
  if (sqlite3_open_v2(store.c_str(), &src.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    return absl::FailedPreconditionError(
        absl::StrCat("--store ", store, ": cannot open: ", src.Error()));
  }
  // trimd's commits are short; on a network filesystem trimd holds the file
  // (locking_mode=EXCLUSIVE) and the backup waits, then fails, naming it.
  sqlite3_busy_timeout(src.db, 5000);
  if (sqlite3_open_v2(tmp.c_str(), &dst.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    return absl::FailedPreconditionError(absl::StrCat(tmp, ": cannot create: ", dst.Error()));
  }
  sqlite3_backup* b = sqlite3_backup_init(dst.db, "main", src.db, "main");
  if (b == nullptr) return absl::InternalError(absl::StrCat(tmp, ": backup: ", dst.Error()));
  // Every page in one step: the whole copy is made in one read transaction
  // of the store, so it is one snapshot although trimd commits meanwhile (in
  // WAL mode a reader does not block the writer, nor the writer it).
  const int step = sqlite3_backup_step(b, -1);
  const int finish = sqlite3_backup_finish(b);
  if (step != SQLITE_DONE || finish != SQLITE_OK) {
    const std::string why = step == SQLITE_BUSY || step == SQLITE_LOCKED
                                ? "the store stayed locked for 5 s (trimd on a network "
                                  "filesystem holds it exclusively: docs/store.md)"
                                : dst.Error();
    return absl::UnavailableError(absl::StrCat("--store ", store, ": backup failed: ", why));
  }
  absl::StatusOr<std::vector<std::string>> check = Column(dst, tmp, "PRAGMA integrity_check");
  if (!check.ok()) return check.status();
  if (check->size() != 1 || check->front() != "ok") {
    return absl::DataLossError(
        absl::StrCat(tmp, ": integrity_check of the copy: ", absl::StrJoin(*check, "; ")));
  }
  absl::StatusOr<std::vector<std::string>> tables =
      Column(dst, tmp, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  if (!tables.ok()) return tables.status();
  const auto has = [&](const std::string& t) {
    for (const std::string& name : *tables) {
      if (name == t) return true;
    }
    return false;
  };
  if (!has("jobs") || !has("evaluations")) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--store ", store, ": not a rotortrim store (no jobs and evaluations tables)"));
  }
  BackupSummary s;
  for (auto [table, count] : {std::pair{"jobs", &s.jobs},
                              {"evaluations", &s.evaluations},
                              {"evaluation_attempts", &s.attempts}}) {
    if (!has(table)) continue;
    absl::StatusOr<int64_t> n = Count(dst, tmp, table);
    if (!n.ok()) return n.status();
    *count = *n;
  }
  if (sqlite3_close(dst.db) != SQLITE_OK) {
    return absl::InternalError(absl::StrCat(tmp, ": close: ", dst.Error()));
  }
  dst.db = nullptr;
  return s;
}

}  // namespace

absl::StatusOr<BackupSummary> BackupStore(const std::string& store, const std::string& out,
                                          bool force) {
  struct stat st_store, st_out;
  if (stat(store.c_str(), &st_store) != 0) {
    return absl::NotFoundError(absl::StrCat("--store ", store, ": ", std::strerror(errno)));
  }
  if (stat(out.c_str(), &st_out) == 0) {
    if (st_out.st_dev == st_store.st_dev && st_out.st_ino == st_store.st_ino) {
      return absl::InvalidArgumentError(
          absl::StrCat("OUT ", out, ": is the store itself; give another file"));
    }
    if (!force) {
      return absl::AlreadyExistsError(
          absl::StrCat("OUT ", out, ": exists; give --force to replace it"));
    }
  }
  const std::string tmp = out + ".tmp";
  RemoveCopy(tmp);  // left by a backup that was killed
  absl::StatusOr<BackupSummary> s = Copy(store, tmp);
  if (s.ok()) {
    if (absl::Status synced = SyncPath(tmp, O_RDONLY); !synced.ok()) s = synced;
  }
  if (s.ok() && std::rename(tmp.c_str(), out.c_str()) != 0) {
    s = absl::InternalError(
        absl::StrCat("OUT ", out, ": rename from ", tmp, ": ", std::strerror(errno)));
  }
  if (!s.ok()) {
    RemoveCopy(tmp);
    return s;
  }
  // The rename itself survives a crash once the directory is synced.
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  (void)SyncPath(parent.empty() ? std::filesystem::current_path().string() : parent.string(),
                 O_RDONLY | O_DIRECTORY);
  struct stat st_copy;
  if (stat(out.c_str(), &st_copy) == 0) s->bytes = st_copy.st_size;
  return s;
}

}  // namespace rotortrim::client
