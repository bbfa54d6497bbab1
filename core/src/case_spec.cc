#include "core/case_spec.h"

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <limits>

namespace rotortrim::core {

double RadialDistribution::At(double r_over_r_query) const {
  // Malformed distributions are rejected by core::ValidateCase (and the
  // models' ValidateActuatorInputs); if one is used anyway the result is NaN
  // rather than a plausible-looking number.
  if (value.empty() || r_over_r.size() != value.size()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (value.size() == 1 || r_over_r_query <= r_over_r.front()) return value.front();
  if (r_over_r_query >= r_over_r.back()) return value.back();
  // First node strictly greater than the query: the query lies in [k-1, k).
  const auto upper = std::upper_bound(r_over_r.begin(), r_over_r.end(), r_over_r_query);
  const std::size_t k = static_cast<std::size_t>(std::distance(r_over_r.begin(), upper));
  const double x0 = r_over_r[k - 1];
  const double x1 = r_over_r[k];
  const double t = (r_over_r_query - x0) / (x1 - x0);
  return value[k - 1] + t * (value[k] - value[k - 1]);
}

double RotorSpec::TwistAt(double r_over_r) const {
  if (twist_table_rad.r_over_r.empty()) return twist_linear_rad * r_over_r;
  return twist_table_rad.At(r_over_r);
}

}  // namespace rotortrim::core
