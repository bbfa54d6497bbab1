#include "worker/aero/interference.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <vector>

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

namespace {

// Normal velocity (along the ring's normal, right-handed circulation) of a
// ring of radius 1 and unit circulation at axial offset z and radial distance
// rho from its centre.
double RingNormalVelocity(double z, double rho) {
  const double a = (1.0 + rho) * (1.0 + rho) + z * z;
  const double b = (1.0 - rho) * (1.0 - rho) + z * z;
  const double k = std::sqrt(std::min(1.0, 4.0 * rho / a));
  return (std::comp_ellint_1(k) + (1.0 - rho * rho - z * z) / b * std::comp_ellint_2(k)) /
         (2.0 * std::numbers::pi * std::sqrt(a));
}

// Mean normal velocity over a coaxial disk of radius 1 at axial offset z > 0
// from a ring of radius 1 and unit circulation: the flux 2 pi psi through it
// (psi the ring's Stokes stream function at the rim) over the area pi.
double RingDiskMeanVelocity(double z) {
  const double k2 = 4.0 / (4.0 + z * z);
  const double k = std::sqrt(k2);
  return ((2.0 / k - k) * std::comp_ellint_1(k) - 2.0 / k * std::comp_ellint_2(k)) /
         std::numbers::pi;
}

constexpr double kGaussX[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                               0.7966664774136267,  0.9602898564975363};
constexpr double kGaussW[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066698423095,
                               0.3626837833783620, 0.3626837833783620, 0.3137066698423095,
                               0.2223810344533745, 0.1012285362903763};

// Integral over the rings' distance l in [0, inf) of f(l): l = u / (1 - u),
// 8-point Gauss-Legendre on u-panels of width `width`, `fine` for u < 0.1
// (the rings nearest the disk).
template <typename F>
double IntegrateOverRings(const F& f, double width, double fine) {
  double sum = 0.0;
  for (double u0 = 0.0; u0 < 1.0;) {
    const double u1 = std::min(1.0, u0 + (u0 < 0.1 ? fine : width));
    const double mid = 0.5 * (u0 + u1), half = 0.5 * (u1 - u0);
    for (int q = 0; q < 8; ++q) {
      const double u = mid + half * kGaussX[q];
      const double one_minus = 1.0 - u;
      sum += half * kGaussW[q] * f(u / one_minus) / (one_minus * one_minus);
    }
    u0 = u1;
  }
  return sum;
}

// SkewedCylinderNormalVelocity with u-panels of at most `width`.
double SkewedCylinderNormalVelocityAt(double h, double x, double z, double chi_rad, double width) {
  const double c = std::cos(chi_rad), s = std::sin(chi_rad);
  // The ring at distance l along the wake lies h + l cos chi below the
  // point, its centre l sin chi along z (downstream); the field is even in
  // the axial offset.
  auto at = [&](double l) { return RingNormalVelocity(h + l * c, std::hypot(x, z - l * s)); };
  const double fine = std::clamp(0.25 * h, 1e-3, width);
  return IntegrateOverRings(at, fine, fine);
}

}  // namespace

double SkewedCylinderNormalVelocity(double h, double x, double z, double chi_rad) {
  return SkewedCylinderNormalVelocityAt(h, x, z, chi_rad, 0.01);
}

namespace {

// What the mutual model needs of a rotor spacing h (in radii): the disk mean
// and the fore-aft gradient table. Both depend on h alone, the same in every
// pass and evaluation of a case, so they are computed once per spacing and
// kept, process-wide (bounded; the same values on every rank).
struct SpacingTables {
  double mean = 0;
  std::vector<double> gradient;  // at skews 0, 2, ..., 90 deg
};
constexpr int kGradientSteps = 45;  // 2 deg of skew

SpacingTables ComputeSpacingTables(double h) {
  SpacingTables t;
  t.mean = IntegrateOverRings([&](double l) { return RingDiskMeanVelocity(h + l); }, 0.02,
                              std::clamp(0.25 * h, 1e-3, 0.02));
  t.gradient.assign(kGradientSteps + 1, 0.0);
  for (int i = 1; i <= kGradientSteps; ++i) {
    const double chi = 0.5 * std::numbers::pi * i / kGradientSteps;
    double num = 0.0, den = 0.0;
    for (double z : {-0.7, -0.35, 0.35, 0.7}) {
      num += z * SkewedCylinderNormalVelocityAt(h, 0.0, z, chi, 0.02);
      den += z * z;
    }
    t.gradient[i] = num / den;
  }
  return t;
}

// Shared so that an entry evicted by another thread stays valid for its reader.
std::shared_ptr<const SpacingTables> TablesFor(double h) {
  static std::mutex mu;
  static std::map<double, std::shared_ptr<const SpacingTables>> cache;
  std::lock_guard lock(mu);
  auto it = cache.find(h);
  if (it != cache.end()) return it->second;
  if (cache.size() >= 64) cache.erase(cache.begin());  // bounded; entries are small
  auto t = std::make_shared<const SpacingTables>(ComputeSpacingTables(h));
  cache.emplace(h, t);
  return t;
}

}  // namespace

double CylinderDiskMeanVelocity(double h) { return TablesFor(h)->mean; }

double CylinderForeAftGradient(double h, double chi_rad) {
  const std::shared_ptr<const SpacingTables> tables = TablesFor(h);
  const std::vector<double>& table = tables->gradient;
  const double at =
      std::clamp(chi_rad, 0.0, 0.5 * std::numbers::pi) / (0.5 * std::numbers::pi) * kGradientSteps;
  const int i = std::min(kGradientSteps - 1, static_cast<int>(at));
  const double frac = at - i;
  return (1.0 - frac) * table[i] + frac * table[i + 1];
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
  const double factor = 2.0 * CylinderDiskMeanVelocity(d / r);
  const double v_i = lower.lambda_induced * lower.tip_speed_m_s;
  f.radius_m = r;
  f.velocity = -factor * v_i * lower.shaft_axis;
  // Skewed wake: more downwash downstream, along the wake's in-plane direction.
  const double chi = std::atan2(std::abs(lower.mu), std::max(lower.lambda, 0.0));
  if (chi > 0.0) {
    f.gradient_dir = lower.mu >= 0.0 ? lower.inplane : Eigen::Vector3d(-lower.inplane);
    f.velocity_gradient = -2.0 * CylinderForeAftGradient(d / r, chi) * v_i / r * lower.shaft_axis;
  }
  f.present = true;
  return f;
}

double WakeCoverage(double distance_m, double radius_m, double width_m) {
  const double u = (radius_m - distance_m) / width_m + 0.5;
  return std::min(1.0, std::max(0.0, u));
}

}  // namespace rotortrim::aero
