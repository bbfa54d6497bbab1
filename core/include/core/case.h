// A whole case, as given (GivenCase) and validated (Case). As given in a case
// file or on the wire: the flight condition,
// the rotors, the reference, the layers and the trim problem, composed from
// the given forms of their parts. One validator (ValidateCase) checks every
// rule of a case: each part's own (core/case_settings.h,
// core/rotor_geometry.h, core/layer_settings.h, core/trim_problem.h) and the
// rules between parts and on sizes declared here. The case-file parser
// reports an error at FILE:LINE and the case-file key, the converter of the
// wire form at the wire field (CasePath says where).
//
// Values are in the units of the interface (SI, degrees).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/case_settings.h"
#include "core/case_spec.h"
#include "core/layer_settings.h"
#include "core/model_catalogue.h"
#include "core/model_settings.h"
#include "core/rotor_geometry.h"
#include "core/trim_problem.h"
#include "core/trim_spec.h"

namespace rotortrim::core {

// Size limits: a case past them is refused naming the limit (without them one
// case could take trimd or every worker past its memory, and again at every
// restart). Each is checked before the work that depends on it.
inline constexpr int kMaxRotors = 16;
inline constexpr int kMaxControls = kVarsPerRotor * kMaxRotors;  // every variable of every rotor
inline constexpr int kMaxTargets = 6 * (kMaxRotors + 1);         // every load, total and per rotor
inline constexpr int kMaxLayers = 8;
inline constexpr int kMaxTableEntries = 1000;  // a radial table's rows, airfoil stations
// actuator: radial x azimuthal elements of all rotors.
inline constexpr long long kMaxGridElements = kMaxLayerGridElements;
// actuator with sectional loads: the elements whose loads an evaluation returns.
inline constexpr long long kMaxSectionalElements = 250'000;
// unsteady: wake vortex elements kept (blades x (span panels + 1) x wake
// revolutions x steps per revolution, all rotors).
inline constexpr long long kMaxWakeElements = 250'000;

struct GivenRotor {
  GivenCaseSettings settings;  // its scalar settings, the name among them
  GivenRotorGeometry geometry;
};

struct GivenReference {
  std::optional<std::string> rotor;            // not given: the first rotor
  std::optional<std::vector<double>> point_m;  // not given: the reference rotor's hub
};

struct GivenExternal {
  std::string solver;                     // empty: not given
  std::vector<std::string> setting_keys;  // the keys of its `settings`, given order
};

struct GivenLayer {
  Model model = Model::kActuator;
  GivenSettings settings;  // the catalogue's settings it gives
  GivenExternal external;  // kExternal
};

struct GivenCase {
  GivenCaseSettings flight;
  std::vector<GivenRotor> rotors;
  GivenReference reference;
  std::vector<GivenLayer> layers;
  // Its `rotors` are the rotors' names (ValidateCase sets them).
  GivenTrimProblem trim;
};

// The rules declared here; each error names one (tests break each once). A
// part's own rules are reported with the part's umbrella rule, after kCount_.
enum class CaseRule {
  kNoRotor,
  kTooManyRotors,
  kTableEntries,  // a radial table's rows or the airfoil stations
  kDuplicateRotorName,
  kReferenceRotor,       // a rotor of the case
  kReferencePointCount,  // x, y, z
  kReferencePointValue,  // finite
  kNoLayer,
  kTooManyLayers,
  kTooManyControls,
  kTooManyTargets,
  kGridElements,       // actuator: radial x azimuthal x rotors
  kSectionalElements,  // actuator with sectional loads
  kWakeElements,       // unsteady
  kSolverMissing,      // an external layer names its solver
  kSolverName,
  kSolverSettingKey,  // non-empty
  kCount_,
  kFlightSetting,  // core::ValidateFlightSettings
  kRotorSetting,   // core::ValidateRotorSettings
  kRotorGeometry,  // core::ValidateRotorGeometry
  kLayerSetting,   // core::ValidateLayerSettings
  kTrimProblem,    // core::ResolveTrimProblem
};

// Where a rule is broken.
enum class CasePart { kFlight, kRotors, kReference, kLayers, kTrim };
enum class CaseMember {
  kNone,
  kReferenceRotor,
  kReferencePoint,
  kSolver,          // a layer's external solver
  kSolverSettings,  // its settings map (item: the key, given order)
};
struct CasePath {
  CasePart part = CasePart::kFlight;
  int index = -1;  // the rotor or layer; -1: the part
  // At most one of these says where within it.
  const CaseSetting* setting = nullptr;         // kFlight, kRotors: a scalar setting
  std::optional<GeometryPath> geometry;         // kRotors: a structured value
  const LayerSetting* layer_setting = nullptr;  // kLayers
  std::optional<TrimPath> trim;                 // kTrim
  CaseMember member = CaseMember::kNone;        // kReference, kLayers
  int item = -1;  // an entry of the member (a coordinate, a key); -1: the member
};

struct CaseError {
  CaseRule rule;
  CasePath path;
  std::string message;  // what is wrong, without where ("unknown rotor 'tail'")
  // A rule between two entries: the other rotor (kDuplicateRotorName, the
  // first with the name) or control (kTrimProblem), given order; the
  // adapters append where it is.
  int other = -1;
};

struct ValidatedCase {
  int reference_rotor = 0;  // index into the rotors
  ResolvedTrimProblem trim;
};

// A validated case, typed as the models and the trim engine take it (SI,
// radians): its physics, its trim problem and each layer as its Newton
// settings (trim.layers[i]) and its model's settings (models[i]). Built from
// the wire once ValidateCase holds (convert::ValidateRequest).
struct Case {
  CaseSpec case_spec;  // flight, reference, rotors
  TrimSpec trim;       // controls, targets and their tolerances, each layer's Newton settings
  std::vector<ModelSettings> models;  // each layer's model settings, layer order
};

// The docs' table of the size limits (docs/case_file.md, "Limits"), in
// Markdown.
std::string CaseLimitsTable();

// The rules of the case's physics alone (flight, rotors, reference): what an
// evaluation of a case needs. The first broken rule, or nullopt; *reference_rotor
// (may be null) is set when they hold.
std::optional<CaseError> ValidateCasePhysics(const GivenCase& c, int* reference_rotor);

// Every rule of the case, in the order sizes, flight, rotors, reference,
// layers, trim problem; resolves the trim problem into out->trim. The first
// broken rule, or nullopt.
std::optional<CaseError> ValidateCase(const GivenCase& c, ValidatedCase* out);

}  // namespace rotortrim::core
