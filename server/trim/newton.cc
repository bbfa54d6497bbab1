#include "server/trim/newton.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace rotortrim::trim {
namespace {

std::string Plural(int n, const char* singular, const char* plural) {
  return absl::StrCat(n, " ", n == 1 ? singular : plural);
}

// Compact number formatting for messages ("1e-17", "3.2", "0.0065").
std::string Num(double v) { return absl::StrFormat("%.3g", v); }

absl::Status ValidateProblem(const NewtonProblem& p, const NewtonOptions& o) {
  const auto n = p.x0.size();
  const auto m = p.targets.size();
  if (n == 0) return absl::InvalidArgumentError("x0: no free controls (x0 is empty)");
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(p.x0[i])) {
      return absl::InvalidArgumentError(absl::StrCat("x0[", i, "] is not finite: ", p.x0[i]));
    }
  }
  if (m == 0) return absl::InvalidArgumentError("targets: no targets (targets is empty)");
  if (m > n) {
    return absl::InvalidArgumentError(
        absl::StrCat("targets: ", Plural(static_cast<int>(m), "target", "targets"), " but only ",
                     Plural(static_cast<int>(n), "free control", "free controls")));
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!std::isfinite(p.targets[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("targets[", i, "] is not finite: ", p.targets[i]));
    }
  }
  if (p.tolerances.size() != m) {
    return absl::InvalidArgumentError(absl::StrCat("tolerances: ", p.tolerances.size(),
                                                   " entries, expected ", m, " (one per target)"));
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!std::isfinite(p.tolerances[i]) || !(p.tolerances[i] > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("tolerances[", i, "] must be finite and > 0, got ", p.tolerances[i]));
    }
  }
  if (static_cast<Eigen::Index>(p.control_names.size()) != n) {
    return absl::InvalidArgumentError(absl::StrCat("control_names: ", p.control_names.size(),
                                                   " names, expected ", n, " (size of x0)"));
  }
  if (static_cast<Eigen::Index>(p.output_names.size()) != m) {
    return absl::InvalidArgumentError(absl::StrCat("output_names: ", p.output_names.size(),
                                                   " names, expected ", m, " (size of targets)"));
  }
  if (o.max_iterations < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.max_iterations must be >= 1, got ", o.max_iterations));
  }
  if (!std::isfinite(o.jacobian_step) || !(o.jacobian_step > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.jacobian_step must be finite and > 0, got ", o.jacobian_step));
  }
  if (!std::isfinite(o.step_limit) || !(o.step_limit > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.step_limit must be finite and > 0, got ", o.step_limit));
  }
  if (!std::isfinite(o.singular_threshold) || o.singular_threshold < 0 ||
      o.singular_threshold >= 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.singular_threshold must be in [0, 1), got ", o.singular_threshold));
  }
  if (o.step_predictor.size() > 0) {
    if (o.step_predictor.rows() != m || o.step_predictor.cols() != n) {
      return absl::InvalidArgumentError(absl::StrCat(
          "options.step_predictor is ", o.step_predictor.rows(), " x ", o.step_predictor.cols(),
          ", expected ", m, " x ", n, " (targets x free controls) or empty"));
    }
    if (!o.step_predictor.allFinite()) {
      return absl::InvalidArgumentError("options.step_predictor has non-finite entries");
    }
  }
  if (o.jacobian == JacobianPolicy::kInitial) {
    if (o.initial_jacobian.rows() != m || o.initial_jacobian.cols() != n) {
      return absl::InvalidArgumentError(absl::StrCat(
          "options.initial_jacobian is ", o.initial_jacobian.rows(), " x ",
          o.initial_jacobian.cols(), ", expected ", m, " x ", n, " (targets x free controls)"));
    }
    if (!o.initial_jacobian.allFinite()) {
      return absl::InvalidArgumentError("options.initial_jacobian has non-finite entries");
    }
  }
  return absl::OkStatus();
}

// The solver state for one SolveNewton call.
class Solver {
 public:
  Solver(const NewtonProblem& problem, const NewtonOptions& options, const BatchEvaluator& evaluate,
         const NewtonCallbacks& callbacks)
      : p_(problem),
        o_(options),
        evaluate_(evaluate),
        cb_(callbacks),
        n_(problem.x0.size()),
        m_(problem.targets.size()) {}

  NewtonSummary Run();

 private:
  enum class BatchKind { kFull, kBaseOnly, kPerturbationsOnly };

  // Requests one batch around x; fills `out` (one output per point, in the
  // order of the request) and counts the points in the summary. Returns false
  // (with the summary terminated) on cancellation or evaluator error.
  bool RunBatch(int iteration, const Eigen::VectorXd& x, BatchKind kind,
                std::vector<Eigen::VectorXd>* out);
  // Evaluates `points` as one batch (RunBatch's checks and counting).
  bool EvaluatePoints(int iteration, const std::vector<EvalPoint>& points,
                      std::vector<Eigen::VectorXd>* out);
  // False (summary terminated, naming the output and point_name(k)) when an
  // output of the points `ys` is not finite.
  bool AllFinite(const std::vector<Eigen::VectorXd>& ys, int iteration,
                 const std::function<std::string(Eigen::Index)>& point_name);
  // The first Jacobian of kBroyden with a step_predictor: the N staircase
  // points towards the step the predictor takes from residual r at x, and
  // the Jacobian through them. False (summary terminated) as FiniteDifference.
  bool PathSimplex(int iteration, const Eigen::VectorXd& x, const Eigen::VectorXd& y0,
                   const Eigen::VectorXd& r, Eigen::MatrixXd* jac);
  std::string PointName(int index) const;
  // Finishes the current record (if any) and terminates.
  void Finish(Termination t, std::string message);
  void PushRecord();
  std::string SingularMessage(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd,
                              const Eigen::MatrixXd& jac, double ratio) const;
  std::string ControlList() const {
    return absl::StrCat("[", absl::StrJoin(p_.control_names, ", "), "]");
  }
  // For a max-iterations message: when the best residual norm of the last
  // kStagnationWindow base points (the current one `current` included) is
  // not below half the best one before them and none of their steps was cut
  // by step_limit, a hint that the outputs may be noisy or discontinuous at
  // this tolerance; "" otherwise.
  std::string StagnationHint(double current) const;
  // Index of the output with the largest |residual|/tolerance.
  Eigen::Index WorstOutput(const Eigen::VectorXd& residual) const;
  // Forward-difference Jacobian around x from the perturbed outputs (points
  // 1..N), requesting them first when `perturbed` is null. False (summary
  // terminated) on cancellation, evaluator error or non-finite outputs.
  bool FiniteDifference(int iteration, const Eigen::VectorXd& x, const Eigen::VectorXd& y0,
                        std::vector<Eigen::VectorXd>* perturbed, Eigen::MatrixXd* jac);

  const NewtonProblem& p_;
  const NewtonOptions& o_;
  const BatchEvaluator& evaluate_;
  const NewtonCallbacks& cb_;
  const Eigen::Index n_;
  const Eigen::Index m_;

  NewtonSummary s_;
  std::optional<IterationRecord> record_;  // the base point being processed
  bool done_ = false;
  bool measured_ = false;  // the Jacobian was measured by forward differences in this solve
};

std::string Solver::PointName(int index) const {
  if (index == 0) return "point 0 (base)";
  return absl::StrCat("point ", index, " (", p_.control_names[index - 1], " perturbed)");
}

void Solver::PushRecord() {
  if (!record_) return;
  s_.history.push_back(*record_);
  if (cb_.on_iteration) cb_.on_iteration(s_.history.back());
  record_.reset();
}

void Solver::Finish(Termination t, std::string message) {
  PushRecord();
  s_.termination = t;
  s_.message = std::move(message);
  done_ = true;
}

std::string Solver::StagnationHint(double current) const {
  constexpr int kStagnationWindow = 4;
  std::vector<double> norms;
  for (const IterationRecord& h : s_.history) norms.push_back(h.residual_norm);
  norms.push_back(current);
  const int n = static_cast<int>(norms.size());
  if (n < kStagnationWindow + 2) return "";
  // Steps cut by step_limit explain slow progress by themselves.
  for (int k = n - kStagnationWindow; k < n - 1; ++k) {
    if (s_.history[k].step_limited) return "";
  }
  const double recent = *std::min_element(norms.end() - kStagnationWindow, norms.end());
  const double before = *std::min_element(norms.begin(), norms.end() - kStagnationWindow);
  if (!(recent > 0.5 * before)) return "";
  const std::string stalled =
      absl::StrCat("; the residual did not halve in the last ", kStagnationWindow,
                   " iterations (best ", Num(recent), " against ", Num(before), " before)");
  // Tolerances sit a little above a model's noise; a residual that stalls
  // far above them is not noise.
  constexpr double kFarAboveTolerance = 10;
  if (recent > kFarAboveTolerance) {
    return absl::StrCat(stalled,
                        " and stays far above the tolerance: the targets may be beyond what the "
                        "free controls can reach here (a thrust or moment limit), or the outputs "
                        "are discontinuous");
  }
  return absl::StrCat(stalled, ": the outputs may be noisy or discontinuous at this tolerance");
}

Eigen::Index Solver::WorstOutput(const Eigen::VectorXd& residual) const {
  Eigen::Index worst = 0;
  double worst_value = -1;
  for (Eigen::Index i = 0; i < m_; ++i) {
    const double v = std::abs(residual[i]) / p_.tolerances[i];
    if (!(v <= worst_value)) {  // also picks a NaN
      worst = i;
      worst_value = v;
      if (std::isnan(v)) break;
    }
  }
  return worst;
}

bool Solver::RunBatch(int iteration, const Eigen::VectorXd& x, BatchKind kind,
                      std::vector<Eigen::VectorXd>* out) {
  std::vector<EvalPoint> points;
  if (kind != BatchKind::kPerturbationsOnly) points.push_back({x, 0});
  if (kind != BatchKind::kBaseOnly) {
    for (Eigen::Index k = 0; k < n_; ++k) {
      EvalPoint pt{x, static_cast<int>(k) + 1};
      pt.x[k] += o_.jacobian_step;
      points.push_back(std::move(pt));
    }
  }
  return EvaluatePoints(iteration, points, out);
}

bool Solver::EvaluatePoints(int iteration, const std::vector<EvalPoint>& points,
                            std::vector<Eigen::VectorXd>* out) {
  if (cb_.is_cancelled && cb_.is_cancelled()) {
    Finish(Termination::kCancelled, "cancelled");
    return false;
  }
  absl::StatusOr<std::vector<Eigen::VectorXd>> result = evaluate_(iteration, points);
  if (!result.ok()) {
    Finish(Termination::kEvaluationFailed, std::string(result.status().message()));
    return false;
  }
  if (result->size() != points.size()) {
    Finish(Termination::kEvaluationFailed,
           absl::StrCat("evaluator returned ", result->size(), " results for a batch of ",
                        points.size(), " points in iteration ", iteration));
    return false;
  }
  for (size_t j = 0; j < points.size(); ++j) {
    if ((*result)[j].size() != m_) {
      Finish(
          Termination::kEvaluationFailed,
          absl::StrCat("evaluator returned ", (*result)[j].size(), " outputs for ",
                       PointName(points[j].index), " of iteration ", iteration, ", expected ", m_));
      return false;
    }
  }
  s_.evaluations += static_cast<int>(points.size());
  *out = *std::move(result);
  return true;
}

std::string Solver::SingularMessage(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd,
                                    const Eigen::MatrixXd& jac, double ratio) const {
  const double sigma_max = svd.singularValues()[0];
  const std::string head =
      absl::StrCat("Jacobian is singular (sigma_min/sigma_max = ", Num(ratio), "): ");
  // Targets whose row of the Jacobian is (numerically) zero.
  std::vector<std::string> dead;
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (jac.row(i).norm() <= o_.singular_threshold * sigma_max) {
      dead.push_back(p_.output_names[i]);
    }
  }
  if (!dead.empty()) {
    return absl::StrCat(head, dead.size() == 1 ? "target " : "targets ", absl::StrJoin(dead, ", "),
                        " cannot be changed by the free controls ", ControlList());
  }
  // Otherwise: the combination of outputs along the left singular vector of
  // the smallest singular value cannot be changed.
  const Eigen::VectorXd u = svd.matrixU().col(svd.singularValues().size() - 1);
  const double umax = u.cwiseAbs().maxCoeff();
  std::vector<std::string> names;
  std::string combination;
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (std::abs(u[i]) < 0.1 * umax) continue;
    names.push_back(p_.output_names[i]);
    const double c = u[i] / umax;
    if (combination.empty()) {
      absl::StrAppend(&combination, c < 0 ? "-" : "", Num(std::abs(c)), "*", p_.output_names[i]);
    } else {
      absl::StrAppend(&combination, c < 0 ? " - " : " + ", Num(std::abs(c)), "*",
                      p_.output_names[i]);
    }
  }
  return absl::StrCat(head, "targets ", absl::StrJoin(names, ", "),
                      " cannot be changed independently by the free controls ", ControlList(),
                      " (the combination ", combination, " is unreachable)");
}

