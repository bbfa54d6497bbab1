#include "client/plot.h"

#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "proto/convert/wire.h"
#include "server/trim/trim_spec.h"

namespace rotortrim::client {
namespace {

// "CFY" for a total, "upper.CMY" for one rotor's share.
std::string TargetName(const v1::Target& t) {
  return t.rotor().empty() ? t.load() : absl::StrCat(t.rotor(), ".", t.load());
}

// The tolerance of target `t` in layer `layer`: the layer's own when it sets
// one, else the request's (as proto/convert applies them).
double Tolerance(const v1::TrimRequest& req, int layer, const v1::Target& t) {
  const bool force = t.load().size() == 3 && t.load()[1] == 'F';
  double tol = force ? req.tolerance().force() : req.tolerance().moment();
  if (layer >= 0 && layer < req.layers_size() && req.layers(layer).has_tolerance()) {
    const v1::Tolerance& lt = req.layers(layer).tolerance();
    const double v = force ? lt.force() : lt.moment();
    if (v > 0) tol = v;
  }
  return tol;
}

std::string LayerName(const v1::Job& job, int layer) {
  std::string model;
  if (layer < job.request().layers_size()) model = job.request().layers(layer).model();
  if (model.empty() && layer < job.layers_size()) model = job.layers(layer).model();
  return model.empty() ? absl::StrCat("layer ", layer + 1)
                       : absl::StrCat("layer ", layer + 1, ", ", model);
}

// The index of `name` in `names`, appended when new.
int IndexOf(std::vector<std::string>* names, const std::string& name) {
  for (size_t i = 0; i < names->size(); ++i) {
    if ((*names)[i] == name) return static_cast<int>(i);
  }
  names->push_back(name);
  return static_cast<int>(names->size()) - 1;
}

Series NewSeries(std::string title, int colour, int style) {
  Series s;
  s.title = std::move(title);
  s.colour = colour;
  s.style = style;
  return s;
}

}  // namespace

absl::StatusOr<Figure> ConvergenceFigure(const v1::Job& job) {
  if (job.history_size() == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("job ", job.id(), " (", convert::JobStatusName(job.status()),
                     ") has no Newton iteration recorded yet: nothing to plot"));
  }
  const v1::TrimRequest& req = job.request();
  Figure f;
  f.title = absl::StrCat("job ", job.id(), ", case ", req.case_().name(), ": convergence (",
                         convert::JobStatusName(job.status()), ")");
  Panel residuals;
  residuals.title = "each target's |target - computed| / tolerance (converged at or below 1)";
  residuals.xlabel = "evaluations spent (count)";
  residuals.ylabel = "|residual| / tolerance (-)";
  residuals.log_y = true;
  residuals.hline = 1.0;
  residuals.hline_title = "tolerance";
  Panel controls;
  controls.title = "free controls at each Newton iterate";
  controls.xlabel = residuals.xlabel;
  controls.ylabel = "control (deg)";

  // Series by (layer, target) and (layer, control), in the order first seen.
  std::map<std::pair<int, int>, size_t> residual_series, control_series;
  std::vector<std::string> control_names;
  double spent = 0;
  for (const v1::IterationRecord& r : job.history()) {
    spent += r.evaluations();
    const int layer = r.layer();
    for (int i = 0; i < r.residuals_size() && i < req.targets_size(); ++i) {
      auto [it, added] = residual_series.try_emplace({layer, i}, residuals.series.size());
      if (added) {
        residuals.series.push_back(
            NewSeries(absl::StrCat(TargetName(req.targets(i)), " (", LayerName(job, layer), ")"),
                      i + 1, layer));
      }
      Series& s = residuals.series[it->second];
      s.x.push_back(spent);
      s.y.push_back(std::abs(r.residuals(i)) / Tolerance(req, layer, req.targets(i)));
    }
    for (const v1::ControlValue& c : r.controls()) {
      if (c.frozen()) continue;
      const int k = IndexOf(&control_names, c.name());
      auto [it, added] = control_series.try_emplace({layer, k}, controls.series.size());
      if (added) {
        controls.series.push_back(
            NewSeries(absl::StrCat(c.name(), " (", LayerName(job, layer), ")"), k + 1, layer));
      }
      Series& s = controls.series[it->second];
      s.x.push_back(spent);
      s.y.push_back(c.value_deg());
    }
  }
  f.panels = {std::move(residuals), std::move(controls)};
  return f;
}

