// Overhead of the external-solver protocol per evaluation (a program printing
// figures): worker::EvaluateExternal with (a) a shell solver that only writes
// a fixed result.json, (b) trim-eval-test running the analytic test model,
// and (c) the same analytic model called in-process, for comparison.
//   build/bin/external_bench [evaluations=200]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "worker/evaluate.h"
#include "worker/external_solver.h"
#include "worker/models/model.h"
#include "worker/testing/analytic_test_model.h"

namespace {

rotortrim::v1::Assignment Probe(const std::string& solver) {
  rotortrim::v1::Assignment a;
  a.set_evaluation_id("bench-00001");
  a.set_attempt(1);
  rotortrim::v1::Case* c = a.mutable_case_();
  c->mutable_flight()->set_advance_ratio(0.2);
  c->mutable_flight()->set_density_kg_m3(1.225);
  c->mutable_flight()->set_speed_of_sound_m_s(340.3);
  rotortrim::v1::Rotor* r = c->add_rotors();
  r->set_name("main");
  r->set_blades(2);
  r->set_radius_m(1.143);
  r->set_root_cutout(0.2);
  r->set_chord_m(0.1905);
  r->mutable_airfoil()->set_builtin("naca0012");
  r->set_tip_mach(0.439);
  r->set_rotation(rotortrim::v1::ROTATION_CCW);
  for (int i = 0; i < 3; ++i) r->add_hub_m(0);
  a.mutable_layer()->set_model("external");
  a.mutable_layer()->mutable_external()->set_solver(solver);
  (*a.mutable_layer()->mutable_external()->mutable_settings())["model"] = "analytic";
  for (const char* v : {"shaft", "theta0", "theta1c", "theta1s"}) {
    rotortrim::v1::ControlValue* cv = a.add_controls();
    cv->set_name(std::string("main.") + v);
    cv->set_value_deg(std::string(v) == "theta0" ? 8.0 : 0.0);
  }
  return a;
}

template <typename F>
double MillisecondsPer(int n, F f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    if (!f()) {
      std::fprintf(stderr, "external_bench: an evaluation failed\n");
      std::exit(1);
    }
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
         n;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  const std::string bin = std::filesystem::canonical("/proc/self/exe").parent_path().string();
  rotortrim::worker::ExternalOptions o;
  o.work_root =
      std::filesystem::temp_directory_path() / ("external_bench." + std::to_string(getpid()));
  o.solvers = {{"echo", "echo '{\"loads\": {\"cfy\": 0.009}}' > result.json"},
               {"trim-eval", bin + "/trim-eval-test"}};
  const double echo = MillisecondsPer(
      n, [&] { return rotortrim::worker::EvaluateExternal(Probe("echo"), o).ok(); });
  const double eval = MillisecondsPer(
      n, [&] { return rotortrim::worker::EvaluateExternal(Probe("trim-eval"), o).ok(); });
  rotortrim::v1::Assignment in_process = Probe("none");
  in_process.mutable_layer()->clear_external();
  in_process.mutable_layer()->set_model("analytic");
  rotortrim::worker::ModelRegistry models;
  if (!rotortrim::worker::RegisterAnalyticTestModel(models).ok()) return 1;
  const double direct =
      MillisecondsPer(n, [&] { return rotortrim::worker::Evaluate(models, in_process, {}).ok(); });
  std::printf("external-solver protocol, %d evaluations each (ms per evaluation):\n", n);
  std::printf("  shell solver writing a fixed result.json   %8.3f\n", echo);
  std::printf("  trim-eval-test, analytic model             %8.3f\n", eval);
  std::printf("  analytic model in-process (no protocol)    %8.3f\n", direct);
  std::filesystem::remove_all(o.work_root);
  return 0;
}