bool Solver::AllFinite(const std::vector<Eigen::VectorXd>& ys, int iteration,
                       const std::function<std::string(Eigen::Index)>& point_name) {
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(ys.size()); ++k) {
    for (Eigen::Index i = 0; i < m_; ++i) {
      if (!std::isfinite(ys[k][i])) {
        Finish(Termination::kNonFiniteOutputs,
               absl::StrCat("non-finite output ", p_.output_names[i], " = ", ys[k][i], " at ",
                            point_name(k), " of iteration ", iteration));
        return false;
      }
    }
  }
  return true;
}

bool Solver::PathSimplex(int iteration, const Eigen::VectorXd& x, const Eigen::VectorXd& y0,
                         const Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
  const Eigen::VectorXd s =
      o_.step_predictor.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(r);
  // The moves, each at least jacobian_step and at most step_limit.
  Eigen::VectorXd move(n_);
  for (Eigen::Index k = 0; k < n_; ++k) {
    const double sk = std::isfinite(s[k]) ? s[k] : 0.0;
    // (std::clamp would be undefined for a step_limit below jacobian_step.)
    const double size = std::max(o_.jacobian_step, std::min(std::abs(sk), o_.step_limit));
    move[k] = sk < 0 ? -size : size;
  }
  // Largest move first (ties in control order), so the staircase does not
  // depend on the order in which the case lists its controls.
  std::vector<Eigen::Index> order(n_);
  for (Eigen::Index k = 0; k < n_; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(move[a]) > std::abs(move[b]);
  });
  std::vector<EvalPoint> points;
  Eigen::MatrixXd dx(n_, n_);  // column k: point k+1 of the batch - x
  Eigen::VectorXd at = x;
  for (Eigen::Index k = 0; k < n_; ++k) {
    at[order[k]] += move[order[k]];
    dx.col(k) = at - x;
    // Indexed by the control the point adds to the staircase.
    points.push_back({at, static_cast<int>(order[k]) + 1});
  }
  std::vector<Eigen::VectorXd> ys;
  if (!EvaluatePoints(iteration, points, &ys)) return false;
  record_->evaluations += static_cast<int>(ys.size());
  s_.jacobian_evaluations += static_cast<int>(n_);
  if (!AllFinite(ys, iteration, [&](Eigen::Index k) {
        return absl::StrCat("point ", order[k] + 1, " (staircase to ", p_.control_names[order[k]],
                            ")");
      })) {
    return false;
  }
  Eigen::MatrixXd dy(m_, n_);
  for (Eigen::Index k = 0; k < n_; ++k) dy.col(k) = ys[k] - y0;
  // J dx = dy for every point; dx is a column-permuted triangular matrix
  // with a nonzero diagonal (each |move| >= jacobian_step), so invertible.
  *jac = dx.transpose().partialPivLu().solve(dy.transpose()).transpose();
  measured_ = true;
  return true;
}

