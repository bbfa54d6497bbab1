// Runs a whole trim job: the layers of a TrimSpec in order, each a Newton
// solve on the free controls starting from the previous layer's answer.
// Pure: the caller supplies the evaluator (which in trimd dispatches to
// workers) and receives progress through callbacks.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/trim/newton.h"
#include "server/trim/trim_spec.h"

namespace rotortrim::trim {

using Loads6 = std::array<double, 6>;  // CFX CFY CFZ CMX CMY CMZ

// One evaluation request and its place in the Newton batch.
struct PointRequest {
  // What the model evaluates: one value per (rotor, variable) slot,
  // spec.rotors() x 4 entries indexed by ControlSlot::SlotIndex(), radians.
  // Slots that no control drives are 0.
  std::vector<double> slots_rad;
  // The same point as one value per ControlDef of the spec, in spec order,
  // radians (for records).
  std::vector<double> controls_rad;
  int point = 0;  // 0 base, k perturbation of free control k-1
};

// Loads of one evaluated point: the total and each rotor's contribution (case
// rotor order, same normalization). `rotors` is either empty or has one entry
// per rotor; it must be filled when a target names a rotor.
struct PointLoads {
  Loads6 total{};
  std::vector<Loads6> rotors;
};

// Evaluates a batch for layer `layer` (0-based); returns the loads per point,
// in order. Concurrency is the evaluator's business.
using LayerEvaluator = std::function<absl::StatusOr<std::vector<PointLoads>>(
    int layer, int iteration, const std::vector<PointRequest>& batch)>;

struct LayerOutcome {
  std::string model;
  LayerJacobian jacobian = LayerJacobian::kFiniteDifference;  // as asked by the layer
  NewtonSummary newton;
  double wall_seconds = 0;
};

struct TrimSummary {
  bool converged = false;
  Termination termination = Termination::kMaxIterations;
  std::string message;
  std::vector<double> controls_rad;  // one per ControlDef, final
  std::vector<double> slots_rad;     // per slot, final
  Loads6 loads{};                    // total at the final controls
  std::vector<Loads6> rotor_loads;   // per rotor at the final controls (empty if not returned)
  std::vector<double> residuals;     // target - computed, target order
  std::vector<LayerOutcome> layers;  // layers run (a failed layer ends the job)
  int evaluations = 0;
};

struct IterationEvent {
  int layer = 0;
  const IterationRecord* record = nullptr;
  std::vector<double> controls_rad;  // one per ControlDef at the record's x
  std::vector<double> slots_rad;     // per slot at the record's x
  Loads6 loads{};                    // total at the record's x
  std::vector<Loads6> rotor_loads;   // per rotor at the record's x (empty if not returned)
};

struct TrimCallbacks {
  std::function<void(const IterationEvent&)> on_iteration;
  std::function<void(int layer, const LayerOutcome&)> on_layer;
  std::function<bool()> is_cancelled;
};

// Indices (into spec.controls) of the free controls, in order.
std::vector<int> FreeControls(const TrimSpec& spec);

// The initial value of every control, spec order.
std::vector<double> InitialControls(const TrimSpec& spec);

// The slot vector (spec.rotors() x 4, SlotIndex order) of control values given
// one per ControlDef: each control's value goes to every slot it drives.
std::vector<double> SlotsFromControls(const TrimSpec& spec,
                                      const std::vector<double>& controls_rad);

// The name of a target for messages: "CFY" for a total, "upper.CMY" for a
// rotor's share.
std::string TargetName(const TrimSpec& spec, const TargetDef& t);

// Checks the structure of a spec: at least one rotor; every control has at least one
// slot, in range, and no slot is driven twice; targets name loads and rotors
// in range; at least one free control and one layer. InvalidArgument naming
// the field (e.g. "controls[2].slots[1]: ...").
absl::Status ValidateTrimSpec(const TrimSpec& spec);

// Validates the spec (ValidateTrimSpec) and runs its layers in order.
absl::StatusOr<TrimSummary> RunTrim(const TrimSpec& spec, const LayerEvaluator& evaluate,
                                    const TrimCallbacks& callbacks = {});

}  // namespace rotortrim::trim
