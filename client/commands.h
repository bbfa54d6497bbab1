// trimctl subcommands. Each returns the process exit code:
// 0 converged / ok, 1 not converged or failed, 2 bad input, 3 server unreachable.
#pragma once

#include <string>
#include <vector>

namespace rotortrim::client {

enum ExitCode { kOk = 0, kNotConverged = 1, kBadInput = 2, kUnreachable = 3 };

struct GlobalOptions {
  std::string server = "localhost:50051";
};

int CmdSubmit(const GlobalOptions& g, const std::string& case_path, bool watch, bool no_reuse);
// `trimctl evals invalidate`: every given filter must hold; at least one.
struct InvalidateQuery {
  std::string job_id, model, build_id;
  std::string worker;             // the name a worker gave itself
  std::string worker_credential;  // the credential it connected with
};
int CmdInvalidate(const GlobalOptions& g, const InvalidateQuery& q);
int CmdWatch(const GlobalOptions& g, const std::string& job_id, const std::string& format);
int CmdShow(const GlobalOptions& g, const std::string& job_id, const std::string& format);
// `trimctl jobs`: every job matching the filters (empty: any).
struct JobsQuery {
  std::string status;        // queued | running | converged | failed | cancelled
  std::string case_name;     // the case's name
  std::string since, until;  // ISO 8601: created at or after / before
  std::string format = "table";
};
int CmdJobs(const GlobalOptions& g, const JobsQuery& q);
// `trimctl evals`: the evaluations matching every filter (empty / 0: any).
struct EvalsQuery {
  std::string job_id, status, model, case_name, worker;
  std::string worker_credential;   // computed by a worker of this credential
  int layer = 0;                   // 1-based
  std::string since, until;        // ISO 8601: finished at or after / before
  std::vector<std::string> where;  // ranges (client/query_filters.h)
  std::string sweep_state;         // a `trimctl sweep` state file: only its jobs
  std::string sort;                // FIELD or -FIELD
  std::string format = "table";
  int limit = 0;
};
int CmdEvals(const GlobalOptions& g, const EvalsQuery& q);
int CmdCancel(const GlobalOptions& g, const std::string& job_id);
// The blade load histories of one unsteady evaluation (csv | json).
int CmdHistory(const GlobalOptions& g, const std::string& evaluation_id, const std::string& format);
int CmdWorkers(const GlobalOptions& g, const std::string& format);
// `trimctl store backup`: a consistent copy of the store file `store`
// (docs/store.md, "Backups"); reads the file, not through trimd.
int CmdStoreBackup(const std::string& store, const std::string& out, bool force);

struct SolveOptions {
  std::string case_path;
  int workers = 2;
  int ranks = 1;
  std::string store = "rotortrim.sqlite";
  std::string format = "table";
  std::string trimd;  // empty: beside trimctl
  bool quiet = false;
  bool no_reuse = false;
  std::vector<std::string> external;  // NAME=COMMAND external solvers of the local workers
};
int CmdSolve(const SolveOptions& o);

// `trimctl sweep` (docs/sweeps.md).
struct SweepCommand {
  std::string case_path;
  std::vector<std::string> vary;  // KEY=V1,V2,... | KEY=START:STOP:STEP
  std::vector<std::string> set;   // KEY=VALUE, every point
  bool zip = false;
  bool continuation = true;
  std::string predictor = "secant";
  bool warm_layers = true;  // continuation also warms the layers after the first
  std::string state;        // state file; empty: none (nothing to resume from)
  bool report = false;      // print the state's results, run nothing
  bool retry = false;       // run the state's unconverged points again
  // The first option given that fixes what the sweep is (--set, --zip, ...):
  // not allowed when the sweep comes from the state file alone.
  std::string spec_option;
  int parallel = 4;  // chains followed at once
  std::string format = "table";
  bool quiet = false;
  bool verbose = false;  // every point's Newton iterations too
  bool no_reuse = false;
  // --local: a private trimd with local MPI workers, as `solve --local`.
  bool local = false;
  int workers = 2;
  int ranks = 1;
  std::string store = "rotortrim.sqlite";
  std::string trimd;
  std::vector<std::string> external;  // --local: NAME=COMMAND external solvers
};
int CmdSweep(const GlobalOptions& g, const SweepCommand& o);

// `trimctl plot convergence JOB -o FILE` | `trimctl plot sweep STATE -o FILE`
// | `trimctl plot azimuth|disk EVAL -o FILE` | `trimctl plot series SPEC -o
// FILE`: an image drawn by gnuplot, PNG or SVG by FILE's
// extension (README, "Plots"). Exit code 1 when gnuplot is missing or fails.
struct PlotCommand {
  std::string kind;    // "convergence" | "sweep" | "azimuth" | "disk" | "series"
  std::string source;  // the job id | the sweep's state file | the evaluation id | the JSON spec
  std::string output;  // FILE.png | FILE.svg
  std::string x_key;   // sweep: the swept key along x; empty: the default
};
int CmdPlot(const GlobalOptions& g, const PlotCommand& o);

}  // namespace rotortrim::client