bool Solver::FiniteDifference(int iteration, const Eigen::VectorXd& x, const Eigen::VectorXd& y0,
                              std::vector<Eigen::VectorXd>* perturbed, Eigen::MatrixXd* jac) {
  std::vector<Eigen::VectorXd> requested;
  if (perturbed == nullptr) {
    if (!RunBatch(iteration, x, BatchKind::kPerturbationsOnly, &requested)) return false;
    record_->evaluations += static_cast<int>(requested.size());
    perturbed = &requested;
  }
  s_.jacobian_evaluations += static_cast<int>(n_);
  if (!AllFinite(*perturbed, iteration,
                 [&](Eigen::Index k) { return PointName(static_cast<int>(k) + 1); })) {
    return false;
  }
  jac->resize(m_, n_);
  for (Eigen::Index k = 0; k < n_; ++k) jac->col(k) = ((*perturbed)[k] - y0) / o_.jacobian_step;
  measured_ = true;
  return true;
}

NewtonSummary Solver::Run() {
  Eigen::VectorXd x = p_.x0;
  s_.x = x;  // best known until a base point has been evaluated
  const bool updating = o_.jacobian != JacobianPolicy::kFiniteDifference;
  // Finite differences: the next request is the full batch, or the base
  // alone (verification). Updating policies: the base alone once a Jacobian
  // exists.
  bool base_only = false;
  Eigen::MatrixXd jac;  // the Jacobian of updating policies, kept across iterations
  if (o_.jacobian == JacobianPolicy::kInitial) jac = o_.initial_jacobian;
  // kBroyden with a step predictor (its shape checked by ValidateProblem):
  // the first Jacobian from the staircase.
  const bool path_simplex = o_.jacobian == JacobianPolicy::kBroyden && o_.step_predictor.size() > 0;
  // The previous base point, for Broyden updates.
  bool have_prev = false;
  Eigen::VectorXd prev_x, prev_y;
  double prev_norm = 0;

  while (!done_) {
    const int iteration = s_.iterations;
    const bool last = iteration >= o_.max_iterations;  // no further step allowed

    BatchKind kind = BatchKind::kFull;
    if (last) {
      kind = BatchKind::kBaseOnly;
    } else if (updating) {
      kind = jac.size() == 0 && !path_simplex ? BatchKind::kFull : BatchKind::kBaseOnly;
    } else if (base_only) {
      kind = BatchKind::kBaseOnly;
    }
    std::vector<Eigen::VectorXd> ys;
    if (!RunBatch(iteration, x, kind, &ys)) break;  // the base point was not evaluated: no record
    const Eigen::VectorXd y0 = ys[0];
    const Eigen::VectorXd r = p_.targets - y0;
    record_.emplace();
    record_->iteration = iteration;
    record_->x = x;
    record_->evaluations = static_cast<int>(ys.size());
    record_->y = y0;
    record_->residual = r;
    s_.x = x;
    s_.y = y0;
    s_.residual = r;
    const Eigen::Index worst = WorstOutput(r);
    record_->residual_norm = std::abs(r[worst]) / p_.tolerances[worst];

    if (!AllFinite({y0}, iteration, [&](Eigen::Index) { return PointName(0); })) break;

    bool converged = true;
    for (Eigen::Index i = 0; i < m_; ++i)
      converged = converged && std::abs(r[i]) <= p_.tolerances[i];
    if (converged) {
      Finish(Termination::kConverged,
             absl::StrCat("converged in ", Plural(s_.iterations, "iteration", "iterations"), " (",
                          Plural(s_.evaluations, "evaluation", "evaluations"), ")"));
      break;
    }
    if (last) {
      Finish(Termination::kMaxIterations,
             absl::StrCat("not converged after ", Plural(s_.iterations, "iteration", "iterations"),
                          " (max |residual|/tolerance = ", Num(record_->residual_norm), " on ",
                          p_.output_names[worst], ")", StagnationHint(record_->residual_norm)));
      break;
    }

    // The Jacobian for this step.
    JacobianSource source = JacobianSource::kFiniteDifference;
    if (kind == BatchKind::kFull) {
      std::vector<Eigen::VectorXd> perturbed(std::make_move_iterator(ys.begin() + 1),
                                             std::make_move_iterator(ys.end()));
      if (!FiniteDifference(iteration, x, y0, &perturbed, &jac)) break;
    } else if (!updating) {
      // Finite differences after a failed verification: the perturbations
      // around the base point just evaluated.
      if (!FiniteDifference(iteration, x, y0, nullptr, &jac)) break;
    } else if (jac.size() == 0) {  // path_simplex's first step
      if (!PathSimplex(iteration, x, y0, r, &jac)) break;
      source = JacobianSource::kPathSimplex;
    } else if (!have_prev) {
      source = JacobianSource::kInitial;  // kInitial's first step
    } else if (o_.refresh_on_stall && !(record_->residual_norm < prev_norm)) {
      if (!FiniteDifference(iteration, x, y0, nullptr, &jac)) break;
    } else {
      const Eigen::VectorXd dx = x - prev_x;
      if (measured_ && dx.cwiseAbs().maxCoeff() < o_.jacobian_step) {
        // A secant shorter than the forward-difference step carries more of
        // the model's noise than the measured Jacobian it would correct:
        // keep J. (An inherited Jacobian's error is the other model's, which
        // even a short secant of this model reduces.)
        source = JacobianSource::kKept;
      } else {
        const Eigen::VectorXd dy = y0 - prev_y;
        jac += ((dy - jac * dx) * dx.transpose()) / dx.squaredNorm();
        ++s_.jacobian_updates;
        source = JacobianSource::kBroydenUpdate;
      }
    }

    Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac, Eigen::ComputeThinU | Eigen::ComputeThinV);
    auto ratio_of = [](const Eigen::JacobiSVD<Eigen::MatrixXd>& d) {
      const Eigen::VectorXd& sigma = d.singularValues();  // descending, size m
      return sigma[0] > 0 ? sigma[sigma.size() - 1] / sigma[0] : 0.0;
    };
    double ratio = ratio_of(svd);
    if (!(ratio >= o_.singular_threshold) && source != JacobianSource::kFiniteDifference &&
        o_.refresh_on_stall) {
      // An updated or inherited Jacobian went singular: measure it instead.
      if (!FiniteDifference(iteration, x, y0, nullptr, &jac)) break;
      source = JacobianSource::kFiniteDifference;
      svd.compute(jac, Eigen::ComputeThinU | Eigen::ComputeThinV);
      ratio = ratio_of(svd);
    }
    s_.jacobian = jac;
    if (!(ratio >= o_.singular_threshold) || svd.singularValues()[0] == 0) {
      Finish(Termination::kSingularJacobian, SingularMessage(svd, jac, ratio));
      break;
    }
    record_->jacobian_source = source;

    // Square: the exact solution of J dx = r; fewer targets than controls:
    // the minimum-norm solution J^+ r. The SVD gives both.
    Eigen::VectorXd step = svd.solve(r);
    const double step_max = step.cwiseAbs().maxCoeff();
    if (step_max > o_.step_limit) {
      step *= o_.step_limit / step_max;
      record_->step_limited = true;
    }
    record_->step = step;

    base_only = false;
    if (!updating && o_.verify_before_jacobian && !record_->step_limited) {
      const Eigen::VectorXd predicted = r - jac * step;
      base_only = true;
      for (Eigen::Index i = 0; i < m_; ++i) {
        base_only = base_only && std::abs(predicted[i]) <= 0.5 * p_.tolerances[i];
      }
    }
    have_prev = true;
    prev_x = x;
    prev_y = y0;
    prev_norm = record_->residual_norm;
    x += step;
    ++s_.iterations;
    PushRecord();
  }
  return std::move(s_);
}

}  // namespace

