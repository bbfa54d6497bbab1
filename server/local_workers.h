// Starts and stops `mpirun ... trim-worker` jobs on this machine for
// `trimd --local-workers K`. Each job is its own process group, stopped
// on shutdown by closing their streams (SIGTERM, SIGKILL as fallbacks).
// Their token and TLS settings are trimd's, given as flags: the
// ROTORTRIM_TOKEN_FILE and ROTORTRIM_TLS_CA of trimd's environment are not
// passed on.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace rotortrim::server {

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
};

class LocalWorkers {
 public:
  ~LocalWorkers() { Stop(); }
  absl::Status Start(const LocalWorkerOptions& options);
  // Waits up to `grace_ms` for the jobs to exit on their own (they do once
  // their coordinator stream closes), then SIGTERM, then SIGKILL.
  void Stop(int grace_ms = 5000);
  const std::vector<pid_t>& pids() const { return pids_; }

 private:
  std::vector<pid_t> pids_;
};

// Directory of the running executable (for finding sibling binaries).
std::string ExecutableDir();

}  // namespace rotortrim::server
