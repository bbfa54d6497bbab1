#include "server/trim/trim_runner.h"

#include <chrono>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace rotortrim::trim {

std::vector<int> FreeControls(const TrimSpec& spec) {
  std::vector<int> free;
  for (int i = 0; i < static_cast<int>(spec.controls.size()); ++i) {
    if (!spec.controls[i].frozen) free.push_back(i);
  }
  return free;
}

std::vector<double> InitialControls(const TrimSpec& spec) {
  std::vector<double> out;
  out.reserve(spec.controls.size());
  for (const ControlDef& c : spec.controls) out.push_back(c.initial_rad);
  return out;
}

std::vector<double> SlotsFromControls(const TrimSpec& spec,
                                      const std::vector<double>& controls_rad) {
  std::vector<double> slots(static_cast<size_t>(spec.rotors()) * kVarsPerRotor, 0.0);
  for (size_t i = 0; i < spec.controls.size() && i < controls_rad.size(); ++i) {
    for (const ControlSlot& s : spec.controls[i].slots) slots[s.SlotIndex()] = controls_rad[i];
  }
  return slots;
}

std::string TargetName(const TrimSpec& spec, const TargetDef& t) {
  const char* load = t.load >= 0 && t.load < 6 ? kLoadNames[t.load] : "?";
  if (t.rotor < 0) return load;
  if (t.rotor < spec.rotors()) return absl::StrCat(spec.rotor_names[t.rotor], ".", load);
  return absl::StrCat("rotor", t.rotor, ".", load);
}

absl::Status ValidateTrimSpec(const TrimSpec& spec) {
  if (spec.rotors() == 0) return absl::InvalidArgumentError("rotor_names: at least one rotor");
  std::vector<int> driver(static_cast<size_t>(spec.rotors()) * kVarsPerRotor, -1);
  for (int i = 0; i < static_cast<int>(spec.controls.size()); ++i) {
    const ControlDef& c = spec.controls[i];
    const std::string field = absl::StrCat("controls[", i, "]");
    if (c.slots.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".slots: control '", c.name, "' drives no slot"));
    }
    if (!std::isfinite(c.initial_rad)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".initial_rad: must be finite (got ", c.initial_rad, ")"));
    }
    for (int k = 0; k < static_cast<int>(c.slots.size()); ++k) {
      const ControlSlot& s = c.slots[k];
      const std::string sf = absl::StrCat(field, ".slots[", k, "]");
      if (s.rotor < 0 || s.rotor >= spec.rotors()) {
        return absl::InvalidArgumentError(
            absl::StrCat(sf, ": rotor ", s.rotor, " out of range [0, ", spec.rotors(), ")"));
      }
      if (s.var < 0 || s.var >= kVarsPerRotor) {
        return absl::InvalidArgumentError(
            absl::StrCat(sf, ": variable ", static_cast<int>(s.var), " out of range [0, 4)"));
      }
      int& d = driver[s.SlotIndex()];
      if (d >= 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            sf, ": ", spec.rotor_names[s.rotor], ".", kControlVarNames[s.var],
            " is already driven by control '", spec.controls[d].name, "' (controls[", d, "])"));
      }
      d = i;
    }
  }
  if (FreeControls(spec).empty()) return absl::InvalidArgumentError("controls: no free control");
  for (int i = 0; i < static_cast<int>(spec.targets.size()); ++i) {
    const TargetDef& t = spec.targets[i];
    const std::string field = absl::StrCat("targets[", i, "]");
    if (t.load < 0 || t.load >= 6) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".load: ", static_cast<int>(t.load), " out of range [0, 6)"));
    }
    if (t.rotor < -1 || t.rotor >= spec.rotors()) {
      return absl::InvalidArgumentError(absl::StrCat(
          field, ".rotor: ", t.rotor, " out of range [-1, ", spec.rotors(), ") (-1: total)"));
    }
  }
  if (spec.layers.empty()) return absl::InvalidArgumentError("layers: at least one layer needed");
  for (int l = 0; l < static_cast<int>(spec.layers.size()); ++l) {
    const LayerSpec& ls = spec.layers[l];
    const std::string field = absl::StrCat("layers[", l, "]");
    if (ls.jacobian == LayerJacobian::kLowerLayer && l == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".jacobian: lower-layer needs a previous layer (this is the first)"));
    }
    const size_t n_free = FreeControls(spec).size();
    if (!ls.start_shift_rad.empty()) {
      if (l == 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            field, ".start_shift: the first layer starts from the controls' initial values"));
      }
      if (ls.start_shift_rad.size() != n_free) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".start_shift: ", ls.start_shift_rad.size(), " entries, expected ",
                         n_free, " (one per free control)"));
      }
      for (size_t k = 0; k < n_free; ++k) {
        if (!std::isfinite(ls.start_shift_rad[k])) {
          return absl::InvalidArgumentError(
              absl::StrCat(field, ".start_shift[", k, "] must be finite"));
        }
      }
    }
    if (!ls.initial_jacobian.empty()) {
      if (ls.jacobian == LayerJacobian::kFiniteDifference) {
        return absl::InvalidArgumentError(absl::StrCat(
            field, ".initial_jacobian: only with the broyden or lower-layer policy (not fd)"));
      }
      if (ls.initial_jacobian.size() != n_free * spec.targets.size()) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".initial_jacobian: ", ls.initial_jacobian.size(),
                         " entries, expected ", spec.targets.size() * n_free, " (",
                         spec.targets.size(), " targets x ", n_free, " free controls)"));
      }
      for (size_t k = 0; k < ls.initial_jacobian.size(); ++k) {
        if (!std::isfinite(ls.initial_jacobian[k])) {
          return absl::InvalidArgumentError(
              absl::StrCat(field, ".initial_jacobian[", k, "] must be finite"));
        }
      }
    }
    if (!ls.tolerances.empty()) {
      if (ls.tolerances.size() != spec.targets.size()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".tolerances: ", ls.tolerances.size(),
                                                       " entries, expected ", spec.targets.size(),
                                                       " (one per target)"));
      }
      for (size_t i = 0; i < ls.tolerances.size(); ++i) {
        if (!std::isfinite(ls.tolerances[i]) || !(ls.tolerances[i] > 0)) {
          return absl::InvalidArgumentError(absl::StrCat(
              field, ".tolerances[", i, "] must be finite and > 0 (got ", ls.tolerances[i], ")"));
        }
      }
    }
  }
  return absl::OkStatus();
}

