#include "client/local_server.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "proto/convert/wire.h"

extern char** environ;

namespace rotortrim::client {
namespace {

std::mutex g_running_mu;
LocalServer* g_running = nullptr;        // the server to stop on an interrupt
std::atomic<bool> g_interrupted{false};  // the signal thread is ending the process

}  // namespace

void HandleInterrupts() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    g_interrupted = true;
    {
      std::lock_guard<std::mutex> lock(g_running_mu);
      if (g_running != nullptr) g_running->Stop();
    }
    _exit(128 + sig);
  }).detach();
}

int ExitCode(int rc) {
  // An interrupt is being handled: its thread stops the local trimd and
  // exits with 128 + the signal; the command's own failure (trimd going
  // away under it) must not end the process first.
  while (g_interrupted) pause();
  return rc;
}

std::string SelfDir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

LocalServerOptions LocalOptions(const std::string& trimd, const std::string& store, int workers,
                                int ranks, bool quiet, const std::vector<std::string>& external) {
  LocalServerOptions lo;
  lo.external = external;
  lo.trimd = trimd.empty() ? SelfDir() + "/trimd" : trimd;
  lo.store = store;
  lo.workers = workers;
  lo.ranks = ranks;
  if (quiet) lo.log = store + ".trimd.log";
  return lo;
}

std::string CheckExternalFlag(const std::string& value) {
  const auto split = convert::SplitExternalFlag(value);
  return split.ok() ? "" : std::string(split.status().message());
}

absl::StatusOr<std::string> LocalServer::Start(const LocalServerOptions& o) {
  if (access(o.trimd.c_str(), X_OK) != 0) {
    return absl::NotFoundError(absl::StrCat("trimd not found at ", o.trimd));
  }
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return absl::InternalError(std::strerror(errno));
  std::vector<std::string> args = {o.trimd,
                                   "--listen",
                                   "127.0.0.1:0",
                                   "--store",
                                   o.store,
                                   "--local-workers",
                                   absl::StrCat(o.workers),
                                   "--worker-ranks",
                                   absl::StrCat(o.ranks)};
  // trimctl prints the job's progress itself: on the terminal trimd's log
  // shows only warnings and errors; a log file gets every event.
  args.push_back("--log-level");
  args.push_back(o.log.empty() ? "warn" : "info");
  for (const std::string& x : o.external) {
    args.push_back("--worker-external");
    args.push_back(x);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, pipe_fd[1], STDOUT_FILENO);
  if (!o.log.empty()) {
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, o.log.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
  }
  posix_spawn_file_actions_addclose(&fa, pipe_fd[0]);
  posix_spawn_file_actions_addclose(&fa, pipe_fd[1]);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // trimd gets the default signal handling whatever trimctl blocks.
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  // Own process group: a Ctrl-C at the terminal reaches trimctl, which then
  // stops trimd in order (trimd stops its workers).
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  const int rc = posix_spawn(&pid_, o.trimd.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close(pipe_fd[1]);
  if (rc != 0) {
    close(pipe_fd[0]);
    pid_ = -1;
    return absl::UnavailableError(absl::StrCat("cannot start trimd: ", std::strerror(rc)));
  }
  {
    std::lock_guard<std::mutex> lock(g_running_mu);
    g_running = this;
  }
  // Readiness: trimd prints "trimd listening on HOST:PORT" once it serves.
  // Workers that fail at once may be reported before that line.
  FILE* f = fdopen(pipe_fd[0], "r");
  char line[512];
  std::string address, early_error;
  while (std::fgets(line, sizeof line, f)) {
    absl::string_view l = absl::StripTrailingAsciiWhitespace(line);
    if (absl::ConsumePrefix(&l, "trimd listening on ")) {
      address = std::string(l);
      break;
    }
    if (absl::StartsWith(l, "trimd workers failed") ||
        absl::StartsWith(l, "trimd workers exited")) {
      early_error = std::string(l);
    }
  }
  // Then wait until every local worker has connected, so that the first
  // batch already spreads over all of them.
  bool workers_ready = false;
  std::string workers_error = early_error.empty() ? "trimd stopped" : early_error;
  while (!address.empty() && early_error.empty() && std::fgets(line, sizeof line, f)) {
    if (absl::StartsWith(line, "trimd workers ready")) {
      workers_ready = true;
      break;
    }
    if (absl::StartsWith(line, "trimd workers failed") ||
        absl::StartsWith(line, "trimd workers exited")) {
      workers_error = std::string(absl::StripTrailingAsciiWhitespace(line));
      break;
    }
  }
  if (workers_ready) {
    {
      std::lock_guard<std::mutex> lock(monitor_->mu);
      monitor_->pid = pid_;
    }
    // Detached: the workers (trimd's children) share the pipe and may hold
    // it a little after trimd is stopped.
    std::thread([monitor = monitor_, f] { ReadStdout(monitor, f); }).detach();
  } else {
    std::fclose(f);
  }
  if (!address.empty() && !workers_ready) {
    Stop();
    return absl::UnavailableError(absl::StrCat("local workers not ready: ", workers_error));
  }
  if (address.empty()) {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return absl::UnavailableError(
        absl::StrCat("trimd exited before it and its workers were ready (status ",
                     WIFEXITED(status) ? WEXITSTATUS(status) : -1, ")"));
  }
  return address;
}

void LocalServer::ReadStdout(std::shared_ptr<Monitor> monitor, FILE* f) {
  char line[4096];
  while (std::fgets(line, sizeof line, f)) {
    absl::string_view l = absl::StripTrailingAsciiWhitespace(line);
    if (!absl::ConsumePrefix(&l, "trimd workers exited: ")) continue;
    // Under the lock: Stop (which clears the callback) waits for it.
    std::lock_guard<std::mutex> lock(monitor->mu);
    if (monitor->exited) continue;
    monitor->exited = true;
    monitor->why = std::string(l);
    if (monitor->on_exit) {
      monitor->on_exit(monitor->why);
    } else if (monitor->pid > 0) {
      std::fprintf(stderr, "trimctl: every local worker exited (%s); stopping trimd\n",
                   monitor->why.c_str());
      kill(monitor->pid, SIGTERM);
    }
  }
  std::fclose(f);
}

void LocalServer::OnWorkersExited(std::function<void(const std::string&)> f) {
  std::lock_guard<std::mutex> lock(monitor_->mu);
  monitor_->on_exit = f;
  if (monitor_->exited) f(monitor_->why);
}

void LocalServer::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  {
    std::lock_guard<std::mutex> m(monitor_->mu);
    monitor_->pid = -1;  // about to be reaped: no more signals to it
    monitor_->on_exit = nullptr;
  }
  {
    // Not while the interrupt thread holds it to call this very Stop.
    std::unique_lock<std::mutex> running(g_running_mu, std::try_to_lock);
    if (running.owns_lock() && g_running == this) g_running = nullptr;
  }
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  int status;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
}

}  // namespace rotortrim::client
