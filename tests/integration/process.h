// Test helper: runs a real child process (trimd, trimctl, mpirun) with its
// stdout captured, so service tests exercise the shipped binaries.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

extern char** environ;

namespace rotortrim::testing {

class Process {
 public:
  // Starts argv[0] with the given arguments; stdout goes to a pipe.
  explicit Process(const std::vector<std::string>& args, bool capture_stderr = false) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    std::vector<char*> argv;
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
    if (capture_stderr) posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    const int rc = posix_spawn(&pid_, argv[0], &fa, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    close(fds[1]);
    if (rc != 0) {
      close(fds[0]);
      throw std::runtime_error(std::string("cannot start ") + args[0] + ": " + std::strerror(rc));
    }
    out_ = fdopen(fds[0], "r");
  }
  ~Process() {
    if (pid_ > 0) {
      kill(-pid_, SIGKILL);
      Wait();
    }
    if (out_) std::fclose(out_);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // Reads stdout until a line starting with `prefix`; returns the rest of
  // that line (empty string and ok=false at end of output).
  std::string ReadUntil(const std::string& prefix, bool* ok = nullptr) {
    char buf[4096];
    while (std::fgets(buf, sizeof buf, out_)) {
      std::string line(buf);
      while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
      all_ += line + "\n";
      if (line.rfind(prefix, 0) == 0) {
        if (ok) *ok = true;
        return line.substr(prefix.size());
      }
    }
    if (ok) *ok = false;
    return "";
  }
  // Reads all remaining output.
  std::string ReadAll() {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, out_)) > 0) all_.append(buf, n);
    return all_;
  }
  void Signal(int sig) {
    if (pid_ > 0) kill(pid_, sig);
  }
  // Waits for exit; returns the exit code (128+signal if killed).
  int Wait() {
    if (pid_ <= 0) return status_;
    int st = 0;
    while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return status_;
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  std::string all_;
  int status_ = -1;
};

// The trimd the service tests start: ROTORTRIM_TEST_TRIMD if set (e.g. a
// ThreadSanitizer build's, scripts/tsan), else the one of this build.
inline std::string TrimdUnderTest(const char* built) {
  const char* other = std::getenv("ROTORTRIM_TEST_TRIMD");
  return other != nullptr && *other != '\0' ? std::string(other) : std::string(built);
}

struct RunResult {
  int exit_code;
  std::string output;
};

// Runs a command to completion, capturing stdout (and stderr if asked).
// A worker job as a user starts it: `worker` on `ranks` mpirun ranks, dialing
// trimd at `addr` as `name`, with `flags` after.
inline std::vector<std::string> MpirunWorker(const std::string& worker, const std::string& addr,
                                             const std::string& name, int ranks = 1,
                                             const std::vector<std::string>& flags = {}) {
  std::vector<std::string> args{"/usr/bin/mpirun",
                                "--oversubscribe",
                                "--bind-to",
                                "none",
                                "--mca",
                                "btl_vader_single_copy_mechanism",
                                "none",
                                "-np",
                                std::to_string(ranks),
                                worker,
                                "--coordinator",
                                addr,
                                "--name",
                                name};
  args.insert(args.end(), flags.begin(), flags.end());
  return args;
}

inline RunResult RunCommand(const std::vector<std::string>& args, bool capture_stderr = false) {
  Process p(args, capture_stderr);
  std::string out = p.ReadAll();
  return {p.Wait(), out};
}

}  // namespace rotortrim::testing
