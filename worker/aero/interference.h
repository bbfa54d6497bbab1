// Rotor-on-rotor wake interference (docs/actuator_model.md, "Interference").
// A receiver rotor lies in a source rotor's wake when their shaft axes are
// parallel within kWakeAxisToleranceRad, its hub is below the source's disk
// (along the source's thrust axis) and its disk can overlap the source's
// wake tube. Side-by-side rotors (tilt rotor) do not interfere. In the
// evaluation the source's wake is a tube of radius r_w convected along the
// wake skew direction; inside its footprint on the receiver's disk plane the
// receiver sees the wake's induced velocity v_w along the source's -shaft
// axis.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "absl/status/statusor.h"
#include "worker/aero/actuator_model.h"
#include "worker/aero/rotor_case.h"

namespace rotortrim::aero {

inline constexpr double kWakeAxisToleranceRad = 10.0 * 3.14159265358979323846 / 180.0;

// For each rotor (case order), the rotors whose wake can reach it (empty for
// InterferenceKind::kNone), and a solve order in which every source precedes
// its receivers (case order where free). InvalidArgument if the links form a
// cycle.
struct WakeGraph {
  std::vector<std::vector<int>> sources;
  std::vector<int> order;
};
absl::StatusOr<WakeGraph> DetectWakeInterference(const CaseSpec& spec,
                                                 const std::vector<RotorControls>& controls,
                                                 InterferenceKind kind);

// The converged state of a source rotor, as its wake needs it.
struct WakeSource {
  Eigen::Vector3d hub = Eigen::Vector3d::Zero();          // wind frame, m
  Eigen::Vector3d shaft_axis = Eigen::Vector3d::UnitY();  // unit, wind frame
  Eigen::Vector3d inplane = Eigen::Vector3d::UnitZ();     // unit, the +mu direction in the disk
  double radius_m = 1;
  double mu = 0;              // advance ratio (signed, along `inplane`)
  double lambda = 0;          // mean total inflow ratio at the disk
  double lambda_induced = 0;  // mean induced inflow ratio (own induced velocity / Omega R)
  double tip_speed_m_s = 1;
};

// Footprint of a source's wake on a receiver's disk plane.
struct WakeFootprint {
  bool present = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // wind frame, m, in the receiver plane
  double radius_m = 0;                                 // r_w
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // induced velocity inside, m/s, wind frame
  // Linear variation inside: at point p the velocity is
  // velocity + velocity_gradient * ((p - center) . gradient_dir); zero for a
  // uniform footprint.
  Eigen::Vector3d gradient_dir = Eigen::Vector3d::UnitZ();      // unit, in the receiver plane
  Eigen::Vector3d velocity_gradient = Eigen::Vector3d::Zero();  // m/s per m, wind frame
};
// kFullyDeveloped: v_w = 2 v_i, r_w = R / sqrt(2). kDeveloping: with d the
// axial distance between the disks, v_w = v_i (1 + d / sqrt(d^2 + R^2)) (on
// the axis of a semi-infinite uniform vortex cylinder) and r_w = R sqrt(v_i / v_w)
// (mass conservation). The tube axis runs from the source hub along
// -lambda s + mu t (skew angle chi = atan2(mu, lambda)); no footprint when
// lambda <= 0 or the receiver plane is not downstream.
WakeFootprint ComputeWakeFootprint(const WakeSource& source, const Eigen::Vector3d& receiver_hub,
                                   const Eigen::Vector3d& receiver_axis, WakeModel model);

// Coleman's skewed semi-infinite vortex cylinder (Coleman, Feingold &
// Stempin, NACA WR L-126, 1945), the wake of a rotor of radius R = 1: rings
// of radius 1 parallel to the disk, stacked from the disk along the wake
// direction at skew angle chi from the shaft (0 hover, pi/2 a wake in the disk
// plane), unit circulation per unit length along that direction. Lengths in
// radii. Normal velocity (positive along -shaft, downwash) at a point h > 0
// above the disk plane, x lateral and z along the wake's in-plane direction
// from the axis. Gauss-Legendre quadrature over the rings, each ring's field
// from complete elliptic integrals. In hover on the axis:
// (1 - h / sqrt(h^2 + 1)) / 2.
double SkewedCylinderNormalVelocity(double h, double x, double z, double chi_rad);

// Mean of that normal velocity over the disk of radius 1 centred on the
// axis a height h > 0 above the disk (the rings' flux through it, from the
// Stokes stream function of a ring, integrated over the rings). It does not
// depend on the skew (tests/aero/interference_test.cc: a Biot-Savart ring
// sum at 60 and 85 deg); 1/2 as h -> 0, 1/(4 h^2) far away. Only the
// fore-aft distribution changes with skew. Computed once per h and kept
// (process-wide).
double CylinderDiskMeanVelocity(double h);

// Fore-aft gradient of that normal velocity over the disk at height h > 0,
// per radius and per unit strength: the least-squares slope along the
// wake's in-plane direction through the points z = +-0.35, +-0.7 of the
// diameter x = 0 (sum z v / sum z^2). Zero in hover, growing with skew
// (more downwash downstream). Tabulated per h at 2 deg of skew on first use
// (kept process-wide, as the disk mean) and interpolated linearly.
double CylinderForeAftGradient(double h, double chi_rad);

// InterferenceKind::kMutual: what a receiver rotor (in `source`'s wake, so
// below it) induces at the source's own disk. `lower` is the receiver's state,
// `upper_hub` / `upper_axis` the source's disk. The receiver's wake is a
// semi-infinite vortex cylinder starting at its disk, of the strength that
// gives its mean induced velocity v_i at its own disk; over its radius around
// its axis a distance d upstream, the footprint carries the cylinder's mean
// normal velocity there, v_i 2 CylinderDiskMeanVelocity(d / R), and the
// fore-aft gradient of the skewed wake, v_i 2 CylinderForeAftGradient(d / R,
// chi) / R along the wake's in-plane direction (skew chi = atan2(|mu|,
// lambda), lambda clamped at 0).
WakeFootprint ComputeUpstreamFootprint(const WakeSource& lower, const Eigen::Vector3d& upper_hub,
                                       const Eigen::Vector3d& upper_axis);

// Share of an element at distance `distance_m` from the footprint centre that
// lies inside the footprint: a linear ramp of width `width_m` across the
// boundary (the exact area share of a radial element straddling a concentric
// circle), in [0, 1].
double WakeCoverage(double distance_m, double radius_m, double width_m);

}  // namespace rotortrim::aero
