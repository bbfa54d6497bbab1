#include "server/local_workers.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"

extern char** environ;

namespace rotortrim::server {

std::string ExecutableDir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

absl::Status LocalWorkers::Start(const LocalWorkerOptions& o) {
  if (o.count < 0) return absl::InvalidArgumentError("--local-workers: must be >= 0");
  if (o.ranks < 1) return absl::InvalidArgumentError("--worker-ranks: must be >= 1");
  if (o.count > 0 && access(o.worker_binary.c_str(), X_OK) != 0) {
    return absl::NotFoundError(
        absl::StrCat("worker binary '", o.worker_binary, "' not found or not executable"));
  }
  // Environment for the children: allow root (CI, containers) explicitly.
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) {
    const std::string var = *e;
    if (var.rfind("ROTORTRIM_TOKEN_FILE=", 0) == 0 || var.rfind("ROTORTRIM_TLS_CA=", 0) == 0) {
      continue;
    }
    env_store.push_back(var);
  }
  env_store.emplace_back("OMPI_ALLOW_RUN_AS_ROOT=1");
  env_store.emplace_back("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1");
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);

  for (int k = 1; k <= o.count; ++k) {
    std::vector<std::string> args = {o.mpirun,
                                     "--oversubscribe",
                                     "--bind-to",
                                     "none",
                                     "--mca",
                                     "btl_vader_single_copy_mechanism",
                                     "none",
                                     "-np",
                                     absl::StrCat(o.ranks),
                                     o.worker_binary,
                                     "--coordinator",
                                     o.coordinator,
                                     "--name",
                                     absl::StrCat("local-", k),
                                     "--exit-on-disconnect"};
    for (const std::string& x : o.external) {
      args.push_back("--external");
      args.push_back(x);
    }
    if (!o.token_file.empty()) {
      args.push_back("--token-file");
      args.push_back(o.token_file);
    }
    if (!o.tls_ca.empty()) {
      args.push_back("--tls-ca");
      args.push_back(o.tls_ca);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
    posix_spawnattr_setpgroup(&attr, 0);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    pid_t pid;
    const int rc = posix_spawnp(&pid, o.mpirun.c_str(), nullptr, &attr, argv.data(), envp.data());
    posix_spawnattr_destroy(&attr);
    if (rc != 0) {
      Stop();
      return absl::UnavailableError(
          absl::StrCat("cannot start '", o.mpirun, "': ", std::strerror(rc)));
    }
    pids_.push_back(pid);
  }
  return absl::OkStatus();
}

namespace {
// Waits for `pid` until `deadline`; true if it exited.
bool WaitUntil(pid_t pid, std::chrono::steady_clock::time_point deadline) {
  while (true) {
    int status;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid || (r < 0 && errno != EINTR)) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    usleep(5'000);  // reaping children: there is no portable wait-with-timeout
  }
}
}  // namespace

void LocalWorkers::Stop(int grace_ms) {
  // Workers run with --exit-on-disconnect: once trimd's server has closed
  // their streams they finish MPI and exit; signals only for stragglers.
  using clock = std::chrono::steady_clock;
  const auto graceful = clock::now() + std::chrono::milliseconds(grace_ms);
  std::vector<pid_t> left;
  for (pid_t pid : pids_) {
    if (!WaitUntil(pid, graceful)) left.push_back(pid);
  }
  for (pid_t pid : left) kill(pid, SIGTERM);
  const auto hard = clock::now() + std::chrono::seconds(3);
  for (pid_t pid : left) {
    if (!WaitUntil(pid, hard)) {
      kill(-pid, SIGKILL);  // the whole process group: mpirun and its ranks
      kill(pid, SIGKILL);
      int status;
      waitpid(pid, &status, 0);
    }
  }
  pids_.clear();
}

}  // namespace rotortrim::server
