// Unsteady free-wake model figures (docs/unsteady_model.md, "Performance"):
// Biot-Savart interactions per second per core, strong scaling of the kernel
// and of one evaluation from 1 to 2 ranks (threads as ranks), the wall time
// of one evaluation of the paper's case 5.21 at the default resolution and
// its growth with the wake length. Prints figures; no arguments.
//
// Diagnostics: `unsteady_bench diag 521|ct [key=value ...]` prints the
// per-revolution averaged loads and unconverged circulation steps of one
// evaluation; `unsteady_bench sweep 521|ct [key=value ...]` also evaluates
// +-0.1 deg on every control and prints the forward differences (the trim's
// Jacobian columns); `unsteady_bench study 521|ct [key=value ...]` prints the
// loads at the given options and with each resolution doubled (wake length,
// span panels, time step: the resolution study of docs/validation.md): the model's loads (the
// mean of the last `average_revolutions` when not periodic) and the mean of the last `avg`
// revolutions (default and model option average_revolutions) with its standard error. Keys: ranks,
// theta0, theta1c, theta1s, shaft (deg), speed (m/s, the case's flight speed), airfoil (linear: no
// stall, lift slope 5.73 per rad, cd0 0.008, instead of the case's NACA 0012), blades, dpsi (deg),
// panels, spacing (uniform|cosine), wake, far (revolutions), betz (0|1), maxrev, minrev, tol,
// core (vatistas|lamb_oseen), near (deg), rc, rcr, owncore (0|1: panel_core_at_own_blade),
// free, delta, relax, ctol, maxit, avg (study).
#include <algorithm>
#include <barrier>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "tests/aero/shared_allreduce.h"
#include "tests/aero/test_cases.h"
#include "worker/aero/unsteady_model.h"
#include "worker/aero/vortex_kernel.h"

namespace {

using namespace rotortrim::aero;
namespace cases = rotortrim::aero::testing;  // test helpers: cases, simulated ranks
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

struct Run {
  double seconds = 0;
  UnsteadyResult result;
};

Run Evaluate(int ranks, const UnsteadyOptions& o, const CaseSpec& c = cases::Paper521Case(),
             const std::vector<RotorControls>& u = cases::Paper521Controls()) {
  cases::SharedAllreduce reduce(ranks);
  std::vector<absl::StatusOr<UnsteadyResult>> out(ranks, absl::UnknownError("not run"));
  const auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (int rank = 0; rank < ranks; ++rank) {
    threads.emplace_back([&, rank] {
      Partition p;
      p.rank = rank;
      p.size = ranks;
      if (ranks > 1) p.sum = [&reduce, rank](double* data, int n) { reduce.Sum(rank, data, n); };
      out[rank] = EvaluateUnsteady(c, u, o, p);
    });
  }
  for (std::thread& t : threads) t.join();
  const auto t1 = Clock::now();
  if (!out[0].ok()) {
    std::printf("evaluation failed: %s\n", out[0].status().ToString().c_str());
    return {};
  }
  return {Seconds(t0, t1), *out[0]};
}

}  // namespace

void PrintResult(const Run& r) {
  const UnsteadyResult& u = r.result;
  for (std::size_t k = 0; k < u.revolution_totals.size(); ++k) {
    const Coefficients& c = u.revolution_totals[k];
    std::printf(
        "  rev %2zu unconverged %3d  CFX %+.6e CFY %+.6e CFZ %+.6e CMX %+.6e CMY %+.6e "
        "CMZ %+.6e\n",
        k + 1, u.revolution_unconverged_steps[k], c.cfx, c.cfy, c.cfz, c.cmx, c.cmy, c.cmz);
  }
  std::printf(
      "  %.2f s, %d revolutions, periodic %d (period %d), last change %.2e, unconverged %d of %d "
      "steps (Gauss-Seidel fallback %d), C_FY %.6e (mean of %d revolutions)\n",
      r.seconds, u.revolutions, u.periodic ? 1 : 0, u.period_revolutions, u.last_change,
      u.circulation_unconverged_steps, u.steps, u.circulation_fallback_steps, u.total.cfy,
      u.averaged_revolutions);
  const Coefficients& t = u.total;
  std::printf("  result CFX %+.6e CFY %+.6e CFZ %+.6e CMX %+.6e CMY %+.6e CMZ %+.6e\n", t.cfx,
              t.cfy, t.cfz, t.cmx, t.cmy, t.cmz);
}

