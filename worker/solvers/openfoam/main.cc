// trim-openfoam: OpenFOAM's rotorDisk actuator disk as a rotortrim trim
// layer behind the external-solver protocol (docs/external_solvers.md,
// docs/openfoam.md). Per evaluation it writes an OpenFOAM case in
// $ROTORTRIM_WORKDIR, runs blockMesh, topoSet, setFields (or restores the
// nearest evaluation's fields), simpleFoam (mpirun -np RANKS when ranks > 1),
// checks convergence, integrates rotorDisk's force field and writes
// result.json.
//   trim-worker ... --external openfoam=trim-openfoam
//   trim-openfoam [--request FILE] [--result FILE] [--warm-dir DIR]
// Exit status: 0 with result.json written (loads, or the failure in "error",
// with the end of the solver's log); 2 if the request cannot be read or
// result.json cannot be written; 3 if OpenFOAM is not installed; 143 when
// stopped by SIGTERM.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "proto/build_info.h"
#include "proto/convert/case_convert.h"
#include "worker/external_protocol.h"
#include "worker/solvers/openfoam/case_writer.h"
#include "worker/solvers/openfoam/foam_field.h"
#include "worker/solvers/openfoam/foam_log.h"
#include "worker/solvers/openfoam/foam_runner.h"
#include "worker/solvers/openfoam/loads.h"
#include "worker/solvers/openfoam/warm_start.h"

namespace {

namespace fs = std::filesystem;
namespace of = rotortrim::openfoam;
constexpr int kTailLines = 25;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The newest time directory of `dir` (numeric names other than 0), empty if none.
std::string LatestTime(const fs::path& dir) {
  std::string best;
  double best_t = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_directory()) continue;
    const std::string name = e.path().filename().string();
    char* end = nullptr;
    const double t = std::strtod(name.c_str(), &end);
    if (name.empty() || *end != '\0' || !(t > best_t)) continue;
    best_t = t;
    best = name;
  }
  return best;
}

class Evaluation {
 public:
  Evaluation(const rotortrim::v1::ExternalRequest& request, const std::string& workdir,
             const std::string& warm_dir, double warm_max_gb)
      : request_(request),
        case_dir_(fs::path(workdir) / "case"),
        warm_dir_(warm_dir),
        warm_max_gb_(warm_max_gb) {}

  // Runs the evaluation; the result (loads or error) is in `result`.
  // Returns a non-OK status only for what is not the evaluation's failure:
  // OpenFOAM missing (NotFound) or a stop by a signal (Cancelled).
  absl::Status Run(rotortrim::v1::ExternalResult* result);

 private:
  absl::StatusOr<bool> Step(const std::vector<std::string>& argv, const std::string& log_name,
                            std::string* error);

  const rotortrim::v1::ExternalRequest& request_;
  fs::path case_dir_;
  std::string warm_dir_;
  double warm_max_gb_;
  of::FoamInstall foam_;
};

// Runs one OpenFOAM program; false (with the message and the end of its log
// in *error) when it fails.
absl::StatusOr<bool> Evaluation::Step(const std::vector<std::string>& argv,
                                      const std::string& log_name, std::string* error) {
  const fs::path log = case_dir_ / log_name;
  absl::StatusOr<int> rc = of::RunFoam(foam_, argv, case_dir_.string(), log.string());
  if (!rc.ok()) return rc.status();
  if (*rc == 0) return true;
  *error = absl::StrCat(argv[0] == "mpirun" ? argv[3] : argv[0], " failed (exit status ", *rc,
                        "); end of ", log.string(), ":\n", of::Tail(ReadText(log), kTailLines));
  return false;
}