const char* TerminationName(Termination t) {
  switch (t) {
    case Termination::kConverged:
      return "converged";
    case Termination::kMaxIterations:
      return "max_iterations";
    case Termination::kSingularJacobian:
      return "singular_jacobian";
    case Termination::kNonFiniteOutputs:
      return "non_finite_outputs";
    case Termination::kEvaluationFailed:
      return "evaluation_failed";
    case Termination::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

const char* JacobianPolicyName(JacobianPolicy p) {
  switch (p) {
    case JacobianPolicy::kFiniteDifference:
      return "fd";
    case JacobianPolicy::kBroyden:
      return "broyden";
    case JacobianPolicy::kInitial:
      return "initial";
  }
  return "unknown";
}

const char* JacobianSourceName(JacobianSource s) {
  switch (s) {
    case JacobianSource::kNone:
      return "none";
    case JacobianSource::kFiniteDifference:
      return "fd";
    case JacobianSource::kBroydenUpdate:
      return "broyden";
    case JacobianSource::kInitial:
      return "initial";
    case JacobianSource::kKept:
      return "kept";
    case JacobianSource::kPathSimplex:
      return "simplex";
  }
  return "unknown";
}

absl::StatusOr<NewtonSummary> SolveNewton(const NewtonProblem& problem,
                                          const NewtonOptions& options,
                                          const BatchEvaluator& evaluate,
                                          const NewtonCallbacks& callbacks) {
  if (absl::Status st = ValidateProblem(problem, options); !st.ok()) return st;
  if (!evaluate) return absl::InvalidArgumentError("evaluate: no batch evaluator given");
  Solver solver(problem, options, evaluate, callbacks);
  return solver.Run();
}

}  // namespace rotortrim::trim
