// What a case asks the trim to do, as given in a case file or on the wire:
// its controls (free, frozen or linked), its load targets, its tolerances,
// and each layer's own tolerances and warm start. One validator
// (ResolveTrimProblem) holds every rule over them for both forms and
// resolves the linked controls into the model's slots, once; the case-file
// parser reports its errors at FILE:LINE and the case-file key, the
// converter of the wire form at the wire field (TrimPath says where).
//
// Values are in the units of the interface: control angles in degrees,
// loads and tolerances as coefficients (docs/conventions.md).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rotortrim::core {

// The six load coefficients (wind frame), in the order of load vectors.
inline constexpr std::array<const char*, 6> kLoadNames = {"CFX", "CFY", "CFZ", "CMX", "CMY", "CMZ"};
inline constexpr int kForceLoads = 3;  // CFX, CFY, CFZ; then the moments
// Each rotor's control variables, in the order of slot vectors (rotor-major).
inline constexpr std::array<const char*, 4> kControlVarNames = {"shaft", "theta0", "theta1c",
                                                                "theta1s"};
inline constexpr int kVarsPerRotor = 4;
// A control's value or start, degrees, lies within +- this.
inline constexpr double kMaxControlDeg = 90;
// The case's tolerances where it gives none (absolute, coefficients).
inline constexpr double kDefaultForceTolerance = 1e-6;
inline constexpr double kDefaultMomentTolerance = 1e-7;

struct GivenControl {
  // "ROTOR.VAR" (its own slot) or a linked control's name (no '.').
  std::string name;
  double init_deg = 0;  // the start, or the value of a frozen control
  bool frozen = false;
  std::vector<std::string> drives;  // a linked control's ROTOR.VAR, in order
};

struct GivenTarget {
  std::string rotor;  // empty: the total load; otherwise that rotor's share
  std::string load;   // one of kLoadNames
  double value = 0;
};

struct GivenTolerance {
  std::optional<double> force;   // absolute, on CFX, CFY, CFZ
  std::optional<double> moment;  // absolute, on CMX, CMY, CMZ
};

// A layer's part of the trim problem (its other settings: core/layer_settings.h).
struct GivenLayerTrim {
  // The layer's `jacobian` setting, already checked by its catalogue rule
  // ("fd", "broyden", "lower-layer"; empty: "fd").
  std::string jacobian;
  GivenTolerance tolerance;  // given: replaces the case's
  // Warm start from a neighbouring trim (wire only): one shift per free
  // control, deg, and the first Jacobian (targets x free controls,
  // row-major, per deg).
  std::vector<double> start_shift_deg;
  std::vector<double> initial_jacobian_per_deg;
};

struct GivenTrimProblem {
  std::vector<std::string> rotors;  // the case's rotor names, in order
  std::vector<GivenControl> controls;
  std::vector<GivenTarget> targets;
  GivenTolerance tolerance;
  std::vector<GivenLayerTrim> layers;
};

// Every rule of the validator; each error names one (tests break each once).
enum class TrimRule {
  kControlNameEmpty,
  kControlGivenTwice,
  kLinkedControlName,    // a linked control's name is a plain name
  kControlSlot,          // ROTOR.VAR names a rotor of the case and a variable
  kControlAngle,         // finite, within +-kMaxControlDeg
  kLinkedDrivesNothing,  // a linked control drives at least one slot
  kOnlyLinkedDrives,     // a ROTOR.VAR control drives nothing else
  kDrivenSlot,           // each driven name is ROTOR.VAR of the case
  kDrivenTwice,          // by the same linked control
  kDrivenByTwo,          // by two linked controls
  kDrivenAndListed,      // driven, and also given as its own control
  kNoFreeControl,
  kNoTarget,
  kTargetLoad,   // one of kLoadNames
  kTargetRotor,  // a rotor of the case
  kTargetGivenTwice,
  kTargetValue,  // finite
  kMoreTargetsThanFree,
  kTolerance,             // the case's: > 0
  kLayerTolerance,        // a layer's: > 0
  kStartShiftOnFirst,     // the first layer starts from the controls
  kStartShiftCount,       // one per free control
  kStartShiftValue,       // finite
  kInitialJacobianFd,     // only with broyden or lower-layer
  kInitialJacobianCount,  // targets x free controls
  kInitialJacobianValue,  // finite
  kCount_,
};

// Where a rule is broken.
enum class TrimPart { kControls, kTargets, kTolerance, kLayers };
enum class TrimMember {
  kNone,
  kName,    // a control's name; a target's (ROTOR.)LOAD name
  kInit,    // a control's start or value
  kDrives,  // a linked control's list
  kLoad,    // a target's load
  kRotor,   // a target's rotor
  kValue,   // a target's value
  kForce,   // a tolerance's force (kLayers: the layer's tolerance)
  kMoment,  // a tolerance's moment (kLayers: the layer's tolerance)
  kStartShift,
  kInitialJacobian,
};
struct TrimPath {
  TrimPart part = TrimPart::kControls;
  int index = -1;  // the control, target or layer (given order); -1: the part
  TrimMember member = TrimMember::kNone;
  int item = -1;  // an entry of the member's list (drives, start shift); -1: the member
};

struct TrimError {
  TrimRule rule;
  TrimPath path;
  std::string message;  // what is wrong, without where ("unknown rotor 'tail'")
  // The other control a rule between two names (kDrivenByTwo,
  // kDrivenAndListed), given order; the adapters append where it is.
  int other_control = -1;
};

// A control as the trim engine sees it.
struct ResolvedControl {
  std::string name;        // "ROTOR.VAR" or the linked control's
  std::vector<int> slots;  // rotor * kVarsPerRotor + var; non-empty, distinct
  double init_deg = 0;
  bool frozen = true;
  bool linked = false;
};
struct ResolvedTarget {
  int load = 0;    // index into kLoadNames
  int rotor = -1;  // -1: the total
  double value = 0;
  double tolerance = 0;  // the case's, for its kind of load
};
struct ResolvedLayerTrim {
  // One per target (target order) when the layer gives a tolerance; empty:
  // the targets' own.
  std::vector<double> tolerances;
};
struct ResolvedTrimProblem {
  // Slot order (rotor, then shaft, theta0, theta1c, theta1s): each slot on
  // its own (frozen at 0 unless given) or the linked control that drives it,
  // placed at its first slot.
  std::vector<ResolvedControl> controls;
  int free_controls = 0;
  std::vector<ResolvedTarget> targets;  // given order
  double force_tolerance = kDefaultForceTolerance;
  double moment_tolerance = kDefaultMomentTolerance;
  std::vector<ResolvedLayerTrim> layers;
};

// Checks every rule (in the order controls, targets, tolerances, layers) and
// resolves the problem into *out; the first broken rule, or nullopt.
std::optional<TrimError> ResolveTrimProblem(const GivenTrimProblem& given,
                                            ResolvedTrimProblem* out);

// The slot (rotor * kVarsPerRotor + var) of "ROTOR.VAR" among `rotors`;
// nullopt with *why set when there is none.
std::optional<int> SlotOfControlName(const std::vector<std::string>& rotors, std::string_view name,
                                     std::string* why);

// "ROTOR.VAR" of a slot.
std::string SlotName(const std::vector<std::string>& rotors, int slot);

}  // namespace rotortrim::core
