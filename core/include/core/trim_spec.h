// What a validated case asks the trim to do, as the trim engine takes it:
// the controls (free or frozen, each driving its slots), the load targets
// with their tolerances and each layer's Newton settings. Radians and load
// coefficients (the problem as given, in degrees, and its rules:
// core/trim_problem.h).
#pragma once

#include <array>
#include <numbers>
#include <string>
#include <vector>

#include "core/layer_settings.h"
#include "core/trim_problem.h"

namespace rotortrim::core {

// Index of a load in the six-coefficient vector (wind frame; kLoadNames).
enum LoadIndex : int { kCFX = 0, kCFY, kCFZ, kCMX, kCMY, kCMZ };
// Per-rotor control variables, in the order used for slot vectors
// (kControlVarNames).
enum ControlVar : int { kShaft = 0, kTheta0, kTheta1c, kTheta1s };

// One (rotor, variable) input of the aerodynamic model. Its place in a slot
// vector (rotors x 4 variables, rotor-major) is SlotIndex().
struct ControlSlot {
  int rotor = 0;  // index into the case's rotors
  ControlVar var = kTheta0;
  int SlotIndex() const { return rotor * kVarsPerRotor + var; }
  friend bool operator==(const ControlSlot&, const ControlSlot&) = default;
};

// A trim control: a value (radians) that drives one or more slots. A plain
// control "ROTOR.VAR" drives its own slot; a linked control (a name without
// '.', e.g. "shaft") drives several slots with the same value.
struct ControlDef {
  std::string name;                // "ROTOR.VAR" or a link name
  std::vector<ControlSlot> slots;  // non-empty, distinct
  double initial_rad = 0;          // start value, or the fixed value when frozen
  bool frozen = false;
};

// A load target: one of the six coefficients of the total (rotor = -1) or of
// one rotor's contribution (rotor = its index; same normalization as the total).
struct TargetDef {
  LoadIndex load = kCFY;
  int rotor = -1;        // -1: total; otherwise index into the case's rotors
  double value = 0;      // coefficient
  double tolerance = 0;  // absolute, > 0
};

// Where a layer's Newton steps get their Jacobian (docs/architecture.md,
// "Jacobian policies").
enum class LayerJacobian {
  kFiniteDifference,  // "fd": N + 1 evaluations every iteration
  kBroyden,           // "broyden": forward differences once, then rank-one updates
  kLowerLayer,        // "lower-layer": the previous layer's last Jacobian, then updates
};
inline constexpr std::array<const char*, 3> kLayerJacobianNames = {"fd", "broyden", "lower-layer"};

// One layer: the model a worker runs and the Newton settings for it.
struct LayerSpec {
  std::string model;  // "actuator", "unsteady", "analytic"
  // Defaults: the layer settings catalogue's (core/layer_settings.h).
  int max_iterations = static_cast<int>(kMaxIterations.default_value);
  double jacobian_step_rad = kJacobianStep.default_value * (std::numbers::pi / 180.0);
  double step_limit_rad = kStepLimit.default_value * (std::numbers::pi / 180.0);
  LayerJacobian jacobian = LayerJacobian::kFiniteDifference;
  // broyden / lower-layer: recompute the Jacobian by forward differences when
  // an update fails to reduce the residual (NewtonOptions::refresh_on_stall).
  bool jacobian_refresh = true;
  // This layer's absolute tolerance per target (target order); empty: the
  // targets' own TargetDef::tolerance.
  std::vector<double> tolerances;
  // Warm start (e.g. from the previous point of a sweep). Added to the
  // previous layer's answer to give this layer's start: one per free control
  // (FreeControls order), rad; empty: start at the previous layer's answer.
  // Not allowed on the first layer.
  std::vector<double> start_shift_rad;
  // broyden / lower-layer: the first Jacobian (row-major, targets x free
  // controls, coefficient per rad), instead of forward differences or the
  // previous layer's; empty: none.
  std::vector<double> initial_jacobian;
  // broyden after another layer: place the first Jacobian's points on the
  // staircase to the step the previous layer's Jacobian predicts
  // (NewtonOptions::step_predictor) instead of forward differences around
  // the start. False: forward differences (for comparisons).
  bool path_simplex = true;
};

struct TrimSpec {
  std::vector<std::string> rotor_names;  // case order; slot vectors have rotors() x 4 entries
  std::vector<ControlDef> controls;      // free and frozen; each slot driven by at most one
  std::vector<TargetDef> targets;
  std::vector<LayerSpec> layers;

  int rotors() const { return static_cast<int>(rotor_names.size()); }
};

}  // namespace rotortrim::core
