#include "worker/aero/interference.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "worker/aero/transforms.h"

namespace rotortrim::aero {

absl::StatusOr<WakeGraph> DetectWakeInterference(const CaseSpec& spec,
                                                 const std::vector<RotorControls>& controls,
                                                 InterferenceKind kind) {
  const int n = static_cast<int>(spec.rotors.size());
  WakeGraph g;
  g.sources.assign(static_cast<std::size_t>(n), {});
  if (kind == InterferenceKind::kAuto || kind == InterferenceKind::kMutual) {
    const double cos_tol = std::cos(kWakeAxisToleranceRad);
    for (int j = 0; j < n; ++j) {    // receiver
      for (int i = 0; i < n; ++i) {  // source
        if (i == j) continue;
        const RotorSpec& src = spec.rotors[i];
        const RotorSpec& rec = spec.rotors[j];
        const Eigen::Vector3d si = ShaftAxis(controls[i].shaft);
        const Eigen::Vector3d sj = ShaftAxis(controls[j].shaft);
        if (si.dot(sj) < cos_tol) continue;
        const Eigen::Vector3d delta = Eigen::Vector3d(rec.hub_m[0], rec.hub_m[1], rec.hub_m[2]) -
                                      Eigen::Vector3d(src.hub_m[0], src.hub_m[1], src.hub_m[2]);
        const double below = -delta.dot(si);  // receiver distance below the source disk
        if (!(below > 1e-6 * src.radius_m) || !(delta.dot(sj) < 0.0)) continue;
        const double lateral = (delta + below * si).norm();
        if (!(lateral < src.radius_m + rec.radius_m)) continue;
        g.sources[j].push_back(i);
      }
    }
  }
  // Kahn's algorithm, lowest case index first.
  std::vector<int> pending(static_cast<std::size_t>(n), 0);
  for (int j = 0; j < n; ++j) pending[j] = static_cast<int>(g.sources[j].size());
  std::vector<bool> done(static_cast<std::size_t>(n), false);
  for (int step = 0; step < n; ++step) {
    int next = -1;
    for (int j = 0; j < n && next < 0; ++j) {
      if (!done[j] && pending[j] == 0) next = j;
    }
    if (next < 0) {
      std::string members;
      for (int j = 0; j < n; ++j) {
        if (!done[j]) members += absl::StrCat(members.empty() ? "" : ", ", "rotors[", j, "]");
      }
      return absl::InvalidArgumentError(
          absl::StrCat("options.interference: the wakes of ", members,
                       " reach each other in a cycle; set options.interference to kNone"));
    }
    done[next] = true;
    g.order.push_back(next);
    for (int j = 0; j < n; ++j) {
      for (int s : g.sources[j]) {
        if (s == next) --pending[j];
      }
    }
  }
  return g;
}

WakeFootprint ComputeWakeFootprint(const WakeSource& source, const Eigen::Vector3d& receiver_hub,
                                   const Eigen::Vector3d& receiver_axis, WakeModel model) {
  WakeFootprint f;
  if (!(source.lambda > 0.0)) return f;
  const Eigen::Vector3d dir =
      (-source.lambda * source.shaft_axis + source.mu * source.inplane).normalized();
  const double approach = dir.dot(receiver_axis);
  const double plane = (receiver_hub - source.hub).dot(receiver_axis);
  if (!(approach < 0.0) || !(plane < 0.0)) return f;
  const double t = plane / approach;
  f.center = source.hub + t * dir;
  const double d = -(receiver_hub - source.hub).dot(source.shaft_axis);
  const double r = source.radius_m;
  const double factor = model == WakeModel::kFullyDeveloped ? 2.0 : 1.0 + d / std::hypot(d, r);
  f.radius_m = r / std::sqrt(factor);
  f.velocity = -factor * source.lambda_induced * source.tip_speed_m_s * source.shaft_axis;
  f.present = true;
  return f;
}

WakeFootprint ComputeUpstreamFootprint(const WakeSource& lower, const Eigen::Vector3d& upper_hub,
                                       const Eigen::Vector3d& upper_axis) {
  WakeFootprint f;
  if (!(lower.lambda_induced > 0.0)) return f;
  const double d = (upper_hub - lower.hub).dot(lower.shaft_axis);  // upper disk above the lower
  const double along = lower.shaft_axis.dot(upper_axis);
  if (!(d > 0.0) || !(along > 0.0)) return f;
  const double t = (upper_hub - lower.hub).dot(upper_axis) / along;
  f.center = lower.hub + t * lower.shaft_axis;
  const double r = lower.radius_m;
  const double factor = 1.0 - d / std::hypot(d, r);
  f.radius_m = r;
  f.velocity = -factor * lower.lambda_induced * lower.tip_speed_m_s * lower.shaft_axis;
  f.present = true;
  return f;
}

double WakeCoverage(double distance_m, double radius_m, double width_m) {
  const double u = (radius_m - distance_m) / width_m + 0.5;
  return std::min(1.0, std::max(0.0, u));
}

}  // namespace rotortrim::aero
