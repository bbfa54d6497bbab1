// Test and benchmark helpers: a small one-rotor case (rotor "main", linear
// airfoil) as the wire type, for requests built without a case file, and a
// forward-flight case file for the tests that run trimctl.
#pragma once

#include <sys/stat.h>

#include <fstream>
#include <string>

#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::testing {

// A forward-flight case on a linear airfoil: three targets, three free controls.
inline constexpr const char* kForwardCase = R"yaml(
name: it-forward
flight: {advance_ratio: 0.2, density: 1.225, speed_of_sound: 340.3}
rotors:
  - name: main
    blades: 4
    radius: 5.0
    root_cutout: 0.15
    chord: 0.3
    twist: -8.0
    airfoil: {lift_slope: 5.73, cd0: 0.01}
    tip_mach: 0.6
    rotation: ccw
    hub: [0, 0, 0]
    flap: rigid
controls:
  main.theta0:  {init: 6.0}
  main.theta1c: {init: 0.0}
  main.theta1s: {init: 0.0}
  main.shaft:   {value: 4.0, frozen: true}
targets: {CFY: 0.006, CMX: 0.0, CMZ: 0.0}
tolerance: {force: 1.0e-7, moment: 1.0e-8}
layers:
  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, jacobian_step: 0.1, max_iterations: 20}
)yaml";

// kForwardCase with its layer run by the external solver `solver` (trim-eval
// registered under that name runs the same actuator model).
inline std::string ExternalForwardCase(const std::string& solver) {
  std::string text = kForwardCase;
  const std::string layer =
      "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, jacobian_step: 0.1, "
      "max_iterations: 20}\n";
  text.replace(text.find(layer), layer.size(),
               "  - {model: external, solver: " + solver +
                   ", settings: {model: actuator, radial: 24, azimuthal: 36}}\n");
  return text;
}

// kForwardCase whose actuator layer keeps sectional loads, then a coarse
// unsteady layer that keeps blade load histories and its wake (the truncated
// wake with root/tip roll-up, whose coarse march becomes periodic).
inline std::string SectionalAndHistoriesCase() {
  std::string text = kForwardCase;
  const std::string layer1 =
      "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, jacobian_step: 0.1, "
      "max_iterations: 20}\n";
  const size_t at = text.find(layer1);
  if (at == std::string::npos) return text;
  text.replace(at, layer1.size(),
               "  - {model: actuator, inflow: uniform, radial: 24, azimuthal: 36, "
               "sectional_loads: true, tolerance: {force: 1.0e-6, moment: 1.0e-7}}\n"
               "  - {model: unsteady, dpsi: 30, span_panels: 6, wake_revolutions: 1,\n"
               "     far_wake: false, rollup_at_centroids: false,\n"
               "     max_revolutions: 6, periodic_tolerance: 1.0e-6, jacobian: broyden,\n"
               "     histories: true, wake_geometry: true,\n"
               "     tolerance: {force: 2.0e-6, moment: 2.0e-7}}\n");
  return text;
}

// Writes an executable solver script at `path` that appends
// "EVALUATION_ID NEAREST_ID" (or "none") to `log` and then runs `trim_eval`;
// false if it cannot be made executable.
inline bool WriteHintLoggingSolver(const std::string& path, const std::string& log,
                                   const std::string& trim_eval) {
  std::ofstream(path) << "#!/bin/sh\necho \"$ROTORTRIM_EVALUATION_ID "
                      << "${ROTORTRIM_NEAREST_ID:-none}\" >> " << log << "\nexec " << trim_eval
                      << "\n";
  return chmod(path.c_str(), 0755) == 0;
}

inline void FillSmallCase(v1::Case* c, const std::string& name, double advance_ratio) {
  c->set_name(name);
  c->mutable_flight()->set_advance_ratio(advance_ratio);
  c->mutable_flight()->set_density_kg_m3(1.225);
  c->mutable_flight()->set_speed_of_sound_m_s(340);
  v1::Rotor* r = c->add_rotors();
  r->set_name("main");
  r->set_blades(2);
  r->set_radius_m(1);
  r->set_chord_m(0.1);
  r->mutable_airfoil()->mutable_linear()->set_lift_slope_per_rad(5.7);
  r->set_tip_mach(0.5);
}

}  // namespace rotortrim::testing
