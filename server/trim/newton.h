// Newton trim engine: drives the free controls x so that the computed outputs
// y(x) hit the targets, with a forward-difference Jacobian. Each Newton step
// asks the caller for one batch of points (base + one per free control) that
// the caller may evaluate concurrently. Pure C++ (Eigen only): no I/O, no
// printing; progress is reported through callbacks.
//
// Units: whatever the caller uses consistently (trimd passes radians for
// controls and load coefficients for outputs).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace rotortrim::trim {

// Where the Jacobian of a Newton step comes from (docs/architecture.md,
// "Jacobian policies").
enum class JacobianPolicy {
  // Forward differences around every base point: N + 1 evaluations per
  // iteration (the reference paper's method).
  kFiniteDifference,
  // Forward differences once (first iteration), then Broyden's rank-one
  // update with each new base point: 1 evaluation per later iteration.
  kBroyden,
  // Start from NewtonOptions::initial_jacobian (e.g. the previous layer's),
  // then Broyden updates: 1 evaluation per iteration.
  kInitial,
};

const char* JacobianPolicyName(JacobianPolicy p);

// The Jacobian a step was computed with.
enum class JacobianSource {
  kNone,              // no step taken
  kFiniteDifference,  // forward differences around the record's base point
  kBroydenUpdate,     // the previous Jacobian updated with the latest base point
  kInitial,           // NewtonOptions::initial_jacobian as given
  kKept,              // the previous (measured) Jacobian unchanged: the last step was
                      // shorter than jacobian_step in every control, too short a secant
  kPathSimplex,       // measured on the staircase to the predicted step
                      // (NewtonOptions::step_predictor)
};

const char* JacobianSourceName(JacobianSource s);

struct NewtonOptions {
  int max_iterations = 20;                   // Newton steps allowed
  double jacobian_step = 1.745329251994e-3;  // forward-difference step (0.1 deg)
  double step_limit = 8.726646259972e-2;     // max |dx_i| per step (5 deg); the
                                             // whole step is scaled, direction kept
  // Relative threshold on sigma_min / sigma_max of the Jacobian below which
  // it is treated as singular (targets unreachable with these controls).
  double singular_threshold = 1e-9;
  // When the linear model predicts that the step lands inside tolerance
  // (|r - J dx|_i <= 0.5 tolerance_i for every output, and the step was not
  // limited), the next request is the base point alone (a one-point
  // verification batch); the N perturbations (indices 1..N, around that same
  // base) are requested as a second batch only if that point is not
  // converged. So a linear square system converges with exactly N + 1
  // evaluations (one batch) for its single Newton step plus 1 verification
  // evaluation: iterations = 1, evaluations = N + 2. For a square system the
  // linear model always predicts an exact landing, so every unlimited step is
  // followed by a verification. When false, every iteration requests the full
  // N + 1 points in one batch (a linear square system then needs 2N + 2).
  bool verify_before_jacobian = true;

  JacobianPolicy jacobian = JacobianPolicy::kFiniteDifference;
  // kInitial only: outputs x free controls, finite.
  Eigen::MatrixXd initial_jacobian;
  // kBroyden only (empty: not used; otherwise finite, outputs x free controls,
  // or SolveNewton returns InvalidArgument): another model's Jacobian (e.g.
  // the previous layer's) that places the points of the first
  // Jacobian. The first batch is then the base point x alone; with its
  // residual r, this Jacobian predicts the step s (least squares). The N
  // points follow as one batch on a staircase from x towards x + s: each
  // control's move is its s_j (at least jacobian_step and at most step_limit
  // in magnitude, the sign of s_j); the controls are taken largest move first
  // (ties in control order), and the k-th point of the batch makes the first
  // k moves (its EvalPoint::index is 1 + the control it adds). The first
  // Jacobian is the one whose linear model passes through the base and all
  // N points. The order makes the staircase independent of the order of the
  // controls, and it measured best of the orders tried
  // (docs/validation.md, section 9.3). Its
  // secants span the region the step crosses, so the step lands closer than
  // from forward differences around x when the outputs curve over the step
  // (docs/architecture.md, "Jacobian policies"). Same N + 1 evaluations, one
  // batch more.
  Eigen::MatrixXd step_predictor;
  // kBroyden / kInitial: when a new base point's residual norm is not smaller
  // than the previous base point's (the updated model led astray), or the
  // updated Jacobian is singular, recompute it by forward differences around
  // the new base point (N evaluations) instead of updating it. When false the
  // updated Jacobian is always used (a singular one ends the solve).
  bool refresh_on_stall = true;
};

struct NewtonProblem {
  Eigen::VectorXd x0;                      // initial free controls
  Eigen::VectorXd targets;                 // one per output
  Eigen::VectorXd tolerances;              // absolute, one per output, > 0
  std::vector<std::string> control_names;  // for messages, size of x0
  std::vector<std::string> output_names;   // for messages, size of targets
};