absl::Status Evaluation::Run(rotortrim::v1::ExternalResult* result) {
  const auto t0 = std::chrono::steady_clock::now();
  auto fail = [&](const std::string& message) {
    result->set_error(message);
    return absl::OkStatus();
  };
  const std::map<std::string, std::string> keys(request_.settings().begin(),
                                                request_.settings().end());
  absl::StatusOr<of::Settings> settings = of::ParseSettings(keys);
  if (!settings.ok()) return fail(std::string(settings.status().message()));
  absl::StatusOr<rotortrim::aero::CaseSpec> spec =
      rotortrim::convert::CaseFromProto(request_.case_());
  if (!spec.ok()) return fail(std::string(spec.status().message()));
  absl::StatusOr<std::vector<rotortrim::aero::RotorControls>> controls =
      rotortrim::convert::RotorControlsFromProto(*spec, request_.controls());
  if (!controls.ok()) return fail(std::string(controls.status().message()));
  absl::StatusOr<of::FoamCase> foam_case = of::BuildCase(*spec, controls->at(0), *settings);
  if (!foam_case.ok()) return fail(std::string(foam_case.status().message()));
  absl::StatusOr<of::FoamInstall> foam = of::FindOpenFoam();
  if (!foam.ok()) return foam.status();
  foam_ = *foam;

  std::error_code ec;
  fs::remove_all(case_dir_, ec);
  if (absl::Status s = of::WriteCase(*foam_case, case_dir_.string()); !s.ok()) {
    return fail(std::string(s.message()));
  }
  std::cerr << "trim-openfoam: " << foam_case->mesh.cells() << " cells (h = " << foam_case->mesh.h
            << " m), rpm " << foam_case->rpm << ", case in " << case_dir_.string() << "\n";

  std::string error;
  auto step = [&](const std::vector<std::string>& argv,
                  const std::string& log) -> absl::StatusOr<bool> {
    return Step(argv, log, &error);
  };
#define RUN_STEP(argv, log)                     \
  do {                                          \
    absl::StatusOr<bool> ok_ = step(argv, log); \
    if (!ok_.ok()) return ok_.status();         \
    if (!*ok_) return fail(error);              \
  } while (0)

  RUN_STEP((std::vector<std::string>{"blockMesh"}), "log.blockMesh");
  RUN_STEP((std::vector<std::string>{"topoSet"}), "log.topoSet");

  // Warm start from the nearest evaluation's saved fields, if any.
  std::string nearest = request_.has_nearest() ? request_.nearest().evaluation_id() : "";
  if (nearest.empty()) nearest = rotortrim::worker::EnvOr("ROTORTRIM_NEAREST_ID", "");
  bool warm = false;
  std::string why = "no nearest evaluation";
  if (!nearest.empty()) {
    if (absl::Status s = of::RestoreFields(warm_dir_, nearest, foam_case->MeshKey(),
                                           (case_dir_ / "0").string(), &warm, &why);
        !s.ok()) {
      return fail(std::string(s.message()));
    }
  }
  if (!warm) RUN_STEP((std::vector<std::string>{"setFields"}), "log.setFields");
  std::cerr << "trim-openfoam: "
            << (warm ? "warm start from " + nearest : "cold start (" + why + ")") << "\n";

  const int ranks = settings->ranks;
  if (ranks > 1) {
    RUN_STEP((std::vector<std::string>{"decomposePar", "-force"}), "log.decomposePar");
  }
  // Cell centres and volumes, per processor directory when decomposed: the
  // adapter integrates rotorDisk's force field of every iteration.
  const std::vector<std::string> geometry_funcs = {"-funcs", "(writeCellCentres writeCellVolumes)",
                                                   "-time", "0"};
  std::vector<std::string> geometry_argv = {"postProcess"};
  if (ranks > 1) {
    geometry_argv = {"mpirun", "-np", std::to_string(ranks), "postProcess", "-parallel"};
  }
  geometry_argv.insert(geometry_argv.end(), geometry_funcs.begin(), geometry_funcs.end());
  RUN_STEP(geometry_argv, "log.postProcess");
  std::vector<of::CellGeometry> parts;
  for (int p = 0; p < (ranks > 1 ? ranks : 1); ++p) {
    const fs::path dir = ranks > 1 ? case_dir_ / ("processor" + std::to_string(p)) : case_dir_;
    absl::StatusOr<of::CellGeometry> g = of::ReadCellGeometry(dir.string());
    if (!g.ok()) return fail(std::string(g.status().message()));
    parts.push_back(std::move(*g));
  }
  const double rho = spec->flight.density_kg_m3;

  // simpleFoam runs until the six loads have settled (then the adapter sets
  // stopAt writeNow in controlDict, which simpleFoam re-reads every
  // iteration) or until the iteration budget is spent. The loads of each
  // iteration come from the force field it wrote (every iteration is a
  // write time); an iteration whose field is already gone is skipped.
  const fs::path control = case_dir_ / "system/controlDict";
  {
    // An old modification time, so that the stop request is seen as a change.
    const auto old = fs::last_write_time(control, ec) - std::chrono::minutes(10);
    if (!ec) fs::last_write_time(control, old, ec);
  }
  of::SolverLogParser parser;
  std::array<std::vector<double>, 6> history;  // CFX..CMZ per read write time
  // The convergence window in samples (one per write time).
  const int window_samples = std::max(
      2, (settings->load_window + settings->write_interval - 1) / settings->write_interval);
  int read_iterations = 0;
  // The loads of every read write time, for inspecting a run's convergence.
  std::ofstream history_csv(case_dir_ / "loads.csv", std::ios::trunc);
  history_csv << "iteration,cfx,cfy,cfz,cmx,cmy,cmz,settling\n";
  auto settling_now = [&]() {
    // Each coefficient's estimated distance from its limit, relative to the thrust.
    const double ct = std::abs(history[1].empty() ? 0.0 : history[1].back());
    if (!(ct > 0)) return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (const std::vector<double>& h : history) {
      worst = std::max(
          worst,
          of::SettlingDistance(h, window_samples, 0.01 * settings->load_tolerance * ct) / ct);
    }
    return worst;
  };
  bool stop_sent = false;
  double stop_settling = 0;  // the loads' settling when the stop was sent
  bool started = false;
  auto on_write_time = [&](const of::SolverLog& l) {
    absl::StatusOr<of::MeshLoads> m = of::LoadsAt(parts, l.completed_time, rho);
    if (!m.ok()) return;
    const std::array<double, 6> c = of::ToCoefficients(*m, foam_case->frame, *spec).total.AsArray();
    for (int k = 0; k < 6; ++k) history[k].push_back(c[k]);
    ++read_iterations;
    stop_settling = settling_now();
    history_csv << l.completed_time;
    for (double v : c) history_csv << absl::StrFormat(",%.12g", v);
    history_csv << absl::StrFormat(",%.4g", stop_settling) << std::endl;
    if (stop_settling > settings->load_tolerance || of::LargestResidual(l) > settings->residual) {
      return;
    }
    const fs::path tmp = case_dir_ / "system/.controlDict.stop";
    std::ofstream(tmp, std::ios::binary | std::ios::trunc)
        << of::ControlDict(settings->iterations, settings->write_interval, true);
    fs::rename(tmp, control, ec);
    stop_sent = !ec;
  };
  auto on_output = [&](const std::string& chunk) {
    if (!started) {
      started = true;
      std::cerr << "trim-openfoam: simpleFoam started (" << (case_dir_ / "log.simpleFoam").string()
                << ")" << std::endl;
    }
    // Line by line, so that every write time in the chunk is read, each as
    // soon as its iteration has ended.
    for (size_t start = 0; start < chunk.size();) {
      const size_t nl = chunk.find('\n', start);
      const size_t end = nl == std::string::npos ? chunk.size() : nl + 1;
      const int before = parser.log().completed;
      parser.Feed(chunk.substr(start, end - start));
      start = end;
      const of::SolverLog& l = parser.log();
      if (l.completed != before && !stop_sent && l.completed % settings->write_interval == 0) {
        on_write_time(l);
      }
    }
  };
  {
    const std::vector<std::string> argv =
        ranks > 1 ? std::vector<std::string>{"mpirun", "-np", std::to_string(ranks), "simpleFoam",
                                             "-parallel"}
                  : std::vector<std::string>{"simpleFoam"};
    const fs::path log_path = case_dir_ / "log.simpleFoam";
    absl::StatusOr<int> rc =
        of::RunFoam(foam_, argv, case_dir_.string(), log_path.string(), on_output);
    if (!rc.ok()) return rc.status();
    if (*rc != 0) {
      return fail(absl::StrCat("simpleFoam failed (exit status ", *rc, "); end of ",
                               log_path.string(), ":\n", of::Tail(ReadText(log_path), kTailLines)));
    }
  }
  const std::string log_text = ReadText(case_dir_ / "log.simpleFoam");
  const of::SolverLog log = of::ParseSolverLog(log_text);
  auto solver_failure = [&](const std::string& what) {
    return fail(absl::StrCat(what, "; end of ", (case_dir_ / "log.simpleFoam").string(), ":\n",
                             of::Tail(log_text, kTailLines)));
  };
  const std::string time = LatestTime(parts[0].dir);
  if (time.empty()) return solver_failure("simpleFoam wrote no time directory");
  absl::StatusOr<of::MeshLoads> mesh_loads = of::LoadsAt(parts, time, rho);
  if (!mesh_loads.ok()) return solver_failure(std::string(mesh_loads.status().message()));
  const of::RotorCoefficients c = of::ToCoefficients(*mesh_loads, foam_case->frame, *spec);
  for (double v : c.total.AsArray()) {
    if (!std::isfinite(v)) return solver_failure("the integrated loads are not finite");
  }
  if (!stop_sent && (history[0].empty() || time != log.time)) {
    // The last iteration's loads, if the run ended before they were read.
    for (int k = 0; k < 6; ++k) history[k].push_back(c.total.AsArray()[k]);
  }
  // Converged when the loads settled during the run (simpleFoam then ran to
  // the end of the iteration that read the stop) or at its end.
  const double settling = stop_sent ? stop_settling : settling_now();
  const double largest = of::LargestResidual(log);
  if (!(settling <= settings->load_tolerance) || !(largest <= settings->residual)) {
    std::string residuals;
    for (const auto& [field, r] : log.last_residual) {
      absl::StrAppend(&residuals, residuals.empty() ? "" : ", ", field, " ",
                      absl::StrFormat("%.3g", r));
    }
    return solver_failure(absl::StrFormat(
        "simpleFoam did not converge in %d iterations (budget %d): the loads' estimated distance "
        "from their limit %.3g of the thrust coefficient (tolerance %g, window %d iterations), "
        "last initial residuals %s (bound %g)",
        log.iterations, settings->iterations, settling, settings->load_tolerance,
        settings->load_window, residuals.empty() ? "none" : residuals, settings->residual));
  }
  if (ranks > 1) {
    RUN_STEP((std::vector<std::string>{"reconstructPar", "-latestTime"}), "log.reconstructPar");
  }
#undef RUN_STEP
  const fs::path tdir = case_dir_ / LatestTime(case_dir_);

  rotortrim::v1::Loads* loads = result->mutable_loads();
  loads->set_cfx(c.total.cfx);
  loads->set_cfy(c.total.cfy);
  loads->set_cfz(c.total.cfz);
  loads->set_cmx(c.total.cmx);
  loads->set_cmy(c.total.cmy);
  loads->set_cmz(c.total.cmz);
  rotortrim::v1::RotorLoads* rl = result->add_rotor_loads();
  rl->set_rotor(spec->rotors[0].name);
  *rl->mutable_loads() = *loads;
  rl->set_ct(c.ct);
  rl->set_cq(c.cq);
  rl->set_cp(c.cq);

  if (absl::Status s =
          of::SaveFields(warm_dir_, request_.evaluation_id(), tdir.string(), foam_case->MeshKey());
      !s.ok()) {
    std::cerr << "trim-openfoam: warning: fields not saved for warm starts: " << s.message()
              << "\n";
  } else {
    const of::PruneSummary pruned = of::PruneSaved(
        warm_dir_, static_cast<int64_t>(warm_max_gb_ * 1e9), request_.evaluation_id());
    if (pruned.removed > 0) {
      std::cerr << absl::StrFormat(
          "trim-openfoam: warm starts: removed the %d least recently used saved solutions "
          "(%.1f MB) of %s to stay within %g GB (%.1f MB kept)\n",
          pruned.removed, pruned.freed_bytes / 1e6, warm_dir_, warm_max_gb_,
          pruned.kept_bytes / 1e6);
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << absl::StrFormat(
      "trim-openfoam: converged: %s start, %d iterations, %.1f s, CT %.6g, loads settled to "
      "%.2g of CT (%d write times read)\n",
      warm ? "warm" : "cold", log.iterations, seconds, c.ct, settling, read_iterations);
  return absl::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"trim-openfoam: OpenFOAM's rotorDisk as a rotortrim external solver"};
  app.set_version_flag("--version", std::string("trim-openfoam ") + rotortrim::BuildId());
  std::string request_path = rotortrim::worker::EnvOr("ROTORTRIM_REQUEST", "request.json");
  std::string result_path = rotortrim::worker::EnvOr("ROTORTRIM_RESULT", "result.json");
  std::string warm_flag;
  app.add_option("--request", request_path, "ExternalRequest JSON to read")->capture_default_str();
  app.add_option("--result", result_path, "ExternalResult JSON to write")->capture_default_str();
  app.add_option("--warm-dir", warm_flag,
                 "where converged fields are saved for warm starts (default: "
                 "$ROTORTRIM_OPENFOAM_WARM_DIR, else $TMPDIR/trim-openfoam)");
  double warm_max_gb = of::kDefaultWarmMaxGb;
  if (const char* e = std::getenv("ROTORTRIM_OPENFOAM_WARM_MAX_GB"); e && *e) {
    if (!absl::SimpleAtod(e, &warm_max_gb) || !(warm_max_gb >= 0) || warm_max_gb > 1e6) {
      std::cerr << "trim-openfoam: ROTORTRIM_OPENFOAM_WARM_MAX_GB=" << e
                << ": must be a number of GB in [0, 1e6]\n";
      return 2;
    }
  }
  app.add_option("--warm-max-gb", warm_max_gb,
                 "the saved solutions' total size bound, GB: the least recently used are removed "
                 "(env ROTORTRIM_OPENFOAM_WARM_MAX_GB)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  of::InstallTerminationHandler();

  absl::StatusOr<rotortrim::v1::ExternalRequest> request =
      rotortrim::worker::ReadExternalRequest(request_path);
  if (!request.ok()) {
    std::cerr << "trim-openfoam: " << request.status().message() << "\n";
    return 2;
  }
  const std::string workdir = rotortrim::worker::EnvOr(
      "ROTORTRIM_WORKDIR", fs::path(result_path).parent_path().empty()
                               ? std::string(".")
                               : fs::path(result_path).parent_path().string());
  rotortrim::v1::ExternalResult result;
  Evaluation evaluation(*request, workdir, of::WarmDir(warm_flag), warm_max_gb);
  if (absl::Status s = evaluation.Run(&result); !s.ok()) {
    std::cerr << "trim-openfoam: " << s.message() << "\n";
    return absl::IsCancelled(s) ? 143 : 3;
  }
  if (!result.error().empty()) std::cerr << "trim-openfoam: failed: " << result.error() << "\n";
  if (absl::Status s = rotortrim::worker::WriteExternalResult(result, result_path); !s.ok()) {
    std::cerr << "trim-openfoam: " << s.message() << "\n";
    return 2;
  }
  return 0;
}
