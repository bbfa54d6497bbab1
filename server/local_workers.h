// Starts and stops `mpirun ... trim-worker` jobs on this machine for
// `trimd --local-workers K`. Each job is its own process group, stopped
// on shutdown by closing their streams (SIGTERM, SIGKILL as fallbacks).
// Their token and TLS settings are trimd's, given as flags: the
// ROTORTRIM_TOKEN_FILE and ROTORTRIM_TLS_CA of trimd's environment are not
// passed on.
//
// Supervision: a thread per job waits for it (waitpid) and its stderr goes
// through trimd (passed on to trimd's stderr line by line, the last lines
// kept). A job that exits before Stop() is reported to `on_exit` with its
// exit status and last stderr lines, and how many jobs are still running.
#pragma once

#include <sys/types.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"

namespace rotortrim::server {

// How a local worker job ended.
struct WorkerExit {
  std::string name;  // "local-K"
  pid_t pid = 0;
  std::string status;                   // "exited with status 1", "killed by signal 9 (Killed)"
  std::vector<std::string> last_lines;  // its last stderr lines (at most 5)
  // "local-1 (pid 123) exited with status 1; last stderr: A | B"
  std::string Describe() const;
};

struct LocalWorkerOptions {
  int count = 0;              // mpirun jobs
  int ranks = 1;              // -np of each job
  std::string coordinator;    // HOST:PORT the workers dial
  std::string worker_binary;  // path of trim-worker
  std::string mpirun = "mpirun";
  // `--external NAME=COMMAND` of each worker (docs/external_solvers.md).
  std::vector<std::string> external;
  std::string token_file;  // trimd's --token-file, passed on (empty: none)
  std::string tls_ca;      // --tls-ca of the workers when trimd serves TLS (empty: none)
  // Called on a supervisor thread when a job exits before Stop(), with the
  // number of jobs still running (0: every local worker is gone).
  std::function<void(const WorkerExit& exit, int running)> on_exit;
};

class LocalWorkers {
 public:
  ~LocalWorkers() { Stop(); }
  absl::Status Start(const LocalWorkerOptions& options);
  // Waits up to `grace_ms` for the jobs to exit on their own (they do once
  // their coordinator stream closes), then SIGTERM, then SIGKILL.
  void Stop(int grace_ms = 5000);
  // From now on exits are expected (trimd is shutting down; Stop follows):
  // they are not reported.
  void MarkStopping();
  std::vector<pid_t> pids() const;

 private:
  struct Job {
    std::string name;
    pid_t pid = 0;
    bool exited = false;
    bool stderr_closed = false;
    std::deque<std::string> last_lines;
  };
  // Shared with the stderr readers, which may outlive this object (a rank
  // that keeps the pipe open).
  struct State {
    std::mutex mu;
    std::condition_variable cv;  // a job exited, a stderr pipe closed
    std::vector<std::shared_ptr<Job>> jobs;
    bool stopping = false;
  };
  // Waits for the job (waitpid), then reports it unless stopping.
  void Supervise(std::shared_ptr<Job> job);
  // Copies the job's stderr pipe `fd` to trimd's stderr, keeping its last lines.
  static void ForwardStderr(std::shared_ptr<State> state, std::shared_ptr<Job> job, int fd);

  std::shared_ptr<State> state_ = std::make_shared<State>();
  std::function<void(const WorkerExit&, int)> on_exit_;
  std::vector<std::thread> supervisors_;
};

// Directory of the running executable (for finding sibling binaries).
std::string ExecutableDir();

}  // namespace rotortrim::server
