// The settings of a trim layer, each declared once: its case-file key, its
// field in the wire message (rotortrim.v1.Layer), unit, default, rule, which
// models take it, whether it changes what an evaluation computes, and its
// documentation. The case-file parser, the converter of the wire form, the
// defaults trimd writes out, the content key of an evaluation and the table
// in docs/case_file.md ("layers") are all read from here; a test checks the
// table against this catalogue.
//
// Values are in the units of the interface (degrees, seconds); the models
// convert them to SI radians.
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/model_catalogue.h"

namespace rotortrim::core {

enum class SettingKind {
  kNumber,   // a finite decimal
  kInteger,  // an integer
  kBool,     // true / false
  kChoice,   // one of `choices` (the first is the default)
  // Structured or free-form values (the model, a tolerance map, an external
  // solver's name and settings, the wire-only warm-start lists and the test
  // model's knobs): typed and checked by their adapters; the catalogue still
  // declares their key, field, models and documentation.
  kSpecial,
};

enum class SettingRole {
  kNewton,  // how the trim is solved: not part of an evaluation's content key
  kModel,   // what an evaluation computes: part of its content key
};

using ModelSet = unsigned;
constexpr ModelSet Only(Model m) { return 1u << static_cast<unsigned>(m); }
inline constexpr ModelSet kAllModels = Only(Model::kActuator) | Only(Model::kUnsteady) |
                                       Only(Model::kExternal) | Only(Model::kAnalytic);

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct LayerSetting {
  std::string_view key = {};    // case-file key; empty: on the wire only
  std::string_view field = {};  // path in rotortrim.v1.Layer, e.g. "unsteady.dpsi_deg"
  SettingKind kind = SettingKind::kSpecial;
  SettingRole role = SettingRole::kNewton;
  ModelSet models = 0;
  std::string_view unit = {};  // "deg", "s", "chords", "rev"; empty: none
  // kNumber / kInteger: the value lies in lo..hi, each end open or closed
  // (infinite: no bound on that side).
  double lo = -kUnbounded;
  bool lo_open = false;
  double hi = kUnbounded;
  bool hi_open = false;
  std::span<const std::string_view> choices = {};  // kChoice
  std::string_view choice_what = {};               // "inflow model": "unknown inflow model 'x'"
  // The default: kNumber / kInteger the value, kBool 0 or 1 (kChoice:
  // choices[0]). The default of an external layer where it differs (NaN:
  // the same).
  double default_value = 0;
  double default_external = std::numeric_limits<double>::quiet_NaN();
  std::string_view default_doc = {};  // kSpecial: the docs' default column
  // kBool: the wire field holds the negation (its zero is the default true).
  bool wire_negated = false;
  std::string_view doc = {};  // what it does (the docs' rule column, after the rule)

  bool InCaseFiles() const { return !key.empty(); }
  bool Takes(Model m) const { return (models & Only(m)) != 0; }
  // The default for a layer of model `m`.
  double Default(Model m) const {
    return m == Model::kExternal && default_external == default_external ? default_external
                                                                         : default_value;
  }
  std::string_view DefaultChoice() const { return choices.empty() ? "" : choices[0]; }
};

// --- Newton settings (every model) ---------------------------------------

inline constexpr LayerSetting kJacobianStep{.key = "jacobian_step",
                                            .field = "jacobian_step_deg",
                                            .kind = SettingKind::kNumber,
                                            .role = SettingRole::kNewton,
                                            .models = kAllModels,
                                            .unit = "deg",
                                            .lo = 0,
                                            .lo_open = true,
                                            .hi = 5,
                                            .default_value = 0.1,
                                            .doc = "forward-difference step of the Jacobian"};
inline constexpr LayerSetting kMaxIterations{.key = "max_iterations",
                                             .field = "max_iterations",
                                             .kind = SettingKind::kInteger,
                                             .role = SettingRole::kNewton,
                                             .models = kAllModels,
                                             .lo = 1,
                                             .hi = 1000,
                                             .default_value = 20,
                                             .doc = "Newton steps allowed"};
inline constexpr LayerSetting kStepLimit{.key = "step_limit",
                                         .field = "step_limit_deg",
                                         .kind = SettingKind::kNumber,
                                         .role = SettingRole::kNewton,
                                         .models = kAllModels,
                                         .unit = "deg",
                                         .lo = 0,
                                         .lo_open = true,
                                         .default_value = 5,
                                         .doc = "largest change of any control per Newton step"};
inline constexpr std::string_view kJacobianChoices[] = {"fd", "broyden", "lower-layer"};
inline constexpr LayerSetting kJacobian{
    .key = "jacobian",
    .field = "jacobian",
    .kind = SettingKind::kChoice,
    .role = SettingRole::kNewton,
    .models = kAllModels,
    .choices = kJacobianChoices,
    .choice_what = "Jacobian policy",
    .doc =
        "`fd` (forward differences, N + 1 evaluations every iteration), `broyden` (N + 1 "
        "evaluations for the first Jacobian, placed by `first_jacobian`, then Broyden rank-one "
        "updates: one evaluation per later iteration) or `lower-layer` (not on the first "
        "layer: the previous layer's last Jacobian, then updates). See "
        "`docs/architecture.md`, \"Jacobian policies\""};
inline constexpr std::string_view kFirstJacobianChoices[] = {"simplex", "fd"};
inline constexpr LayerSetting kFirstJacobian{
    .key = "first_jacobian",
    .field = "first_jacobian",
    .kind = SettingKind::kChoice,
    .role = SettingRole::kNewton,
    .models = kAllModels,
    .choices = kFirstJacobianChoices,
    .choice_what = "first Jacobian",
    .doc =
        "`broyden` only: where the first Jacobian's N points lie. `simplex`: after a lower "
        "layer, on the staircase to the step that layer's Jacobian predicts, the base point "
        "evaluated first (docs/architecture.md, \"Jacobian policies\"); `fd`: forward "
        "differences around the start, in the base point's batch (one batch fewer, often a "
        "step more)"};
inline constexpr LayerSetting kJacobianRefresh{
    .key = "jacobian_refresh",
    .field = "jacobian_no_refresh",
    .kind = SettingKind::kBool,
    .role = SettingRole::kNewton,
    .models = kAllModels,
    .default_value = 1,
    .wire_negated = true,
    .doc =
        "`broyden` / `lower-layer`: recompute the Jacobian by forward differences when an "
        "update fails to reduce the residual (or turns singular); `false` always trusts the "
        "updates"};
inline constexpr LayerSetting kLayerTolerance{
    .key = "tolerance",
    .field = "tolerance",
    .kind = SettingKind::kSpecial,
    .role = SettingRole::kNewton,
    .models = kAllModels,
    .default_doc = "the file's `tolerance`",
    .doc =
        "`{force: F, moment: M}` (either may be omitted, each > 0): this layer's tolerances, "
        "e.g. a loose first layer"};
inline constexpr LayerSetting kDeadline{
    .key = "deadline",
    .field = "deadline_s",
    .kind = SettingKind::kNumber,
    .role = SettingRole::kNewton,
    .models = kAllModels,
    .unit = "s",
    .lo = 0,
    .lo_open = true,
    .hi = 30 * 86400.0,
    .default_value = 600,
    .default_external = 86400,
    .doc =
        "per-evaluation deadline (30 days at most), past which the evaluation is cancelled "
        "and dispatched again"};
// Warm start from a neighbouring trim (`trimctl sweep`): where the Newton
// solve starts, not what an evaluation computes. Counts are checked against
// the request's free controls by the converter.
inline constexpr LayerSetting kStartShift{.field = "start_shift_deg",
                                          .kind = SettingKind::kSpecial,
                                          .role = SettingRole::kNewton,
                                          .models = kAllModels,
                                          .unit = "deg"};
inline constexpr LayerSetting kInitialJacobian{.field = "initial_jacobian_per_deg",
                                               .kind = SettingKind::kSpecial,
                                               .role = SettingRole::kNewton,
                                               .models = kAllModels};

// --- model ---------------------------------------------------------------

inline constexpr LayerSetting kModelSetting{
    .key = "model",
    .field = "model",
    .kind = SettingKind::kSpecial,
    .role = SettingRole::kModel,
    .models = kAllModels,
    .default_doc = "required",
    .doc =
        "`actuator`, `unsteady` (free-vortex-wake lifting line, `docs/unsteady_model.md`), "
        "`external` (a flow solver of your own that the workers run as a command, "
        "`docs/external_solvers.md`) or `analytic`"};

// --- actuator ------------------------------------------------------------

inline constexpr std::string_view kInflowChoices[] = {"uniform", "linear", "pitt-peters", "bemt"};
inline constexpr LayerSetting kInflow{
    .key = "inflow",
    .field = "inflow",
    .kind = SettingKind::kChoice,
    .role = SettingRole::kModel,
    .models = Only(Model::kActuator),
    .choices = kInflowChoices,
    .choice_what = "inflow model",
    .doc =
        "`uniform` (Glauert momentum), `linear` (uniform + static first harmonic, Drees), "
        "`pitt-peters` (uniform + the first harmonics that the rotor's own thrust and hub "
        "moments induce, static Pitt–Peters; `docs/actuator_model.md`; the shipped two-layer "
        "cases' layer 1) or `bemt` (annulus blade-element momentum with Prandtl losses)"};
inline constexpr LayerSetting kRadial{.key = "radial",
                                      .field = "radial",
                                      .kind = SettingKind::kInteger,
                                      .role = SettingRole::kModel,
                                      .models = Only(Model::kActuator),
                                      .lo = 1,
                                      .default_value = 40,
                                      .doc = "radial elements"};
inline constexpr LayerSetting kAzimuthal{.key = "azimuthal",
                                         .field = "azimuthal",
                                         .kind = SettingKind::kInteger,
                                         .role = SettingRole::kModel,
                                         .models = Only(Model::kActuator),
                                         .lo = 4,
                                         .default_value = 72,
                                         .doc = "azimuthal stations"};
inline constexpr LayerSetting kSectionalLoads{
    .key = "sectional_loads",
    .field = "sectional_loads",
    .kind = SettingKind::kBool,
    .role = SettingRole::kModel,
    .models = Only(Model::kActuator),
    .doc =
        "each evaluation also returns every rotor's sectional loads on the (r, ψ) grid "
        "(`trimctl plot disk EVAL` draws them, `trimctl export vtk EVAL` writes them for "
        "ParaView)"};
inline constexpr std::string_view kInterferenceChoices[] = {"auto", "none", "mutual"};
inline constexpr LayerSetting kInterference{
    .key = "interference",
    .field = "interference",
    .kind = SettingKind::kChoice,
    .role = SettingRole::kModel,
    .models = Only(Model::kActuator),
    .choices = kInterferenceChoices,
    .choice_what = "interference",
    .doc =
        "`auto` (a rotor below another on a parallel shaft sits in its wake: coaxial stacks; "
        "rotors side by side do not interfere), `mutual` (as `auto`, and the lower rotor's "
        "inflow also reaches the upper disk: its skewed vortex cylinder's mean and fore–aft "
        "gradient over the disk; about 5× the cost) or `none` (every rotor isolated). "
        "`docs/actuator_model.md`, \"Interference\""};
inline constexpr std::string_view kTipLossChoices[] = {"none", "prandtl"};
inline constexpr LayerSetting kTipLoss{
    .key = "tip_loss",
    .field = "tip_loss",
    .kind = SettingKind::kChoice,
    .role = SettingRole::kModel,
    .models = Only(Model::kActuator),
    .choices = kTipLossChoices,
    .choice_what = "tip loss",
    .doc =
        "`none` (lift up to the tip) or `prandtl` (lift inboard of B = 1 − √(2 C_T)/N_b only, "
        "drag up to the tip, momentum over the effective disk π(BR)²; "
        "`docs/actuator_model.md`, \"Tip loss\"); `prandtl` needs `uniform`, `linear` or "
        "`pitt-peters` inflow (BEMT already has the loss). The shipped two-layer "
        "forward-flight cases use `prandtl` in layer 1"};
inline constexpr std::string_view kWakeChoices[] = {"developed", "developing"};
inline constexpr LayerSetting kWake{
    .key = "wake",
    .field = "wake",
    .kind = SettingKind::kChoice,
    .role = SettingRole::kModel,
    .models = Only(Model::kActuator),
    .choices = kWakeChoices,
    .choice_what = "wake model",
    .doc =
        "the upper wake's velocity at a lower rotor: `developed` (2 v_i inside R/√2, the "
        "ideal vena contracta) or `developing` (a semi-infinite vortex cylinder at the actual "
        "spacing)"};

// --- unsteady ------------------------------------------------------------

inline constexpr LayerSetting kDpsi{.key = "dpsi",
                                    .field = "unsteady.dpsi_deg",
                                    .kind = SettingKind::kNumber,
                                    .role = SettingRole::kModel,
                                    .models = Only(Model::kUnsteady),
                                    .unit = "deg",
                                    .lo = 0,
                                    .lo_open = true,
                                    .hi = 45,
                                    .default_value = 10,
                                    .doc = "azimuth step of the reference rotor"};
inline constexpr LayerSetting kSpanPanels{.key = "span_panels",
                                          .field = "unsteady.span_panels",
                                          .kind = SettingKind::kInteger,
                                          .role = SettingRole::kModel,
                                          .models = Only(Model::kUnsteady),
                                          .lo = 1,
                                          .hi = 500,
                                          .default_value = 20,
                                          .doc = "bound-vortex panels per blade"};
// A bool, not a choice: a choice's default is written into every request
// (WriteModelDefaults) and so would change the content key of every stored
// unsteady evaluation; false is proto3's unwritten default.
inline constexpr LayerSetting kCosineSpanSpacing{
    .key = "cosine_span_spacing",
    .field = "unsteady.cosine_span_spacing",
    .kind = SettingKind::kBool,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .doc =
        "the panel edges at full-cosine stations x0 + (1 - x0) (1 - cos(pi k / N)) / 2, "
        "clustered at the tip and the root, collocation at the panel midpoints, instead of "
        "equal panels (`docs/unsteady_model.md`, \"Blades\")"};
inline constexpr LayerSetting kWakeRevolutions{.key = "wake_revolutions",
                                               .field = "unsteady.wake_revolutions",
                                               .kind = SettingKind::kInteger,
                                               .role = SettingRole::kModel,
                                               .models = Only(Model::kUnsteady),
                                               .unit = "rev",
                                               .lo = 1,
                                               .hi = 50,
                                               .default_value = 8,
                                               .doc = "free wake kept behind each blade"};
inline constexpr LayerSetting kFarWake{
    .key = "far_wake",
    .field = "unsteady.far_wake",
    .kind = SettingKind::kBool,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .default_value = 0,
    .doc =
        "each blade's rolled-up root and tip vortex goes on beyond the free wake as prescribed "
        "helices of `far_wake_revolutions` turns; `false` ends the wake there (the far wake "
        "makes the hover march unsteady; `docs/unsteady_model.md`, \"Far wake\")"};
inline constexpr LayerSetting kFarWakeRevolutions{
    .key = "far_wake_revolutions",
    .field = "unsteady.far_wake_revolutions",
    .kind = SettingKind::kNumber,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .unit = "rev",
    .lo = 0,
    .lo_open = true,
    .hi = 1000,
    .default_value = 20,
    .doc =
        "turns of the far-wake helices (`docs/unsteady_model.md`, \"Far wake\"; ignored with "
        "`far_wake: false`)"};
inline constexpr LayerSetting kRollupAtCentroids{
    .key = "rollup_at_centroids",
    .field = "unsteady.centroid_rollup",
    .kind = SettingKind::kBool,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .default_value = 0,
    .doc =
        "the rolled-up root and tip vortices start at the centroids of the trailed vorticity "
        "inboard and outboard of the peak circulation (Betz); `false` starts them at the root "
        "and tip (centroid roll-up makes the hover march unsteady; `docs/unsteady_model.md`, "
        "\"Wake\")"};
inline constexpr LayerSetting kMaxRevolutions{
    .key = "max_revolutions",
    .field = "unsteady.max_revolutions",
    .kind = SettingKind::kInteger,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .unit = "rev",
    .lo = 1,
    .hi = 500,
    .default_value = 24,
    .doc =
        "revolution cap of the time march (a march not periodic by then returns the mean of "
        "its last `average_revolutions`; a limit cycle of P revolutions needs at least 2P "
        "after its onset; `docs/unsteady_model.md`, \"Periodicity\")"};
inline constexpr LayerSetting kAverageRevolutions{
    .key = "average_revolutions",
    .field = "unsteady.average_revolutions",
    .kind = SettingKind::kInteger,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .unit = "rev",
    .lo = 1,
    .hi = 500,
    .default_value = 12,
    .doc =
        "a march that reaches `max_revolutions` without becoming periodic returns the mean of "
        "its last this many revolutions (1: the last revolution; `docs/unsteady_model.md`, "
        "\"Periodicity\")"};
inline constexpr LayerSetting kPeriodicTolerance{
    .key = "periodic_tolerance",
    .field = "unsteady.periodic_tolerance",
    .kind = SettingKind::kNumber,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .lo = 0,
    .lo_open = true,
    .default_value = 1e-4,
    .doc =
        "the march stops when the revolution-averaged loads change by less than this between "
        "revolutions (relative, `docs/unsteady_model.md`)"};
inline constexpr std::string_view kCoreChoices[] = {"vatistas", "lamb_oseen"};
inline constexpr LayerSetting kCore{.key = "core",
                                    .field = "unsteady.core",
                                    .kind = SettingKind::kChoice,
                                    .role = SettingRole::kModel,
                                    .models = Only(Model::kUnsteady),
                                    .choices = kCoreChoices,
                                    .choice_what = "core model",
                                    .doc = "`vatistas` or `lamb_oseen`: vortex core model"};
inline constexpr LayerSetting kCoreRadius{
    .key = "core_radius",
    .field = "unsteady.core_radius_chords",
    .kind = SettingKind::kNumber,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .unit = "chords",
    .lo = 0,
    .lo_open = true,
    .default_value = 0.2,
    .doc =
        "initial core radius of the bound and near-wake vortices, in chords at 0.75 R (it "
        "grows with wake age; the rolled-up tip and root vortices start at 0.5 chords; a "
        "blade's own first trailers at its own collocation points get a quarter panel, "
        "`docs/unsteady_model.md`)"};
inline constexpr LayerSetting kHistories{
    .key = "histories",
    .field = "unsteady.histories",
    .kind = SettingKind::kBool,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .doc =
        "each evaluation also returns every blade's loads over the last revolution (`trimctl "
        "history EVAL` prints them as CSV, `trimctl plot azimuth EVAL` draws them, `trimctl "
        "evals --format json` holds them too)"};
inline constexpr LayerSetting kWakeGeometry{
    .key = "wake_geometry",
    .field = "unsteady.wake_geometry",
    .kind = SettingKind::kBool,
    .role = SettingRole::kModel,
    .models = Only(Model::kUnsteady),
    .doc =
        "each evaluation also returns its free wake at the last time step (every blade's "
        "trailed-filament nodes, wind frame, m; `trimctl export vtk EVAL` writes it for "
        "ParaView). Costs 24 bytes per node in the store: blades × (span_panels + 1) × "
        "(wake_revolutions × steps per revolution + 1) nodes"};

// --- external ------------------------------------------------------------

inline constexpr LayerSetting kSolver{
    .key = "solver",
    .field = "external.solver",
    .kind = SettingKind::kSpecial,
    .role = SettingRole::kModel,
    .models = Only(Model::kExternal),
    .default_doc = "required",
    .doc =
        "1–64 letters, digits, `_`, `-`, `.`: the solver name the workers registered "
        "(`trim-worker --external NAME=COMMAND`)"};
inline constexpr LayerSetting kSolverSettings{
    .key = "settings",
    .field = "external.settings",
    .kind = SettingKind::kSpecial,
    .role = SettingRole::kModel,
    .models = Only(Model::kExternal),
    .default_doc = "none",
    .doc =
        "a map of scalars passed to the solver in `request.json`, as text; part of each "
        "evaluation's content key (put the grid, time step and code version here)"};

// --- analytic test model (wire only) ----------------------------------------

inline constexpr LayerSetting kAnalyticDelay{.field = "analytic_test.delay_ms",
                                             .kind = SettingKind::kInteger,
                                             .role = SettingRole::kModel,
                                             .models = Only(Model::kAnalytic),
                                             .unit = "ms",
                                             .lo = 0,
                                             .hi = 3'600'000};
inline constexpr LayerSetting kAnalyticError{.field = "analytic_test.error",
                                             .kind = SettingKind::kSpecial,
                                             .role = SettingRole::kModel,
                                             .models = Only(Model::kAnalytic)};

// Every setting, in the order of the docs' table.
inline constexpr const LayerSetting* kLayerSettings[] = {&kModelSetting,
                                                         &kInflow,
                                                         &kRadial,
                                                         &kAzimuthal,
                                                         &kSectionalLoads,
                                                         &kInterference,
                                                         &kTipLoss,
                                                         &kWake,
                                                         &kJacobianStep,
                                                         &kMaxIterations,
                                                         &kStepLimit,
                                                         &kJacobian,
                                                         &kFirstJacobian,
                                                         &kJacobianRefresh,
                                                         &kLayerTolerance,
                                                         &kDpsi,
                                                         &kSpanPanels,
                                                         &kCosineSpanSpacing,
                                                         &kWakeRevolutions,
                                                         &kFarWake,
                                                         &kFarWakeRevolutions,
                                                         &kRollupAtCentroids,
                                                         &kMaxRevolutions,
                                                         &kAverageRevolutions,
                                                         &kPeriodicTolerance,
                                                         &kCore,
                                                         &kCoreRadius,
                                                         &kHistories,
                                                         &kWakeGeometry,
                                                         &kSolver,
                                                         &kSolverSettings,
                                                         &kDeadline,
                                                         &kStartShift,
                                                         &kInitialJacobian,
                                                         &kAnalyticDelay,
                                                         &kAnalyticError};

// The setting with case-file key `key`; nullptr if none.
const LayerSetting* FindLayerSetting(std::string_view key);

// A given value; which member holds it follows the setting's kind
// (kNumber / kInteger: number; kBool: boolean; kChoice: text).
struct SettingValue {
  double number = 0;
  bool boolean = false;
  std::string text;
};
struct GivenSetting {
  const LayerSetting* setting;
  SettingValue value;
};
using GivenSettings = std::vector<GivenSetting>;

// A rule a layer's settings break: the setting it is reported at, and what
// is wrong ("must be in [1, 500], got 600").
struct SettingError {
  const LayerSetting* setting;
  std::string message;
};

// The value of `s` (not kSpecial) written as `text` (an external layer's
// settings, which are texts): *out on success, else what is wrong ("expected
// an integer, got 'many'"). The value's rule is not checked here.
std::optional<std::string> SettingFromText(const LayerSetting& s, std::string_view text,
                                           SettingValue* out);

// "not a setting of the actuator model (a setting of: unsteady)".
std::string NotForModelMessage(const LayerSetting& s, Model model);

// What is wrong with value `v` of `s` by its own rule (range, integer,
// choice); nullopt when it holds.
std::optional<std::string> ValueViolation(const LayerSetting& s, const SettingValue& v);

// Every rule over the given settings of layer `index` (0-based; -1 when its
// position is not known: the rule that needs it is skipped) of model `model`: each value's own
// rule, that the model takes the setting, and the rules between settings (a lower-layer Jacobian
// needs a previous layer, first_jacobian needs broyden, prandtl tip loss is not for bemt inflow,
// actuator layers have at most kMaxLayerGridElements elements). The first
// broken rule, in catalogue order.
std::optional<SettingError> ValidateLayerSettings(Model model, int index,
                                                  const GivenSettings& given);

// Radial x azimuthal elements of one actuator rotor, at most.
inline constexpr long long kMaxLayerGridElements = 10'000'000;

// The rule as the docs state it: "in (0, 45]", "integer ≥ 1", "> 0"; empty
// for settings without a numeric rule.
std::string RuleText(const LayerSetting& s);
// The docs' table of layer settings (docs/case_file.md, "layers"), one row
// per case-file key, in Markdown.
std::string LayerSettingsTable();

}  // namespace rotortrim::core