int Diagnose(int argc, char** argv) {
  const bool sweep = std::strcmp(argv[1], "sweep") == 0;
  const bool ct = std::strcmp(argv[2], "ct") == 0;
  CaseSpec c = ct ? cases::CaradonnaTungCase() : cases::Paper521Case();
  std::vector<RotorControls> u = ct ? std::vector<RotorControls>(1) : cases::Paper521Controls();
  const double d = std::numbers::pi / 180.0;
  if (ct) u[0].theta0 = 8.0 * d;
  UnsteadyOptions o;
  int ranks = 1;
  int average = o.average_revolutions;  // study: revolutions averaged (the last ones)
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos) {
      std::printf("bad argument %s\n", a.c_str());
      return 2;
    }
    const std::string k = a.substr(0, eq), vs = a.substr(eq + 1);
    const double v = std::atof(vs.c_str());
    if (k == "ranks")
      ranks = static_cast<int>(v);
    else if (k == "avg")
      o.average_revolutions = average = std::max(1, static_cast<int>(v));
    else if (k == "theta0")
      u[0].theta0 = v * d;
    else if (k == "theta1c")
      u[0].theta1c = v * d;
    else if (k == "theta1s")
      u[0].theta1s = v * d;
    else if (k == "shaft")
      u[0].shaft = v * d;
    else if (k == "speed")
      c.flight.speed_m_s = v;
    else if (k == "airfoil" && vs == "linear")  // no stall: lift slope 5.73 /rad, cd0 0.008
      for (RotorSpec& r : c.rotors) {
        r.airfoil = AirfoilSpec{};
        r.airfoil.kind = AirfoilSpec::Kind::kLinear;
        r.airfoil.lift_slope_per_rad = 5.73;
        r.airfoil.cd0 = 0.008;
      }
    else if (k == "blades")
      c.rotors[0].blades = static_cast<int>(v);
    else if (k == "dpsi")
      o.dpsi = v * d;
    else if (k == "panels")
      o.span_panels = static_cast<int>(v);
    else if (k == "wake")
      o.wake_revolutions = static_cast<int>(v);
    else if (k == "minrev")
      o.min_revolutions = static_cast<int>(v);
    else if (k == "maxrev")
      o.max_revolutions = static_cast<int>(v);
    else if (k == "tol")
      o.periodic_tolerance = v;
    else if (k == "core")
      o.core = vs == "lamb_oseen" ? VortexCore::kLambOseen : VortexCore::kVatistas;
    else if (k == "near")
      o.near_wake_angle = v * d;
    else if (k == "rc")
      o.core_radius_chords = v;
    else if (k == "rcr")
      o.rollup_core_radius_chords = v;
    else if (k == "owncore")
      o.panel_core_at_own_blade = v != 0;
    else if (k == "free")
      o.free_wake_revolutions = v;
    else if (k == "far")
      o.far_wake_revolutions = v;
    else if (k == "spacing")
      o.span_spacing = vs == "cosine" ? SpanSpacing::kCosine : SpanSpacing::kUniform;
    else if (k == "betz")
      o.rollup_at_centroids = v != 0;
    else if (k == "delta")
      o.core_delta = v;
    else if (k == "relax")
      o.circulation_relaxation = v;
    else if (k == "ctol")
      o.circulation_tolerance = v;
    else if (k == "maxit")
      o.max_circulation_iterations = static_cast<int>(v);
    else {
      std::printf("unknown key %s\n", k.c_str());
      return 2;
    }
  }
  std::printf("%s theta0 %.3f theta1c %.3f theta1s %.3f deg\n", c.name.c_str(), u[0].theta0 / d,
              u[0].theta1c / d, u[0].theta1s / d);
  if (std::strcmp(argv[1], "study") == 0) {
    // Resolution study: the given options, then each resolution doubled.
    struct Row {
      const char* what;
      UnsteadyOptions o;
    };
    std::vector<Row> rows = {
        {"as given", o}, {"wake revolutions x2", o}, {"span panels x2", o}, {"dpsi / 2", o}};
    rows[1].o.wake_revolutions *= 2;
    rows[1].o.max_revolutions += o.wake_revolutions;
    rows[2].o.span_panels *= 2;
    rows[3].o.dpsi /= 2;
    std::printf("wake %d rev, far wake %.0f rev, %s roll-up, %d panels, dpsi %.1f deg\n",
                o.wake_revolutions, o.far_wake_revolutions,
                o.rollup_at_centroids ? "centroid (Betz)" : "root/tip node", o.span_panels,
                o.dpsi / d);
    std::printf("span spacing %s\n", o.span_spacing == SpanSpacing::kCosine ? "cosine" : "uniform");
    std::printf(
        "| resolution | C_FY | change | mean of last %d rev (s.e.) | change | revolutions | last "
        "change | wall s |\n",
        average);
    std::printf("|---|---|---|---|---|---|---|---|\n");
    double first = 0, first_mean = 0;
    for (const Row& row : rows) {
      const auto t0 = Clock::now();
      const Run r = Evaluate(ranks, row.o, c, u);
      const double wall = Seconds(t0, Clock::now());
      const double cfy = r.result.total.cfy;
      const auto& revs = r.result.revolution_totals;
      const int nm = std::min<int>(average, static_cast<int>(revs.size()));
      double mean = 0, var = 0;
      for (int j = 0; j < nm; ++j) mean += revs[revs.size() - 1 - j].cfy / nm;
      for (int j = 0; j < nm; ++j) var += std::pow(revs[revs.size() - 1 - j].cfy - mean, 2);
      // Standard error of the mean (revolutions taken as independent), relative.
      const double se = nm > 1 ? std::sqrt(var / (nm - 1) / nm) / mean : 0.0;
      if (first == 0) {
        first = cfy;
        first_mean = mean;
      }
      std::printf("| %s | %.5f | %+.2f%% | %.5f (%.2f%%) | %+.2f%% | %d | %.1e | %.1f |\n",
                  row.what, cfy, 100.0 * (cfy / first - 1.0), mean, 100.0 * se,
                  100.0 * (mean / first_mean - 1.0), r.result.revolutions, r.result.last_change,
                  wall);
    }
    return 0;
  }
  const Run base = Evaluate(ranks, o, c, u);
  PrintResult(base);
  if (!sweep) return 0;
  for (int j = 0; j < 3; ++j) {
    std::vector<RotorControls> up = u;
    double* x = j == 0 ? &up[0].theta0 : j == 1 ? &up[0].theta1c : &up[0].theta1s;
    const char* name = j == 0 ? "theta0" : j == 1 ? "theta1c" : "theta1s";
    for (double s : {-0.1, 0.1, 0.2}) {
      *x = (j == 0 ? u[0].theta0 : j == 1 ? u[0].theta1c : u[0].theta1s) + s * d;
      const Run r = Evaluate(ranks, o, c, up);
      const Coefficients& a = r.result.total;
      const Coefficients& b = base.result.total;
      std::printf(
          "  %-7s %+.1f deg: dCFY/dx %+.5e dCMX/dx %+.5e dCMZ/dx %+.5e per deg, "
          "revs %d change %.1e unconv %d\n",
          name, s, (a.cfy - b.cfy) / s, (a.cmx - b.cmx) / s, (a.cmz - b.cmz) / s,
          r.result.revolutions, r.result.last_change, r.result.circulation_unconverged_steps);
    }
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 3 && (std::strcmp(argv[1], "diag") == 0 || std::strcmp(argv[1], "sweep") == 0 ||
                    std::strcmp(argv[1], "study") == 0)) {
    return Diagnose(argc, argv);
  }
  // 1. Kernel: a random-ish wake-like cloud, nt targets x ns segments.
  const int nt = 4096, ns = 8192;
  VortexSegments seg;
  std::vector<double> tx(nt), ty(nt), tz(nt);
  for (int k = 0; k < ns; ++k) {
    const double t = 0.01 * k;
    const Eigen::Vector3d a(std::cos(t), 0.001 * k, std::sin(t));
    const Eigen::Vector3d b(std::cos(t + 0.01), 0.001 * k + 0.001, std::sin(t + 0.01));
    seg.Add(a, b, 1.0 + 0.001 * k, 1e-4);
  }
  seg.Finish();
  for (int i = 0; i < nt; ++i) {
    tx[i] = 0.9 * std::cos(0.02 * i);
    ty[i] = 0.002 * i;
    tz[i] = 0.9 * std::sin(0.02 * i);
  }
  auto kernel = [&](int threads_n, int reps) {
    std::vector<double> ux(nt), uy(nt), uz(nt);
    const auto t0 = Clock::now();
    for (int rep = 0; rep < reps; ++rep) {
      std::vector<std::thread> th;
      for (int r = 0; r < threads_n; ++r) {
        th.emplace_back([&, r] {
          const int b = nt * r / threads_n, e = nt * (r + 1) / threads_n;
          AddInducedVelocity(seg, VortexCore::kVatistas, tx.data(), ty.data(), tz.data(), b, e,
                             ux.data(), uy.data(), uz.data());
        });
      }
      for (std::thread& t : th) t.join();
    }
    return Seconds(t0, Clock::now()) / reps;
  };
  kernel(1, 1);  // warm up
  const double t1 = kernel(1, 5), t2 = kernel(2, 5);
  const double inter = static_cast<double>(nt) * ns;
  std::printf("Biot-Savart kernel (Vatistas), %d targets x %d segments:\n", nt, ns);
  std::printf("  1 core : %.3f s per sweep, %.3g interactions/s, %.2f GFLOP/s (%d flops each)\n",
              t1, inter / t1, inter / t1 * kFlopsPerInteraction * 1e-9, kFlopsPerInteraction);
  std::printf(
      "  2 cores: %.3f s per sweep, %.3g interactions/s (%.3g per core), speed-up %.2f, "
      "efficiency %.0f%%\n",
      t2, inter / t2, inter / t2 / 2, t1 / t2, 100 * t1 / t2 / 2);

  // 2. One evaluation of 5.21 at the default resolution, 1 and 2 ranks.
  UnsteadyOptions o;
  const Run r1 = Evaluate(1, o);
  const Run r2 = Evaluate(2, o);
  std::printf("paper 5.21, default options (dpsi %.0f deg, %d panels, %d-revolution wake):\n",
              o.dpsi * 180.0 / std::numbers::pi, o.span_panels, o.wake_revolutions);
  std::printf("  1 rank : %.2f s, %d revolutions, periodic %d, last change %.2e, C_FY %.6f\n",
              r1.seconds, r1.result.revolutions, r1.result.periodic ? 1 : 0, r1.result.last_change,
              r1.result.total.cfy);
  std::printf("  2 ranks: %.2f s (speed-up %.2f, efficiency %.0f%%), identical C_FY: %s\n",
              r2.seconds, r1.seconds / r2.seconds, 100 * r1.seconds / r2.seconds / 2,
              r1.result.total.cfy == r2.result.total.cfy ? "yes" : "NO");
  // 3. Growth with the wake length (2 ranks, fixed 4 revolutions so that the
  // cost per revolution compares).
  std::printf("  wake length, 2 ranks, max_revolutions 4 (periodic stop disabled):\n");
  for (int w = 1; w <= 4; ++w) {
    UnsteadyOptions ow;
    ow.wake_revolutions = w;
    ow.max_revolutions = 4;
    ow.periodic_tolerance = 1e-300;
    const Run r = Evaluate(2, ow);
    std::printf("    wake_revolutions %d: %.2f s for %d steps (%.1f ms/step), C_FY %.6f\n", w,
                r.seconds, r.result.steps, 1e3 * r.seconds / r.result.steps, r.result.total.cfy);
  }
  return 0;
}
