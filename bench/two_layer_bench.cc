// Two-layer trim without the service: reads a case file, runs trim::RunTrim
// with an evaluator that calls the pure models (actuator, unsteady) directly,
// the points of a batch on `--threads` threads (as trimd spreads them over
// workers), and prints per layer: iterations, evaluations, forward-difference
// evaluations, wall time, converged controls and the shift from the layer
// before. Used for the Jacobian-policy counts of docs/validation.md §9:
//
//   build/bin/two_layer_bench cases/paper-5.21-two-layer.yaml --jacobian broyden
//
// Options: --jacobian fd|broyden|lower-layer (overrides every layer after the
// first), --no-refresh, --fd-first (broyden's first Jacobian by forward
// differences instead of the staircase to the lower layer's predicted step), --verbose (residuals
// and steps of every iteration), --max-iterations K (same layers), --threads N (default 2), --dpsi
// D --span-panels P --wake-revolutions W (override the unsteady layers' settings).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <numbers>
#include <string>
#include <vector>

#include "client/case_file.h"
#include "proto/convert/case_convert.h"
#include "server/trim/trim_runner.h"
#include "worker/aero/actuator_model.h"
#include "worker/aero/unsteady_model.h"

namespace {

using namespace rotortrim;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct Args {
  std::string case_path;
  std::string jacobian;
  bool no_refresh = false;
  bool fd_first = false;  // broyden: forward differences for the first Jacobian
  bool verbose = false;
  int threads = 2;
  double dpsi = 0;
  int span_panels = 0;
  int wake_revolutions = 0;
  int max_iterations = 0;
};

[[noreturn]] void Usage(const char* why) {
  std::fprintf(stderr,
               "two_layer_bench: %s\nusage: two_layer_bench CASE.yaml [--jacobian "
               "fd|broyden|lower-layer] [--no-refresh] [--fd-first] [--verbose] [--max-iterations "
               "K] [--threads "
               "N] [--dpsi D] "
               "[--span-panels P] [--wake-revolutions W]\n",
               why);
  std::exit(2);
}

Args ParseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(("missing value after " + s).c_str());
      return argv[++i];
    };
    if (s == "--jacobian") {
      a.jacobian = value();
    } else if (s == "--verbose") {
      a.verbose = true;
    } else if (s == "--no-refresh") {
      a.no_refresh = true;
    } else if (s == "--fd-first") {
      a.fd_first = true;
    } else if (s == "--threads") {
      a.threads = std::atoi(value().c_str());
    } else if (s == "--dpsi") {
      a.dpsi = std::atof(value().c_str());
    } else if (s == "--span-panels") {
      a.span_panels = std::atoi(value().c_str());
    } else if (s == "--max-iterations") {
      a.max_iterations = std::atoi(value().c_str());
    } else if (s == "--wake-revolutions") {
      a.wake_revolutions = std::atoi(value().c_str());
    } else if (!s.empty() && s[0] == '-') {
      Usage(("unknown option " + s).c_str());
    } else {
      a.case_path = s;
    }
  }
  if (a.case_path.empty()) Usage("no case file");
  if (a.threads < 1) Usage("--threads must be >= 1");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = ParseArgs(argc, argv);
  absl::StatusOr<v1::TrimRequest> parsed = client::ParseCaseFile(args.case_path);
  if (!parsed.ok()) {
    std::fprintf(stderr, "%s\n", std::string(parsed.status().message()).c_str());
    return 2;
  }
  v1::TrimRequest request = *parsed;
  for (int i = 1; i < request.layers_size(); ++i) {
    v1::Layer* l = request.mutable_layers(i);
    if (!args.jacobian.empty()) l->set_jacobian(args.jacobian == "fd" ? "" : args.jacobian);
    if (args.no_refresh) l->set_jacobian_no_refresh(true);
    if (args.max_iterations > 0) l->set_max_iterations(args.max_iterations);
  }
  for (int i = 0; i < request.layers_size(); ++i) {
    v1::Layer* l = request.mutable_layers(i);
    if (l->model() != "unsteady") continue;
    if (args.dpsi > 0) l->mutable_unsteady()->set_dpsi_deg(args.dpsi);
    if (args.span_panels > 0) l->mutable_unsteady()->set_span_panels(args.span_panels);
    if (args.wake_revolutions > 0)
      l->mutable_unsteady()->set_wake_revolutions(args.wake_revolutions);
  }
  request = convert::WithModelDefaults(request);
  absl::StatusOr<convert::ValidatedRequest> valid = convert::ValidateRequest(request);
  if (!valid.ok()) {
    std::fprintf(stderr, "%s\n", std::string(valid.status().message()).c_str());
    return 2;
  }
  const aero::CaseSpec& spec = valid->case_spec;
  if (args.fd_first) {
    for (trim::LayerSpec& l : valid->trim.layers) l.path_simplex = false;
  }

  // One point: the slot vector -> per-rotor controls -> the layer's model.
  auto evaluate_point = [&](int layer,
                            const trim::PointRequest& p) -> absl::StatusOr<trim::PointLoads> {
    const std::vector<aero::RotorControls> controls =
        convert::RotorControlsFromSlots(p.slots_rad, static_cast<int>(spec.rotors.size()));
    const v1::Layer& l = request.layers(layer);
    trim::PointLoads out;
    if (l.model() == "unsteady") {
      absl::StatusOr<aero::UnsteadyOptions> o = convert::UnsteadyOptionsFromProto(l, "layer");
      if (!o.ok()) return o.status();
      absl::StatusOr<aero::UnsteadyResult> r = aero::EvaluateUnsteady(spec, controls, *o);
      if (!r.ok()) return r.status();
      out.total = r->total.AsArray();
      for (const auto& rr : r->rotors) out.rotors.push_back(rr.loads.AsArray());
    } else {
      absl::StatusOr<aero::ActuatorOptions> o = convert::ActuatorOptionsFromProto(l, "layer");
      if (!o.ok()) return o.status();
      absl::StatusOr<aero::ActuatorResult> r = aero::EvaluateActuator(spec, controls, *o);
      if (!r.ok()) return r.status();
      out.total = r->total.AsArray();
      for (const auto& rr : r->rotors) out.rotors.push_back(rr.loads.AsArray());
    }
    return out;
  };

  std::vector<double> layer_compute_s(request.layers_size(), 0.0);
  trim::LayerEvaluator evaluate = [&](int layer, int, const std::vector<trim::PointRequest>& batch)
      -> absl::StatusOr<std::vector<trim::PointLoads>> {
    std::vector<absl::StatusOr<trim::PointLoads>> results(batch.size(),
                                                          absl::UnknownError("not run"));
    std::vector<double> seconds(batch.size(), 0.0);
    for (size_t start = 0; start < batch.size(); start += args.threads) {
      std::vector<std::future<void>> running;
      for (size_t j = start; j < std::min(batch.size(), start + args.threads); ++j) {
        running.push_back(std::async(std::launch::async, [&, j] {
          const auto t0 = std::chrono::steady_clock::now();
          results[j] = evaluate_point(layer, batch[j]);
          seconds[j] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }));
      }
      for (auto& f : running) f.get();
    }
    std::vector<trim::PointLoads> out;
    for (size_t j = 0; j < batch.size(); ++j) {
      if (!results[j].ok()) return results[j].status();
      layer_compute_s[layer] += seconds[j];
      out.push_back(*results[j]);
    }
    return out;
  };

  trim::TrimCallbacks cb;
  cb.on_iteration = [&](const trim::IterationEvent& e) {
    std::printf("  layer %d iter %d |r|/tol %10.3e evals %d jacobian %s\n", e.layer + 1,
                e.record->iteration, e.record->residual_norm, e.record->evaluations,
                trim::JacobianSourceName(e.record->jacobian_source));
    if (args.verbose) {
      std::printf("    residual:");
      for (Eigen::Index i = 0; i < e.record->residual.size(); ++i)
        std::printf(" %+.4e", e.record->residual[i]);
      std::printf("   step (deg):");
      for (Eigen::Index i = 0; i < e.record->step.size(); ++i)
        std::printf(" %+.4f", e.record->step[i] * kRadToDeg);
      std::printf("\n");
    }
    std::fflush(stdout);
  };
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<trim::TrimSummary> s = trim::RunTrim(valid->trim, evaluate, cb);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", std::string(s.status().message()).c_str());
    return 1;
  }
  const std::vector<int> free = trim::FreeControls(valid->trim);
  std::printf("case %s: %s (%.1f s wall, %d threads)\n", args.case_path.c_str(), s->message.c_str(),
              wall, args.threads);
  std::vector<double> previous;
  for (size_t k = 0; k < s->layers.size(); ++k) {
    const trim::LayerOutcome& lo = s->layers[k];
    std::printf(
        "layer %zu %-9s jacobian %-11s %-17s iterations %d evaluations %d (fd %d, updates %d) "
        "wall %.1f s compute %.1f s\n",
        k + 1, lo.model.c_str(), trim::kLayerJacobianNames[static_cast<int>(lo.jacobian)],
        trim::TerminationName(lo.newton.termination), lo.newton.iterations, lo.newton.evaluations,
        lo.newton.jacobian_evaluations, lo.newton.jacobian_updates, lo.wall_seconds,
        layer_compute_s[k]);
    std::printf("   controls (deg):");
    for (Eigen::Index i = 0; i < lo.newton.x.size(); ++i) {
      std::printf(" %s %.3f", valid->trim.controls[free[i]].name.c_str(),
                  lo.newton.x[i] * kRadToDeg);
      if (!previous.empty()) std::printf(" (%+.3f)", (lo.newton.x[i] - previous[i]) * kRadToDeg);
    }
    std::printf("\n");
    previous.assign(lo.newton.x.data(), lo.newton.x.data() + lo.newton.x.size());
  }
  return s->converged ? 0 : 1;
}
