// trimctl: command-line client of trimd. Argument parsing only; the
// subcommands live in commands.cc.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <cstdlib>

#include "client/commands.h"
#include "client/export_command.h"
#include "client/local_server.h"
#include "client/trimd_client.h"
#include "proto/build_info.h"
#include "proto/channel_security.h"

namespace {

// "trimctl: unknown subcommand 'X' (known: submit, watch, ...)".
std::string UnknownSubcommand(const CLI::App& app, const std::string& name) {
  std::string known;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    known += (known.empty() ? "" : ", ") + sub->get_name();
  }
  std::string path;  // "trimctl", "trimctl plot"
  for (const CLI::App* a = &app; a != nullptr; a = a->get_parent()) {
    path = a->get_parent() == nullptr ? "trimctl" + path : " " + a->get_name() + path;
  }
  return "trimctl: unknown subcommand '" + name + "' (known: " + known + "; " + path +
         " --help describes them)\n";
}

int Main(int argc, char** argv) {
  using namespace rotortrim::client;
  signal(SIGPIPE, SIG_IGN);
  HandleInterrupts();
  CLI::App app{"trimctl: submit, watch and query rotor trim jobs"};
  app.require_subcommand(1);
  // Global options (--server, --token-file, --tls-ca) are accepted after the
  // subcommand too: `trimctl jobs --server HOST:PORT`. Subcommands inherit
  // this setting, so it is set before they are added.
  app.fallthrough();
  app.set_version_flag("--version", std::string("trimctl ") + rotortrim::BuildId());
  GlobalOptions g;
  if (const char* env = std::getenv("TRIMCTL_SERVER"); env && *env) g.server = env;
  app.add_option("--server", g.server, "trimd address (env TRIMCTL_SERVER)")->capture_default_str();
  rotortrim::ChannelSecurityFlags security_flags;
  rotortrim::AddChannelSecurityFlags(app, &security_flags);

  std::string case_path, job_id, format = "table", status, model;
  bool watch = false;
  int limit = 0;

  auto* submit = app.add_subcommand("submit", "submit a case file; prints the job id");
  submit->add_option("CASE", case_path, "case file (YAML)")->required();
  submit->add_flag("--watch,-w", watch, "follow the job after submitting");
  bool no_reuse = false;
  submit->add_flag("--no-reuse", no_reuse, "compute every evaluation, even if already stored");

  auto* watch_cmd = app.add_subcommand("watch", "follow a job until it ends");
  watch_cmd->add_option("ID", job_id, "job id")->required();
  std::string watch_format = "text";
  watch_cmd
      ->add_option("--format", watch_format,
                   "text (lines and a progress bar on stderr) | json (one object per event on "
                   "stdout)")
      ->capture_default_str();

  auto* show = app.add_subcommand("show", "print a job's result");
  show->add_option("ID", job_id, "job id")->required();
  show->add_option("--format", format, "table | json")->capture_default_str();

  auto* jobs = app.add_subcommand("jobs", "list jobs");
  jobs->add_option("--format", format, "table | json")->capture_default_str();
  rotortrim::client::JobsQuery jq;
  jobs->add_option("--status", jq.status, "only queued | running | converged | failed | cancelled");
  jobs->add_option("--case", jq.case_name,
                   "only jobs of this case (its name; the points of a sweep of it too)");
  jobs->add_option("--since", jq.since,
                   "only jobs created at or after (ISO 8601, e.g. 2026-12-24T09:00:00Z)");
  jobs->add_option("--until", jq.until, "only jobs created before (ISO 8601)");

  auto* evals = app.add_subcommand("evals", "query recorded evaluations");
  evals->add_option("--job", job_id, "only this job");
  evals->add_option("--status", status, "queued | running | done | failed | cancelled");
  evals->add_option("--model", model, "only this model");
  rotortrim::client::EvalsQuery eq;
  evals->add_option(
      "--case", eq.case_name,
      "only evaluations of jobs of this case (its name; the points of a sweep of it too)");
  evals->add_option("--layer", eq.layer, "only this layer (numbered from 1)");
  evals->add_option("--worker", eq.worker, "only those the worker of this name computed");
  evals->add_option("--worker-credential", eq.worker_credential,
                    "only those a worker of this credential computed (trimctl workers: "
                    "credential)");
  evals->add_option("--since", eq.since, "only those finished at or after (ISO 8601)");
  evals->add_option("--until", eq.until, "only those finished before (ISO 8601)");
  evals->add_option("--where", eq.where,
                    "a range, repeatable: FIELD=V, FIELD=LO..HI, FIELD<V, FIELD<=V, FIELD>V, "
                    "FIELD>=V; FIELD a flight condition (advance_ratio, speed_m_s, "
                    "density_kg_m3, speed_of_sound_m_s), a load (CFY), a rotor's result "
                    "(main.CT) or a control (main.theta0, deg)");
  evals->add_option("--sweep", eq.sweep_state,
                    "only evaluations of the jobs a `trimctl sweep` state file records (every "
                    "point, every layer)");
  evals->add_option("--sort", eq.sort,
                    "order by FIELD (a --where field, dispatched, finished); "
                    "-FIELD: descending");
  evals->add_option("--limit", limit, "at most N rows (0: all)");
  evals->add_option("--format", format, "table | csv | json")->capture_default_str();
  rotortrim::client::InvalidateQuery iq;
  auto* invalidate = evals->add_subcommand(
      "invalidate",
      "mark stored evaluations as not reusable (admin); every given filter must hold");
  invalidate->add_option("--job", iq.job_id, "evaluations of this job");
  invalidate->add_option("--model", iq.model, "evaluations of this model");
  invalidate->add_option("--build", iq.build_id, "evaluations computed by this worker build");
  invalidate->add_option("--worker", iq.worker,
                         "evaluations computed by the worker of this name (a name a worker "
                         "gives itself)");
  invalidate->add_option("--worker-credential", iq.worker_credential,
                         "evaluations computed by workers of this credential: undoes a bad "
                         "worker (trimctl workers: credential)");

  std::string evaluation_id, history_format = "csv";
  auto* history = app.add_subcommand(
      "history", "print an unsteady evaluation's blade load histories over its last revolution");
  history->add_option("EVAL", evaluation_id, "evaluation id (trimctl evals)")->required();
  history->add_option("--format", history_format, "csv | json")->capture_default_str();

  auto* cancel = app.add_subcommand("cancel", "cancel a job");
  cancel->add_option("ID", job_id, "job id")->required();

  auto* workers = app.add_subcommand("workers", "list connected workers");
  workers->add_option("--format", format, "table | json")->capture_default_str();

  std::string store_file, backup_out;
  bool force = false;
  auto* store_cmd = app.add_subcommand("store", "operate on a store file directly");
  store_cmd->require_subcommand(1);
  auto* backup = store_cmd->add_subcommand(
      "backup", "consistent copy of a store, also while trimd writes it (docs/store.md)");
  backup->add_option("--store", store_file, "the store file (trimd --store)")->required();
  backup->add_option("OUT", backup_out, "the copy (written to OUT.tmp, then renamed)")->required();
  backup->add_flag("--force", force, "replace OUT if it exists");

  SolveOptions so;
  bool local = false;
  auto* solve = app.add_subcommand("solve", "trim a case end to end on a private local trimd");
  solve->add_option("CASE", so.case_path, "case file (YAML)")->required();
  solve->add_flag("--local", local, "start trimd and MPI workers on this machine (required)")
      ->required();
  solve->add_option("--workers", so.workers, "local mpirun worker jobs")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  solve->add_option("--ranks", so.ranks, "MPI ranks per worker")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  solve->add_option("--store", so.store, "SQLite store file")->capture_default_str();
  solve->add_option("--format", so.format, "table | json")->capture_default_str();
  solve->add_option("--trimd", so.trimd, "trimd binary (default: beside trimctl)");
  solve->add_flag("--quiet,-q", so.quiet,
                  "no progress on stderr (--local: trimd's lines go to STORE.trimd.log)");
  solve->add_flag("--no-reuse", so.no_reuse, "compute every evaluation, even if already stored");
  solve
      ->add_option("--external", so.external,
                   "give the local workers an external solver NAME=COMMAND (repeatable; "
                   "docs/external_solvers.md)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::Validator(CheckExternalFlag, "NAME=COMMAND"));

  PlotCommand plot;
  auto* plot_cmd = app.add_subcommand(
      "plot",
      "draw a job's convergence, a sweep's results or an evaluation's loads as PNG or SVG "
      "(with gnuplot)");
  plot_cmd->require_subcommand(1);
  auto* plot_convergence = plot_cmd->add_subcommand(
      "convergence",
      "each target's |residual|/tolerance and the controls along a job's iterations");
  plot_convergence->add_option("JOB", plot.source, "job id")->required();
  auto* plot_sweep =
      plot_cmd->add_subcommand("sweep", "a sweep's trimmed controls and loads against a swept key");
  plot_sweep->add_option("STATE", plot.source, "the sweep's state file (trimctl sweep --state)")
      ->required();
  plot_sweep->add_option("--x", plot.x_key,
                         "the swept key along x (default: the last --vary key; --zip: the first)");
  auto* plot_azimuth = plot_cmd->add_subcommand(
      "azimuth", "an unsteady evaluation's blade loads against azimuth (histories: true)");
  plot_azimuth->add_option("EVAL", plot.source, "evaluation id (trimctl evals)")->required();
  auto* plot_disk = plot_cmd->add_subcommand(
      "disk", "an actuator evaluation's sectional loads as disk maps (sectional_loads: true)");
  plot_disk->add_option("EVAL", plot.source, "evaluation id (trimctl evals)")->required();
  auto* plot_series = plot_cmd->add_subcommand(
      "series", "line and point series given in a JSON file (README, \"Plots\")");
  plot_series->add_option("SPEC", plot.source, "the JSON file")->required();
  for (CLI::App* kind : {plot_convergence, plot_sweep, plot_azimuth, plot_disk, plot_series}) {
    kind->add_option("-o,--output", plot.output, "the image: FILE.png or FILE.svg")->required();
  }

  std::string export_eval, export_output;
  auto* export_cmd = app.add_subcommand("export", "write an evaluation's results for other tools");
  export_cmd->require_subcommand(1);
  auto* export_vtk = export_cmd->add_subcommand(
      "vtk",
      "an evaluation's sectional loads (sectional_loads: true) or free wake "
      "(wake_geometry: true) for ParaView");
  export_vtk->add_option("EVAL", export_eval, "evaluation id (trimctl evals)")->required();
  export_vtk->add_option("-o,--output", export_output, "FILE.vtu (XML) or FILE.vtk (legacy)")
      ->required();

  SweepCommand sw;
  bool no_continuation = false;
  auto* sweep = app.add_subcommand(
      "sweep", "trim a case over a grid of values; restartable with --state (docs/sweeps.md)");
  sweep->add_option("CASE", sw.case_path,
                    "case file (YAML); omit it and --vary to carry on "
                    "with the sweep of --state");
  // One value per occurrence, so that `--vary K=V CASE` leaves CASE alone.
  sweep->add_option("--vary", sw.vary, "KEY=V1,V2,... or KEY=START:STOP:STEP (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sweep->add_option("--set", sw.set, "KEY=VALUE for every point (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sweep->add_flag("--zip", sw.zip, "take the --vary lists together instead of their grid");
  sweep->add_flag("--no-continuation", no_continuation,
                  "every point starts from the case's init values");
  sweep->add_option("--predictor", sw.predictor, "secant | previous: start of the next point")
      ->capture_default_str();
  bool cold_layers = false;
  sweep->add_flag("--cold-layers", cold_layers,
                  "layers after the first start from the layer below, with their own Jacobian, "
                  "not from the previous point's");
  sweep->add_option("--state", sw.state, "state file: run again to carry on where it stopped");
  sweep->add_flag("--report", sw.report, "print the results so far from --state; run nothing");
  sweep->add_flag("--retry", sw.retry,
                  "run again the points of --state that ended without converging");
  sweep->add_option("--parallel", sw.parallel, "chains followed at once")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sweep->add_option("--format", sw.format, "table | csv | json")->capture_default_str();
  sweep->add_flag("--quiet,-q", sw.quiet,
                  "no progress on stderr (--local: trimd's lines go to STORE.trimd.log)");
  sweep->add_flag("--verbose,-v", sw.verbose, "every point's Newton iterations on stderr too");
  sweep->add_flag("--no-reuse", sw.no_reuse, "compute every evaluation, even if already stored");
  sweep->add_flag("--local", sw.local, "start trimd and MPI workers on this machine");
  sweep
      ->add_option("--external", sw.external,
                   "--local: give the workers an external solver NAME=COMMAND (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::Validator(CheckExternalFlag, "NAME=COMMAND"))
      ->needs("--local");
  sweep->add_option("--workers", sw.workers, "--local: mpirun worker jobs")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sweep->add_option("--ranks", sw.ranks, "--local: MPI ranks per worker")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sweep->add_option("--store", sw.store, "--local: SQLite store file")->capture_default_str();
  sweep->add_option("--trimd", sw.trimd, "--local: trimd binary (default: beside trimctl)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // `trimctl frobnicate`: CLI11 only says that a subcommand is required.
    // (and `trimctl plot frobnicate`): the deepest subcommand given.
    const CLI::App* given = &app;
    while (!given->get_subcommands().empty()) given = given->get_subcommands().front();
    if (given->get_require_subcommand_min() > 0) {
      // An unknown name may be left with the subcommand or (fallthrough) above it.
      for (const std::string& arg : app.remaining(/*recurse=*/true)) {
        if (!arg.empty() && arg[0] != '-') {
          std::cerr << UnknownSubcommand(*given, arg);
          return kBadInput;
        }
      }
    }
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kBadInput;
  }
  absl::StatusOr<rotortrim::ChannelSecurity> security =
      rotortrim::LoadChannelSecurity(security_flags);
  if (!security.ok()) {
    std::cerr << "trimctl: " << security.status().message() << "\n";
    return kBadInput;
  }
  SetChannelSecurity(security->token, security->credentials);
  if (*submit) return CmdSubmit(g, case_path, watch, no_reuse);
  if (*invalidate) return CmdInvalidate(g, iq);
  if (*watch_cmd) return CmdWatch(g, job_id, watch_format);
  if (*show) return CmdShow(g, job_id, format);
  if (*jobs) {
    jq.format = format;
    return CmdJobs(g, jq);
  }
  if (*evals) {
    eq.job_id = job_id;
    eq.status = status;
    eq.model = model;
    eq.format = format;
    eq.limit = limit;
    return CmdEvals(g, eq);
  }
  if (*cancel) return CmdCancel(g, job_id);
  if (*history) return CmdHistory(g, evaluation_id, history_format);
  if (*workers) return CmdWorkers(g, format);
  if (*backup) return CmdStoreBackup(store_file, backup_out, force);
  if (*solve) return CmdSolve(so);
  if (*plot_cmd) {
    plot.kind = *plot_convergence ? "convergence"
                : *plot_sweep     ? "sweep"
                : *plot_azimuth   ? "azimuth"
                : *plot_disk      ? "disk"
                                  : "series";
    return CmdPlot(g, plot);
  }
  if (*export_vtk) return CmdExportVtk(g, export_eval, export_output);
  if (*sweep) {
    sw.continuation = !no_continuation;
    sw.warm_layers = !cold_layers;
    for (const char* name :
         {"--set", "--zip", "--no-continuation", "--predictor", "--cold-layers"}) {
      if (sw.spec_option.empty() && sweep->count(name) > 0) sw.spec_option = name;
    }
    return CmdSweep(g, sw);
  }
  return kBadInput;
}
}  // namespace

int main(int argc, char** argv) { return rotortrim::client::ExitCode(Main(argc, argv)); }
