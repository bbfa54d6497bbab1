// trim-worker's program (worker/main.cc; trim-worker-test's too,
// worker/testing/trim_worker_test_main.cc). Rank 0 dials the coordinator and
// receives assignments; each is broadcast to every rank, every rank computes
// its share, partial loads are reduced, and rank 0 returns the result.
// SIGTERM or SIGINT on rank 0 drains the worker: it finishes its evaluation
// (or, with --drain-hand-back, gives it back to trimd at once), takes no new
// one and exits 0; a second signal stops it at once.
// External flow solvers (docs/external_solvers.md) run on rank 0 only, as
// commands that start their own (parallel) jobs.
#include "worker/worker_main.h"

#include <mpi.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "absl/strings/str_join.h"
#include "core/model_catalogue.h"
#include "proto/build_info.h"
#include "proto/channel_security.h"
#include "proto/convert/case_convert.h"
#include "worker/allocation_end.h"
#include "worker/coordinator_session.h"
#include "worker/evaluate.h"
#include "worker/external_solver.h"
#include "worker/mpi_channel.h"

namespace rotortrim::worker {
namespace {
// Ranks 1..K-1: one assignment as rank 0 broadcast it. Rank 0 serialized the
// bytes from a valid message, so every rank parses them.
void RunCommand(const ModelRegistry& models, const std::string& command,
                const rotortrim::aero::Partition& partition) {
  rotortrim::v1::Assignment assignment;
  if (assignment.ParseFromString(command)) (void)Evaluate(models, assignment, partition);
}
}  // namespace

int WorkerMain(int argc, char** argv, const ModelRegistry& models) {
  // Block termination signals in every thread; a dedicated thread on rank 0
  // turns them into a drain (the first) or a stop (the second), then an
  // orderly stop broadcast to all ranks.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  signal(SIGPIPE, SIG_IGN);

  // SERIALIZED lets rank 0 run an assignment on whichever of its two session
  // threads read it (worker/coordinator_session.h); with FUNNELED only the
  // main thread runs them (one hand-off more per assignment).
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_FUNNELED) {
    std::cerr << "trim-worker: MPI library provides thread level " << provided
              << ", MPI_THREAD_FUNNELED needed\n";
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  rotortrim::worker::MpiChannel mpi;

  CLI::App app{"trim-worker: rotortrim solver worker (run under mpirun); models: " +
               absl::StrJoin(models.Names(), ", ")};
  app.set_version_flag("--version", std::string("trim-worker ") + rotortrim::BuildId());
  // Every flag may come from a TOML file; flags on the command line win.
  app.set_config("--config", "", "read flags from FILE (TOML: coordinator = \"head:50051\")");
  app.allow_config_extras(false);  // an unknown key in the file is an error
  std::string coordinator, name;
  app.add_option("--coordinator", coordinator, "trimd address HOST:PORT")->required();
  app.add_option("--name", name, "worker name shown by trimctl workers");
  bool exit_on_disconnect = false;
  app.add_flag("--exit-on-disconnect", exit_on_disconnect,
               "exit when the coordinator stream ends (default: reconnect with backoff)");
  std::vector<std::string> external_flags;
  app.add_option("--external", external_flags,
                 "register an external flow solver NAME=COMMAND (repeatable; "
                 "docs/external_solvers.md)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  rotortrim::worker::ExternalOptions external;
  {
    const char* tmp = std::getenv("TMPDIR");
    external.work_root =
        std::string(tmp && *tmp ? tmp : "/tmp") + "/trim-worker." + std::to_string(getpid());
  }
  app.add_option("--external-dir", external.work_root,
                 "directory for the external solvers' evaluation directories")
      ->capture_default_str();
  app.add_flag("--keep-external-dirs", external.keep_directories,
               "keep each external evaluation's directory after a success too");
  std::string idle_exit_text;
  app.add_option("--idle-exit", idle_exit_text,
                 "exit (status 0) after SECONDS without an assignment, e.g. to release an "
                 "allocation that has no work (default: never)")
      ->type_name("SECONDS");
  bool drain_hand_back = false;
  app.add_flag("--drain-hand-back", drain_hand_back,
               "on SIGTERM/SIGINT, cancel the running evaluation and hand it back to trimd at "
               "once (default: finish it and deliver its result, then exit)");
  rotortrim::ChannelSecurityFlags security_flags;
  rotortrim::AddChannelSecurityFlags(app, &security_flags);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (mpi.rank() == 0) app.exit(e);
    MPI_Finalize();
    return e.get_exit_code() == 0 ? 0 : 2;
  }
  // 30 days, as the longest deadline (convert::DeadlineSeconds's bound).
  constexpr double kMaxIdleExitSeconds = 30 * 86400.0;
  double idle_exit_s = 0;
  if (app.count("--idle-exit") > 0) {
    char* end = nullptr;
    idle_exit_s = std::strtod(idle_exit_text.c_str(), &end);
    const bool number = end != idle_exit_text.c_str() && *end == '\0';
    if (!number || !(idle_exit_s > 0 && idle_exit_s <= kMaxIdleExitSeconds)) {
      if (mpi.rank() == 0) {
        std::cerr << "trim-worker: --idle-exit: " << idle_exit_text << ": must be in (0, "
                  << static_cast<int64_t>(kMaxIdleExitSeconds) << "] s\n";
      }
      MPI_Finalize();
      return 2;
    }
  }
  for (const std::string& flag : external_flags) {
    absl::StatusOr<rotortrim::worker::ExternalSolver> solver =
        rotortrim::worker::ParseExternalFlag(flag);
    if (!solver.ok()) {
      if (mpi.rank() == 0) std::cerr << "trim-worker: " << solver.status().message() << "\n";
      MPI_Finalize();
      return 2;
    }
    for (const auto& other : external.solvers) {
      if (other.name == solver->name) {
        if (mpi.rank() == 0) {
          std::cerr << "trim-worker: --external: solver '" << solver->name << "' given twice\n";
        }
        MPI_Finalize();
        return 2;
      }
    }
    external.solvers.push_back(*solver);
  }
  absl::StatusOr<rotortrim::ChannelSecurity> security =
      rotortrim::LoadChannelSecurity(security_flags);
  if (!security.ok()) {
    if (mpi.rank() == 0) std::cerr << "trim-worker: " << security.status().message() << "\n";
    MPI_Finalize();
    return 2;
  }
  if (name.empty()) {
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    name = std::string(host) + ":" + std::to_string(getpid());
  }

  const rotortrim::aero::Partition partition = mpi.MakePartition();
  if (mpi.rank() == 0) {
    rotortrim::worker::SessionOptions o;
    o.coordinator = coordinator;
    o.name = name;
    o.models = models.Names();
    for (const std::string& model : o.models) {
      o.model_revisions[model] = (*models.Find(model))->revision();
    }
    for (const auto& solver : external.solvers) {
      o.models.push_back(rotortrim::convert::ExternalModelName(solver.name));
    }
    o.ranks = mpi.size();
    o.build_id = rotortrim::BuildId();
    o.token = security->token;
    o.credentials = security->credentials;
    o.exit_on_disconnect = exit_on_disconnect;
    o.run_on_any_thread = mpi.size() == 1 || provided >= MPI_THREAD_SERIALIZED;
    o.idle_exit = std::chrono::milliseconds(static_cast<int64_t>(idle_exit_s * 1000));
    if (const char* job = std::getenv("SLURM_JOB_ID"); job != nullptr && *job != '\0') {
      // trimd sends nothing expected to outlast the allocation.
      absl::StatusOr<std::optional<int64_t>> end = rotortrim::worker::SlurmAllocationEndUs(job);
      if (!end.ok()) {
        std::cerr << "trim-worker " << name << ": allocation end unknown ("
                  << end.status().message() << "): trimd may send evaluations that outlast it\n";
      } else if (end->has_value()) {
        o.allocation_end_unix_us = **end;
      }
    }
    rotortrim::worker::CoordinatorSession session(o);
    std::atomic<bool> served{false};
    std::thread signal_thread([&] {
      for (int received = 0;; ++received) {
        int sig = 0;
        sigwait(&sigs, &sig);
        if (served) return;  // woken by the pthread_kill below
        if (received == 0) {
          std::cerr << "trim-worker " << name << ": " << strsignal(sig) << ": "
                    << (drain_hand_back ? "handing back its evaluation"
                                        : "finishing its evaluation (if any)")
                    << ", taking no new one, then exiting; signal again to stop at once\n";
          session.Drain(drain_hand_back);
        } else {
          std::cerr << "trim-worker " << name << ": " << strsignal(sig) << " again: stopping\n";
          session.Stop();
          return;
        }
      }
    });
    // Each assignment: broadcast to the other ranks (which parse these bytes,
    // serialized from a valid message) and computed by all.
    const grpc::Status refused = session.Serve([&](const rotortrim::v1::Assignment& a) {
      if (rotortrim::core::ModelFromName(a.layer().model()) == rotortrim::core::Model::kExternal) {
        // The command is the parallel job; the other ranks stay idle.
        return rotortrim::worker::EvaluateExternal(a, external,
                                                   [&] { return session.IsCancelled(a); });
      }
      if (mpi.size() > 1) mpi.Broadcast(a.SerializeAsString());
      return Evaluate(models, a, partition, [&] { return session.IsCancelled(a); });
    });
    mpi.Broadcast(std::nullopt);  // the other ranks stop
    // The signal thread may still be in sigwait if the stop came otherwise.
    served = true;
    pthread_kill(signal_thread.native_handle(), SIGTERM);
    signal_thread.join();
    if (!refused.ok()) {
      std::cerr << "trim-worker " << name << ": " << o.coordinator
                << " refused it: " << refused.error_message() << "\n";
      MPI_Finalize();
      return 2;
    }
  } else {
    while (true) {
      const std::optional<std::string> command = mpi.Broadcast(std::nullopt);
      if (!command) break;
      RunCommand(models, *command, partition);
    }
  }
  MPI_Finalize();
  return 0;
}

}  // namespace rotortrim::worker