// One requested evaluation point.
struct EvalPoint {
  Eigen::VectorXd x;
  // 0: base point; k >= 1: x perturbed along free control k-1 (on a
  // staircase, NewtonOptions::step_predictor: the point that adds control
  // k-1's move to those before it).
  int index = 0;
};

// Evaluates every point of a batch (concurrently if it can) and returns the
// outputs in the same order. A non-OK status ends the solve
// (Termination::kEvaluationFailed) with that message.
using BatchEvaluator = std::function<absl::StatusOr<std::vector<Eigen::VectorXd>>(
    int iteration, const std::vector<EvalPoint>& points)>;

struct IterationRecord {
  int iteration = 0;         // 0-based Newton step number
  Eigen::VectorXd x;         // controls at which the residual was computed
  Eigen::VectorXd y;         // outputs at x
  Eigen::VectorXd residual;  // targets - y
  Eigen::VectorXd step;      // dx taken from x (empty if none taken)
  double residual_norm = 0;  // max_i |residual_i| / tolerance_i
  bool step_limited = false;
  int evaluations = 0;                                     // evaluations spent in this iteration
  JacobianSource jacobian_source = JacobianSource::kNone;  // of `step`
};

enum class Termination {
  kConverged,
  kMaxIterations,
  kSingularJacobian,
  kNonFiniteOutputs,
  kEvaluationFailed,
  kCancelled,
};

const char* TerminationName(Termination t);

struct NewtonSummary {
  Termination termination = Termination::kMaxIterations;
  std::string message;
  Eigen::VectorXd x;             // last controls evaluated (best known)
  Eigen::VectorXd y;             // outputs at x
  Eigen::VectorXd residual;      // targets - y
  Eigen::MatrixXd jacobian;      // last Jacobian dy/dx (may be empty)
  int iterations = 0;            // Newton steps taken
  int evaluations = 0;           // points evaluated in total
  int jacobian_evaluations = 0;  // of which forward-difference perturbations
  int jacobian_updates = 0;      // Broyden updates applied
  std::vector<IterationRecord> history;
  bool converged() const { return termination == Termination::kConverged; }
};

struct NewtonCallbacks {
  std::function<void(const IterationRecord&)> on_iteration;  // may be empty
  std::function<bool()> is_cancelled;                        // may be empty
};

// Validates the problem (InvalidArgument naming the bad field: x0 empty or
// non-finite, more targets than free controls, tolerances <= 0, name counts,
// options) and solves. Once validated, the solve always returns a summary;
// its termination says how it ended.
//
// Each Newton step k (0-based, passed to `evaluate` as `iteration`):
//  1. is_cancelled() is checked before every batch -> kCancelled "cancelled".
//  2. The base point x_k (index 0) and x_k + h e_j (index j = 1..N) are
//     requested in one batch (or split as described at verify_before_jacobian).
//  3. r = targets - y(x_k); converged when |r_i| <= tolerance_i for all i,
//     then the solve stops without a step.
//  4. J[:, j] = (y_j - y_0) / h. If sigma_min/sigma_max < singular_threshold
//     -> kSingularJacobian naming the target(s) the free controls cannot
//     change. Otherwise dx = J^+ r from the SVD: the exact solution for a
//     square system, the minimum-norm one for fewer targets than controls.
//  5. If max|dx_i| > step_limit the whole step is scaled to step_limit.
// With JacobianPolicy kBroyden the first iteration is as above; every later
// iteration requests the base point alone and updates J with Broyden's
// rank-one formula J += ((dy - J dx) dx^T) / (dx^T dx), dx and dy the change
// of controls and outputs between the last two base points; when every
// |dx_i| < jacobian_step and J was measured by forward differences in this
// solve, the update is skipped (a secant that short is dominated by the
// model's noise, more than the forward differences were). kInitial does the
// same from initial_jacobian, so even its first iteration costs 1 evaluation.
// refresh_on_stall replaces an update by forward differences (see there).
// After max_iterations steps the final point is evaluated alone (a one-point
// batch: no Jacobian is needed any more); if it is not converged the result
// is kMaxIterations (its message adds a hint when the residual stopped
// falling over the last 4 base points without step_limit cutting the steps:
// noisy or discontinuous outputs, or, when it stalls above 10 tolerances,
// targets that may be out of the controls' reach). Non-finite outputs ->
// kNonFiniteOutputs; an evaluator error (or a wrong number of results /
// outputs) -> kEvaluationFailed.
//
// Summary: x / y / residual are those of the last base point evaluated (x0
// with empty y / residual if none was); iterations = Newton steps taken;
// evaluations = points of every batch that returned; history holds one
// IterationRecord per base point evaluated, in order, each also passed to
// on_iteration as soon as it is complete.
absl::StatusOr<NewtonSummary> SolveNewton(const NewtonProblem& problem,
                                          const NewtonOptions& options,
                                          const BatchEvaluator& evaluate,
                                          const NewtonCallbacks& callbacks = {});

}  // namespace rotortrim::trim