namespace {

std::vector<double> Expand(const std::vector<double>& full, const std::vector<int>& free,
                           const Eigen::VectorXd& x) {
  std::vector<double> out = full;
  for (int k = 0; k < static_cast<int>(free.size()); ++k) out[free[k]] = x[k];
  return out;
}

}  // namespace

absl::StatusOr<TrimSummary> RunTrim(const TrimSpec& spec, const LayerEvaluator& evaluate,
                                    const TrimCallbacks& callbacks) {
  if (absl::Status s = ValidateTrimSpec(spec); !s.ok()) return s;
  const std::vector<int> free = FreeControls(spec);
  bool needs_rotor_loads = false;
  for (const TargetDef& t : spec.targets) needs_rotor_loads = needs_rotor_loads || t.rotor >= 0;

  std::vector<double> current = InitialControls(spec);

  NewtonProblem problem;
  problem.targets.resize(spec.targets.size());
  problem.tolerances.resize(spec.targets.size());
  for (size_t i = 0; i < spec.targets.size(); ++i) {
    problem.targets[i] = spec.targets[i].value;
    problem.tolerances[i] = spec.targets[i].tolerance;
    problem.output_names.push_back(TargetName(spec, spec.targets[i]));
  }
  for (int idx : free) problem.control_names.push_back(spec.controls[idx].name);

  TrimSummary summary;
  Eigen::MatrixXd previous_jacobian;  // the last layer's last Jacobian (may be empty)
  for (int layer = 0; layer < static_cast<int>(spec.layers.size()); ++layer) {
    const LayerSpec& ls = spec.layers[layer];
    problem.x0.resize(free.size());
    for (size_t k = 0; k < free.size(); ++k) {
      problem.x0[k] = current[free[k]] + (ls.start_shift_rad.empty() ? 0.0 : ls.start_shift_rad[k]);
    }
    for (size_t i = 0; i < spec.targets.size(); ++i) {
      problem.tolerances[i] = ls.tolerances.empty() ? spec.targets[i].tolerance : ls.tolerances[i];
    }

    // The previous layer left a Jacobian of this problem's shape.
    const bool have_previous = previous_jacobian.rows() == problem.targets.size() &&
                               previous_jacobian.cols() == problem.x0.size();
    NewtonOptions options;
    options.max_iterations = ls.max_iterations;
    options.jacobian_step = ls.jacobian_step_rad;
    options.step_limit = ls.step_limit_rad;
    options.refresh_on_stall = ls.jacobian_refresh;
    switch (ls.jacobian) {
      case LayerJacobian::kFiniteDifference:
        options.jacobian = JacobianPolicy::kFiniteDifference;
        break;
      case LayerJacobian::kBroyden:
        options.jacobian = JacobianPolicy::kBroyden;
        if (ls.path_simplex && have_previous) options.step_predictor = previous_jacobian;
        break;
      case LayerJacobian::kLowerLayer:
        // Without a Jacobian from the previous layer (it converged at its
        // start point) the layer measures its own first, as broyden does.
        if (have_previous) {
          options.jacobian = JacobianPolicy::kInitial;
          options.initial_jacobian = previous_jacobian;
        } else {
          options.jacobian = JacobianPolicy::kBroyden;
        }
        break;
    }
    if (!ls.initial_jacobian.empty()) {
      options.jacobian = JacobianPolicy::kInitial;
      options.initial_jacobian =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              ls.initial_jacobian.data(), problem.targets.size(), problem.x0.size());
    }

    // Full loads of the latest base point, so the iteration callback can
    // report all six loads (and each rotor's), not just the targets.
    PointLoads last_base;
    bool have_base = false;
    BatchEvaluator batch_eval =
        [&](int iteration,
            const std::vector<EvalPoint>& points) -> absl::StatusOr<std::vector<Eigen::VectorXd>> {
      std::vector<PointRequest> batch;
      batch.reserve(points.size());
      for (const EvalPoint& p : points) {
        PointRequest req;
        req.controls_rad = Expand(current, free, p.x);
        req.slots_rad = SlotsFromControls(spec, req.controls_rad);
        req.point = p.index;
        batch.push_back(std::move(req));
      }
      absl::StatusOr<std::vector<PointLoads>> loads = evaluate(layer, iteration, batch);
      if (!loads.ok()) return loads.status();
      if (loads->size() != points.size()) {
        return absl::InternalError(absl::StrCat("evaluator returned ", loads->size(),
                                                " results for ", points.size(), " points"));
      }
      std::vector<Eigen::VectorXd> out;
      for (size_t j = 0; j < points.size(); ++j) {
        const PointLoads& pl = (*loads)[j];
        const size_t nr = pl.rotors.size();
        if ((nr != 0 || needs_rotor_loads) && nr != static_cast<size_t>(spec.rotors())) {
          return absl::InternalError(
              absl::StrCat("evaluator returned loads of ", nr, " rotors for ", spec.rotors(),
                           " rotors", needs_rotor_loads ? " (a target names a rotor)" : ""));
        }
        Eigen::VectorXd y(spec.targets.size());
        for (size_t i = 0; i < spec.targets.size(); ++i) {
          const TargetDef& t = spec.targets[i];
          y[i] = t.rotor < 0 ? pl.total[t.load] : pl.rotors[t.rotor][t.load];
        }
        out.push_back(std::move(y));
        if (points[j].index == 0) {
          last_base = pl;
          have_base = true;
        }
      }
      return out;
    };

    NewtonCallbacks ncb;
    ncb.is_cancelled = callbacks.is_cancelled;
    ncb.on_iteration = [&](const IterationRecord& rec) {
      if (!callbacks.on_iteration) return;
      IterationEvent ev;
      ev.layer = layer;
      ev.record = &rec;
      ev.controls_rad = Expand(current, free, rec.x);
      ev.slots_rad = SlotsFromControls(spec, ev.controls_rad);
      ev.loads = last_base.total;
      ev.rotor_loads = last_base.rotors;
      callbacks.on_iteration(ev);
    };

    const auto t0 = std::chrono::steady_clock::now();
    absl::StatusOr<NewtonSummary> ns = SolveNewton(problem, options, batch_eval, ncb);
    if (!ns.ok()) return ns.status();
    LayerOutcome outcome;
    outcome.model = ls.model;
    outcome.jacobian = ls.jacobian;
    outcome.newton = std::move(*ns);
    outcome.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    summary.evaluations += outcome.newton.evaluations;
    if (outcome.newton.jacobian.size() > 0) previous_jacobian = outcome.newton.jacobian;
    if (have_base && outcome.newton.residual.size() > 0) {
      current = Expand(current, free, outcome.newton.x);
      summary.loads = last_base.total;
      summary.rotor_loads = last_base.rotors;
      summary.residuals.assign(outcome.newton.residual.data(),
                               outcome.newton.residual.data() + outcome.newton.residual.size());
    }
    summary.termination = outcome.newton.termination;
    summary.message =
        absl::StrCat("layer ", layer + 1, " (", ls.model, "): ", outcome.newton.message);
    const bool ok = outcome.newton.converged();
    summary.layers.push_back(std::move(outcome));
    if (callbacks.on_layer) callbacks.on_layer(layer, summary.layers.back());
    if (!ok) {
      summary.converged = false;
      summary.controls_rad = current;
      summary.slots_rad = SlotsFromControls(spec, current);
      return summary;
    }
  }
  summary.converged = true;
  summary.controls_rad = current;
  summary.slots_rad = SlotsFromControls(spec, current);
  if (spec.layers.size() > 1) {
    summary.message = absl::StrCat("converged: ", spec.layers.size(), " layers, ",
                                   summary.evaluations, " evaluations");
  }
  return summary;
}

}  // namespace rotortrim::trim
