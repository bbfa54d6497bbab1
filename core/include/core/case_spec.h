// A validated case's physics, as the aerodynamic models take it: flight
// condition, rotors, reference; the controls and load coefficients they
// exchange with the trim. Pure data, SI units, angles in radians (the case as
// given, in the interface's units, and its rules: core/case.h). Frames and
// signs: docs/conventions.md (wind frame X starboard, Y up, Z aft).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace rotortrim::core {

// A quantity along the span: constant, or tabulated against r/R and linearly
// interpolated (held constant beyond the ends).
struct RadialDistribution {
  std::vector<double> r_over_r;  // strictly increasing, in [0, 1]
  std::vector<double> value;     // same length; constant if size 1
  double At(double r_over_r_query) const;
  static RadialDistribution Constant(double v) { return {{0.0}, {v}}; }
};

// 2-D section aerodynamics source.
struct AirfoilSpec {
  enum class Kind { kLinear, kBuiltin, kC81File };
  Kind kind = Kind::kLinear;
  double lift_slope_per_rad = 5.73;  // kLinear only
  double cd0 = 0.0;                  // kLinear only
  std::string name;                  // kBuiltin: e.g. "naca0012"; kC81File: path
};

enum class Rotation { kCcw, kCw };  // seen from above (+Y)

// An airfoil from r/R = r_over_r outwards: between two stations the section
// coefficients are blended linearly in r/R; inboard of the first station the
// first airfoil applies, outboard of the last the last one.
struct AirfoilStation {
  double r_over_r = 0.0;  // in [0, 1], strictly increasing along the list
  AirfoilSpec airfoil;
};

// Blade flap degree of freedom (docs/actuator_model.md, "Flapping").
enum class FlapModel {
  kRigid,        // hingeless, no flapping: beta = 0, hub moments carried by the blades
  kArticulated,  // flap hinge at hinge_offset * R, periodic flap response solved
};

struct RotorSpec {
  std::string name;
  int blades = 2;
  double radius_m = 1.0;
  double root_cutout = 0.0;  // r/R where the lifting span starts
  RadialDistribution chord_m = RadialDistribution::Constant(0.1);
  // Twist in radians relative to the root value: either a linear twist
  // (twist_linear_rad, tip minus root, used when twist_table is empty) or a
  // table of twist angle against r/R. "Root" is the rotation axis (r/R = 0):
  // TwistAt(x) = twist_linear_rad * x, so theta0 is the pitch extrapolated to
  // the axis (docs/conventions.md). With a table, twist_linear_rad must be 0.
  double twist_linear_rad = 0.0;
  RadialDistribution twist_table_rad;  // empty r_over_r: use linear
  AirfoilSpec airfoil;                 // used when airfoil_stations is empty
  // Spanwise airfoils; non-empty: replaces `airfoil`.
  std::vector<AirfoilStation> airfoil_stations;
  double omega_rad_s = 100.0;  // rotational speed magnitude, rad/s
  Rotation rotation = Rotation::kCcw;
  std::array<double, 3> hub_m{0.0, 0.0, 0.0};  // wind frame, m
  FlapModel flap = FlapModel::kRigid;
  // Articulated only. Hinge offset e/R in [0, root_cutout] (the lifting span
  // lies outboard of the hinge). Lock number gamma = rho a c R^4 / I_beta > 0
  // with I_beta the flap inertia about the hinge, rho = flight density, c the
  // chord at 0.75 R and a the section lift slope at 0.75 R (alpha = 0, Mach of
  // 0.75 Omega R); the blade mass is taken as uniform along e R..R.
  double hinge_offset = 0.0;
  double lock_number = 0.0;

  double TipSpeed() const { return omega_rad_s * radius_m; }
  double TwistAt(double r_over_r) const;
};

struct FlightSpec {
  double speed_m_s = 0.0;  // freestream along +Z
  double density_kg_m3 = 1.225;
  double speed_of_sound_m_s = 340.3;
};

struct ReferenceSpec {
  int rotor_index = 0;                           // normalization rotor
  std::array<double, 3> point_m{0.0, 0.0, 0.0};  // moment reference, wind frame
};

struct CaseSpec {
  std::string name;
  FlightSpec flight;
  ReferenceSpec reference;
  std::vector<RotorSpec> rotors;
};

// Per-rotor control inputs, radians.
struct RotorControls {
  double shaft = 0.0;    // + tilts the disk forward (thrust gains -Z)
  double theta0 = 0.0;   // collective
  double theta1c = 0.0;  // lateral... coefficient of cos(psi)
  double theta1s = 0.0;  // coefficient of sin(psi)
};

// Six load coefficients in the wind frame about the reference point:
// forces / (rho pi R^2 (Omega R)^2), moments / (rho pi R^2 (Omega R)^2 R)
// with R, Omega R of the reference rotor.
struct Coefficients {
  double cfx = 0, cfy = 0, cfz = 0, cmx = 0, cmy = 0, cmz = 0;
  std::array<double, 6> AsArray() const { return {cfx, cfy, cfz, cmx, cmy, cmz}; }
  static Coefficients FromArray(const std::array<double, 6>& a) {
    return {a[0], a[1], a[2], a[3], a[4], a[5]};
  }
};

}  // namespace rotortrim::core