absl::StatusOr<Figure> SweepFigure(const SweepPlan& plan, const SweepState& state,
                                   const std::string& x_key, const std::string& case_name) {
  std::vector<std::string> keys;
  for (const SweepAxis& a : state.spec.axes) keys.push_back(a.key);
  if (keys.empty() || plan.points.empty()) {
    return absl::InvalidArgumentError("the sweep has no swept key: nothing to plot against");
  }
  const std::string key = !x_key.empty() ? x_key : state.spec.zip ? keys.front() : keys.back();
  size_t axis = keys.size();
  for (size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == key) axis = i;
  }
  if (axis == keys.size()) {
    return absl::InvalidArgumentError(absl::StrCat("--x ", key, ": not a swept key of this sweep (",
                                                   absl::StrJoin(keys, ", "), ")"));
  }
  Figure f;
  Panel controls;
  controls.title = "trimmed free controls";
  controls.xlabel = KeyLabel(key);
  controls.ylabel = "control (deg)";
  Panel loads;
  loads.title = "loads at the trimmed controls (wind frame, the case's normalization)";
  loads.xlabel = controls.xlabel;
  loads.ylabel = "load coefficient (-)";

  // One group per combination of the other keys' values (a grid); a zip
  // sweep's keys move together, so it is one group.
  std::vector<std::string> groups, control_names;
  std::map<std::pair<int, int>, size_t> control_series, load_series;
  int converged = 0;
  for (size_t i = 0; i < plan.points.size() && i < state.points.size(); ++i) {
    const SweepPoint& point = plan.points[i];
    const PointRecord& p = state.points[i];
    if (axis >= point.values.size()) continue;
    double x = 0;
    if (!absl::SimpleAtod(point.values[axis].second, &x) || !std::isfinite(x)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--x ", key, ": point ", i, " has the value '", point.values[axis].second,
                       "', not a number; plot against a numeric key (--x KEY)"));
    }
    if (p.state != PointState::kFinished || p.status != "converged") continue;
    ++converged;
    std::vector<std::string> others;
    if (!state.spec.zip) {
      for (size_t k = 0; k < point.values.size(); ++k) {
        if (k != axis)
          others.push_back(absl::StrCat(point.values[k].first, "=", point.values[k].second));
      }
    }
    const int group = IndexOf(&groups, absl::StrJoin(others, ", "));
    const std::string suffix = groups[group].empty() ? "" : absl::StrCat(" (", groups[group], ")");
    for (const auto& [name, value] : p.controls) {
      const int c = IndexOf(&control_names, name);
      auto [it, added] = control_series.try_emplace({group, c}, controls.series.size());
      if (added) {
        controls.series.push_back(NewSeries(name + suffix, c + 1, group));
      }
      controls.series[it->second].x.push_back(x);
      controls.series[it->second].y.push_back(value);
    }
    for (int l = 0; l < static_cast<int>(trim::kLoadNames.size()); ++l) {
      const auto v = p.loads.find(trim::kLoadNames[l]);
      if (v == p.loads.end()) continue;
      auto [it, added] = load_series.try_emplace({group, l}, loads.series.size());
      if (added) {
        loads.series.push_back(NewSeries(trim::kLoadNames[l] + suffix, l + 1, group));
      }
      loads.series[it->second].x.push_back(x);
      loads.series[it->second].y.push_back(v->second);
    }
  }
  if (converged == 0) {
    return absl::FailedPreconditionError(absl::StrCat("no point of the sweep has converged yet (",
                                                      state.points.size(),
                                                      " points): nothing to plot"));
  }
  f.title = absl::StrCat("sweep of case ", case_name, " over ", key, ": ", converged, " of ",
                         state.points.size(), " points converged");
  f.panels = {std::move(controls), std::move(loads)};
  return f;
}

std::string KeyLabel(const std::string& key) {
  // The unit of the key's last part, as docs/case_file.md gives them.
  static const std::map<std::string, std::string> kUnits = {
      {"advance_ratio", "-"},    {"speed", "m/s"},       {"density", "kg/m^3"},
      {"speed_of_sound", "m/s"}, {"radius", "m"},        {"chord", "m"},
      {"twist", "deg"},          {"root_cutout", "r/R"}, {"tip_mach", "-"},
      {"rpm", "rev/min"},        {"blades", "-"},        {"hinge_offset", "e/R"},
      {"lock_number", "-"},      {"dpsi", "deg"},        {"jacobian_step", "deg"},
      {"step_limit", "deg"}};
  const size_t dot = key.find('.');
  const std::string head = key.substr(0, dot);
  std::string unit;
  if (head == "controls") {
    unit = "deg";  // controls.ROTOR.VAR.value | .init
  } else if (head == "targets" || head == "tolerance") {
    unit = "-";  // load coefficients
  } else {
    const size_t last = key.rfind('.');
    const auto it = kUnits.find(last == std::string::npos ? key : key.substr(last + 1));
    if (it != kUnits.end()) unit = it->second;
  }
  return unit.empty() ? key : absl::StrCat(key, " (", unit, ")");
}

}  // namespace rotortrim::client
