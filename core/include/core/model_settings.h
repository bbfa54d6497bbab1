// Each model's settings, typed, as the model takes them (SI, radians): a
// validated layer's model settings are one of ModelSettings. Defaults are the
// layer settings catalogue's (core/layer_settings.h); the settings a case
// gives, in the interface's units, and their rules are there too.
#pragma once

#include <map>
#include <numbers>
#include <string>
#include <variant>

#include "core/layer_settings.h"

namespace rotortrim::core {

// --- actuator (docs/actuator_model.md) --------------------------------------

enum class InflowKind {
  kUniform,  // Glauert momentum, uniform over the disk
  kLinear,   // Glauert mean + Drees first-harmonic distribution
  kBemt,     // annulus blade-element momentum with Prandtl tip and root loss
  // Glauert mean + first harmonics driven by the rotor's own thrust and
  // aerodynamic roll and pitch moments (static Pitt-Peters, Peters-HaQuang
  // L matrix): the inflow answers the moments a rigid rotor makes
  kPittPeters,
};

// Rotor-on-rotor wake interference (docs/actuator_model.md, "Interference").
enum class InterferenceKind {
  kAuto,    // detected from hub positions and shaft axes (coaxial stacks)
  kNone,    // every rotor isolated
  kMutual,  // as kAuto, and a rotor in a wake also induces inflow at its source's disk
            // (vortex cylinder upstream of it); the rotors are solved in turn until
            // their mean induced inflows agree (outer iteration)
};

// Blade-tip loss of the uniform, linear and Pitt-Peters inflow models (docs/
// actuator_model.md, "Tip loss"). BEMT carries Prandtl's loss per annulus.
enum class TipLoss {
  kNone,     // every element lifts up to the tip
  kPrandtl,  // lift only inboard of x = B, B = 1 - sqrt(2 |C_T|) / N_b (Prandtl's
             // factor in its closed form; C_T the rotor's own), and the momentum
             // balance over the effective disk pi (B R)^2: lambda_i = C_T /
             // (2 B^2 sqrt(mu^2 + lambda^2)), in hover sqrt(C_T / 2) / B;
             // drag up to the tip
};

// Velocity of an upper rotor's wake where it meets a lower rotor.
enum class WakeModel {
  kFullyDeveloped,  // 2 v_i inside r < R / sqrt(2) (ideal vena contracta)
  kDeveloping,      // v_i (1 + d / sqrt(d^2 + R^2)) inside the radius that conserves mass
};

struct ActuatorOptions {
  InflowKind inflow = InflowKind::kUniform;
  InterferenceKind interference = InterferenceKind::kAuto;
  WakeModel wake = WakeModel::kFullyDeveloped;
  TipLoss tip_loss = TipLoss::kNone;  // kPrandtl needs kUniform, kLinear or kPittPeters inflow
  bool sectional_loads = false;       // fill RotorResult.sectional
  int radial = static_cast<int>(kRadial.default_value);        // per rotor, >= 1
  int azimuthal = static_cast<int>(kAzimuthal.default_value);  // per rotor, >= 4
  // Per-rotor solve (docs/actuator_model.md): Newton on the inflow ratios and
  // (articulated rotors) the flap angles at the azimuth stations; one
  // iteration = one blade-element sweep of the rotor.
  int max_inflow_iterations = 200;   // sweeps per rotor, >= 1
  double inflow_tolerance = 1e-8;    // on lambda: converged when the next step is smaller, > 0
  double inflow_relaxation = 0.5;    // relaxed fixed-point fallback steps, in (0, 1]
  double flap_tolerance_rad = 1e-8;  // on beta: converged when the next step is smaller, > 0
};

// --- unsteady (docs/unsteady_model.md) --------------------------------------

// Vortex core model of the wake filaments (docs/unsteady_model.md, "Core").
enum class VortexCore {
  kVatistas,   // Vatistas n = 2: v = Gamma h / (2 pi sqrt(rc^4 + h^4))
  kLambOseen,  // Lamb-Oseen: v = Gamma / (2 pi h) (1 - exp(-1.25643 h^2 / rc^2))
};

// Where the span nodes (panel edges) of a blade sit (docs/unsteady_model.md,
// "Blades"): kUniform, equal panels; kCosine, full-cosine spacing
// x_k = x0 + (1 - x0) (1 - cos(pi k / N)) / 2, panels clustered at the tip
// and at the root cutout (both carry a rolled-up vortex).
enum class SpanSpacing { kUniform, kCosine };

// Options of the unsteady model. Defaults are the documented defaults.
struct UnsteadyOptions {
  // Azimuth step of the reference rotor, radians, in (0, pi/4]; the time step
  // is dt = dpsi / Omega_ref for all rotors. 2 pi / dpsi is rounded to an
  // integer number of steps per revolution (the step actually used is
  // 2 pi / steps).
  double dpsi = kDpsi.default_value * std::numbers::pi / 180.0;
  // Bound-vortex panels per blade over root_cutout..tip, >= 1.
  int span_panels = static_cast<int>(kSpanPanels.default_value);
  // Spacing of their edges (MakeSpanStations); kUniform is the default.
  SpanSpacing span_spacing = SpanSpacing::kUniform;
  // Wake kept for this many reference-rotor revolutions, >= 1.
  int wake_revolutions = static_cast<int>(kWakeRevolutions.default_value);
  // March at most this many revolutions, >= 1.
  int max_revolutions = static_cast<int>(kMaxRevolutions.default_value);
  // A march that ends at max_revolutions without becoming periodic returns
  // the mean of its last average_revolutions revolutions (>= 1; at most the
  // revolutions marched; 1: the last revolution).
  int average_revolutions = static_cast<int>(kAverageRevolutions.default_value);
  // On the relative change of revolution-averaged loads, > 0.
  double periodic_tolerance = kPeriodicTolerance.default_value;
  // The march does not stop on periodicity before this many revolutions
  // (>= 1; capped by max_revolutions).
  int min_revolutions = 1;
  VortexCore core = VortexCore::kVatistas;
  // Wake age (reference-rotor revolutions, > 0) up to which wake nodes move
  // freely; older nodes keep the velocity they had at that age (the tail is
  // convected rigidly). >= wake_revolutions: the whole wake is free.
  double free_wake_revolutions = 1e9;
  // Far wake (docs/unsteady_model.md, "Far wake"): revolutions, in [0, 1000],
  // of prescribed helices continuing each blade's root and tip vortex
  // beyond the wake_revolutions of free wake; 0 truncates the wake there.
  // Added once the wake has its full length, if its last revolution is
  // rolled up (near_wake_angle below 2 pi (wake_revolutions - 1)).
  double far_wake_revolutions =
      kFarWake.default_value != 0 ? kFarWakeRevolutions.default_value : 0.0;
  // Where the rolled-up root and tip vortices (wake older than
  // near_wake_angle) sit: false, at the root and tip span nodes; true, at
  // the nodes nearest the centroids of the trailed vorticity inboard and
  // outboard of the peak circulation (Betz; docs/unsteady_model.md, "Wake").
  bool rollup_at_centroids = kRollupAtCentroids.default_value != 0;
  // Wake age (reference-rotor azimuth, radians, > 0) over which the wake is
  // the full lattice of trailed and shed filaments; older wake is rolled up
  // into a tip and a root vortex per blade (docs/unsteady_model.md, "Wake").
  // Rounded to whole steps, at least one; >= 2 pi wake_revolutions keeps the
  // whole wake as a sheet.
  double near_wake_angle = 30.0 * std::numbers::pi / 180.0;
  // Initial core radius r_0 of every filament, in chords of the blade at
  // 0.75 R, > 0; the core grows with age (Squire):
  //   r_c^2 = r_0^2 + 4 alpha delta nu t,  alpha = 1.25643.
  double core_radius_chords = kCoreRadius.default_value;
  // Initial core radius of the rolled-up tip and root vortices (wake older
  // than near_wake_angle), in chords at 0.75 R, > 0; same Squire growth.
  double rollup_core_radius_chords = 0.5;
  // The blade's own first trailed segments at its own collocation points get
  // a core of a quarter panel (wider where the sheet passes nearer than half
  // a panel; blended back to the filament core in reverse flow and in stall)
  // instead of the filament core, so that the tip relief does not depend on
  // the panel width (docs/unsteady_model.md, "Core"). false: the filament
  // core (model revision 4).
  bool panel_core_at_own_blade = true;
  double core_delta = 50.0;                  // Squire's turbulent-viscosity factor delta, >= 1
  double kinematic_viscosity_m2_s = 1.5e-5;  // nu, air, > 0
  // Circulation iteration per time step: relaxed Newton on
  // Gamma = 1/2 U c Cl(alpha_eff(Gamma), M) (step times circulation_relaxation,
  // halved while it does not reduce the residual) until
  // max |Gamma - 1/2 U c Cl| <= circulation_tolerance * Omega R c_75 (own rotor).
  // When Newton stops reducing the residual (8 iterations without a new best,
  // a panel cycling at a kink of the table near C_l,max) or hits
  // max_circulation_iterations, nonlinear Gauss-Seidel sweeps (each panel's
  // own equation solved by bracketing) continue from the best iterate, up to
  // max_circulation_iterations sweeps (docs/unsteady_model.md).
  double circulation_relaxation = 1.0;   // in (0, 1]
  double circulation_tolerance = 1e-6;   // > 0
  int max_circulation_iterations = 200;  // >= 1
};

// --- external (docs/external_solvers.md) ------------------------------------

struct ExternalSettings {
  std::string solver;                           // the name the workers registered
  std::map<std::string, std::string> settings;  // passed to the solver as texts
};

// --- analytic (the test model; wire only) -----------------------------------

struct AnalyticTestSettings {
  int delay_ms = 0;   // each evaluation waits this long first
  std::string error;  // non-empty: each evaluation fails with this message
};

// A layer's model settings: the one of its model.
using ModelSettings =
    std::variant<ActuatorOptions, UnsteadyOptions, ExternalSettings, AnalyticTestSettings>;

}  // namespace rotortrim::core
