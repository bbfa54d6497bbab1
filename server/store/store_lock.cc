#include "server/store/store_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/statfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"

namespace rotortrim::store {
namespace {
// A byte no SQLite lock uses (those are at 1 GiB), in every file size.
constexpr off_t kIdentityLockByte = off_t{1} << 62;
}  // namespace

absl::StatusOr<StoreLock> StoreLock::Acquire(const std::string& store_path) {
  const std::string path = store_path + ".lock";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": cannot create the store's lock file: ", std::strerror(errno)));
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err == EWOULDBLOCK) {
      char buf[256] = {};
      const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
      close(fd);
      std::string holder(n > 0 ? std::string(buf, n) : std::string("unknown"));
      holder = std::string(absl::StripTrailingAsciiWhitespace(holder));
      return absl::FailedPreconditionError(
          absl::StrCat(store_path, ": store in use by another trimd (", holder,
                       "); stop that one first, or give this trimd another --store"));
    }
    close(fd);
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": cannot lock (", std::strerror(err),
                     "): the store's filesystem has no file locks; put the store on a "
                     "local disk or a filesystem mounted with locking"));
  }
  // The lock above is on the path; a symbolic or hard link names the same
  // database by another path. An open-file-description lock on a byte of the
  // database file itself (far beyond the bytes SQLite locks) is on its
  // identity (device and inode), whatever name opened it.
  const int db_fd = open(store_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (db_fd < 0) {
    const int err = errno;
    close(fd);
    return absl::FailedPreconditionError(
        absl::StrCat(store_path, ": cannot open the store: ", std::strerror(err)));
  }
  struct flock identity {};
  identity.l_type = F_WRLCK;
  identity.l_whence = SEEK_SET;
  identity.l_start = kIdentityLockByte;
  identity.l_len = 1;
  if (fcntl(db_fd, F_OFD_SETLK, &identity) != 0) {
    const int err = errno;
    close(db_fd);
    close(fd);
    if (err == EAGAIN || err == EACCES) {
      return absl::FailedPreconditionError(absl::StrCat(
          store_path,
          ": store in use by another trimd under another name (a symbolic or hard link to the "
          "same file); stop that one first, or give this trimd another --store"));
    }
    return absl::FailedPreconditionError(
        absl::StrCat(store_path, ": cannot lock (", std::strerror(err),
                     "): the store's filesystem has no file locks; put the store on a "
                     "local disk or a filesystem mounted with locking"));
  }
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  char when[32] = {};
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &tm);
  const std::string holder = absl::StrCat("pid ", getpid(), " on ", host, ", since ", when, "\n");
  if (ftruncate(fd, 0) != 0 || pwrite(fd, holder.data(), holder.size(), 0) < 0) {
    // The lock holds without the note; only a refused trimd's message is poorer.
  }
  return StoreLock(fd, db_fd);
}

StoreLock& StoreLock::operator=(StoreLock&& other) noexcept {
  if (this != &other) {
    Release();
    fd_ = std::exchange(other.fd_, -1);
    db_fd_ = std::exchange(other.db_fd_, -1);
  }
  return *this;
}

void StoreLock::Release() {
  if (db_fd_ >= 0) close(db_fd_);
  if (fd_ >= 0) close(fd_);
  fd_ = db_fd_ = -1;
}

StoreLock::~StoreLock() { Release(); }  // releases the locks

std::string NetworkFilesystemName(long magic) {
  switch (static_cast<unsigned long>(magic) & 0xffffffffUL) {
    case 0x6969UL:
      return "nfs";
    case 0xff534d42UL:
      return "cifs";
    case 0xfe534d42UL:
      return "smb2";
    case 0x517bUL:
      return "smb";
    case 0x0bd00bd0UL:
      return "lustre";
    case 0x47504653UL:
      return "gpfs";
    case 0x19830326UL:
      return "beegfs";
    case 0x00c36400UL:
      return "cephfs";
    case 0x65735546UL:
      return "fuse";
    case 0x013111a8UL:
      return "ibrix";
    case 0xaad7aaeaUL:
      return "panfs";
    default:
      return "";
  }
}

std::string NetworkFilesystemOf(const std::string& path) {
  std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  struct statfs st {};
  if (statfs(dir.c_str(), &st) != 0) return "";
  return NetworkFilesystemName(static_cast<long>(st.f_type));
}

}  // namespace rotortrim::store
