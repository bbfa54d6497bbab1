// 2-D section aerodynamics for the blade-element model: lift, drag and
// quarter-chord pitching-moment coefficients (dimensionless) against the
// angle of attack (radians, any finite value; periodic with period 2 pi) and
// the Mach number (dimensionless). Sources, table format and reverse-flow
// handling: docs/actuator_model.md.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "worker/aero/rotor_case.h"

namespace rotortrim::aero {

// Wraps an angle (radians) into (-pi, pi].
double WrapAngle(double angle_rad);

// Section coefficient source. Implementations are immutable after
// construction and safe to call from several threads.
class Airfoil {
 public:
  struct Coeffs {
    double cl = 0;  // lift, normal to the relative wind
    double cd = 0;  // drag, along the relative wind
    double cm = 0;  // quarter-chord pitching moment, + nose up (not used by the loads)
    // Slopes d/d alpha (per radian) at the queried point, at fixed Mach; for a
    // table, the slope of the interpolating segment.
    double dcl_dalpha = 0;
    double dcd_dalpha = 0;
    // The Mach number was outside the table's Mach range: the table was held
    // at its first or last column (counted in RotorResult.mach_clamped_count).
    bool mach_clamped = false;
  };
  virtual ~Airfoil() = default;
  virtual Coeffs At(double alpha_rad, double mach) const = 0;
};

// AirfoilSpec::Kind::kLinear: cl = a * alpha_m for |alpha_m| <= 45 deg, a
// flat-plate-like triangle wave beyond, where alpha_m is alpha mapped into
// (-90, 90] deg by adding or subtracting 180 deg (reverse flow). cd = cd0,
// cm = 0. Mach is ignored (never clamped). No stall.
class LinearAirfoil final : public Airfoil {
 public:
  LinearAirfoil(double lift_slope_per_rad, double cd0)
      : lift_slope_(lift_slope_per_rad), cd0_(cd0) {}
  Coeffs At(double alpha_rad, double mach) const override;

 private:
  double lift_slope_;
  double cd0_;
};

// One coefficient table of a C81 file: values[i * machs.size() + j] at
// alphas_deg[i], machs[j].
struct C81Table {
  std::vector<double> machs;       // strictly increasing
  std::vector<double> alphas_deg;  // strictly increasing, spanning -180..180
  std::vector<double> values;
  struct Sample {
    double value = 0;
    double slope_per_deg = 0;  // d value / d alpha of the interpolating segment
    bool mach_clamped = false;
  };
  // Bilinear interpolation in (alpha, Mach). A Mach outside the table holds
  // the end column and sets mach_clamped; alpha must lie in the table range.
  Sample At(double alpha_deg, double mach) const;
};

// Airfoil read from a C81 table file. Two layouts are accepted
// (docs/actuator_model.md, "C81 tables"):
//  * fixed format: header A30,6I2 (name, then Mach and angle counts of the CL,
//    CD and CM tables); each table a Mach row 7X,9F7.0 continued on lines
//    starting with 7 blanks, then per angle 10F7.0/(7X,9F7.0). Fields are read
//    by 7-character columns, so numbers may run together ("-1.161-1.161").
//  * free format: a header line whose last six whitespace-separated tokens are
//    the six counts (the rest is the name), then the same numbers in the same
//    order separated by white space, line breaks anywhere.
// The layout is chosen by the header: fixed when columns 31-42 hold six I2
// counts and nothing follows them. Errors are "FILE:LINE: message".
// The largest C81 table a file may declare: Mach count x angle count of each
// of CL, CD and CM at most this many values (8 MB of doubles). Larger
// header counts, or counts that ask for more numbers (free format) or lines
// (fixed format) than the file holds, are rejected before anything is
// allocated.
inline constexpr int kMaxC81TableValues = 1 << 20;

class C81Airfoil final : public Airfoil {
 public:
  // Parses C81 text; `source` names the file in error messages.
  static absl::StatusOr<C81Airfoil> Parse(std::string_view text, std::string_view source);
  // Reads and parses a file (NotFound if it cannot be opened).
  static absl::StatusOr<C81Airfoil> ReadFile(const std::string& path);

  C81Airfoil(const C81Airfoil& other);
  C81Airfoil(C81Airfoil&& other) noexcept;
  C81Airfoil& operator=(const C81Airfoil& other);
  C81Airfoil& operator=(C81Airfoil&& other) noexcept;

  // The values of interpolating lift(), drag() and moment() with
  // C81Table::At (to round-off), found faster: the angle and Mach intervals
  // come from direct-indexed bucket tables (no binary search), and when the
  // three tables share their grids (the usual case) the intervals are found
  // once and the three values are read from one packed array.
  Coeffs At(double alpha_rad, double mach) const override;
  // At for tables on uniform grids (uniform() true), inline so that the
  // element loop can call it directly (the same values as At).
  bool uniform() const { return uniform_alphas_ > 0; }
  Coeffs AtUniform(double alpha_rad, double mach) const {
    constexpr double kDegPerRad = 180.0 / std::numbers::pi;
    const double wrapped = alpha_rad > -std::numbers::pi && alpha_rad <= std::numbers::pi
                               ? alpha_rad
                               : WrapAngle(alpha_rad);
    const double a_deg = wrapped * kDegPerRad;
    const std::size_t nm = uniform_machs_;
    const double ta_full = (a_deg - alpha0_) * inv_h_alpha_;
    const std::size_t i =
        std::min(static_cast<std::size_t>(std::max(ta_full, 0.0)), uniform_alphas_ - 2);
    const double ta = ta_full - static_cast<double>(i);
    std::size_t j0 = 0, j1 = 0;
    double tm = 0;
    bool clamped = false;
    if (nm > 1) {
      if (mach < mach0_) {
        clamped = true;
      } else if (mach >= mach_last_) {
        j0 = j1 = nm - 1;  // the last column exactly, as C81Table::At gives
        clamped = mach > mach_last_;
      } else {
        const double tm_full = (mach - mach0_) * inv_h_mach_;
        j0 = std::min(static_cast<std::size_t>(tm_full), nm - 2);
        j1 = j0 + 1;
        tm = tm_full - static_cast<double>(j0);
      }
    } else {
      clamped = mach != mach0_;
    }
    return PackedCell(uniform_.data(), nm, i, j0, j1, tm, ta, inv_h_alpha_, clamped);
  }
  const std::string& name() const { return name_; }
  const C81Table& lift() const { return cl_; }
  const C81Table& drag() const { return cd_; }
  const C81Table& moment() const { return cm_; }

  // Interval lookup on a strictly increasing grid of >= 2 points: Find(q)
  // returns the k in [0, size - 2] with x[k] <= q < x[k + 1] (0 below the
  // grid, size - 2 at or above its last point), the same k as a binary
  // search, from a bucket of uniform width and a few comparisons.
  class GridIndex {
   public:
    GridIndex() = default;
    explicit GridIndex(const std::vector<double>& x);
    std::size_t Find(double q) const {
      const double t = (q - origin_) * inv_width_;
      std::size_t k = 0;
      if (t >= static_cast<double>(start_.size())) {
        k = n_ - 2;
      } else if (t > 0.0) {
        k = start_[static_cast<std::size_t>(t)];
        // A bucket is no wider than the narrowest interval: at most one grid
        // point lies inside it (branch-free step).
        k += static_cast<std::size_t>(k + 2 < n_ && x_[k + 1] <= q);
      }
      // Exact correction (a bucket edge may round either way): the result is
      // the k with x[k] <= q < x[k + 1], clamped to [0, n - 2].
      while (k + 2 < n_ && x_[k + 1] <= q) ++k;
      while (k > 0 && x_[k] > q) --k;
      return k;
    }

   private:
    const double* x_ = nullptr;
    std::size_t n_ = 0;
    double origin_ = 0, inv_width_ = 0;
    std::vector<unsigned> start_;  // per bucket: the interval of its left edge
  };

 private:
  // Bilinear read of the (cl, cd, cm) cell at angle row i, Mach columns j0/j1
  // of a packed array (3 values per grid point, Mach fastest), with weights
  // tm (Mach) and ta (angle) and 1 / (angle spacing in degrees) inv_da.
  static Coeffs PackedCell(const double* packed, std::size_t nm, std::size_t i, std::size_t j0,
                           std::size_t j1, double tm, double ta, double inv_da, bool clamped) {
    constexpr double kDegPerRad = 180.0 / std::numbers::pi;
    const double* r0 = packed + 3 * (i * nm + j0);
    const double* r1 = packed + 3 * (i * nm + j1);
    const double* n0 = r0 + 3 * nm;
    const double* n1 = r1 + 3 * nm;
    double value[3], slope[3];
    for (int t = 0; t < 3; ++t) {
      const double lo = r0[t] + tm * (r1[t] - r0[t]);
      const double hi = n0[t] + tm * (n1[t] - n0[t]);
      value[t] = lo + ta * (hi - lo);
      slope[t] = (hi - lo) * inv_da;
    }
    Coeffs c;
    c.cl = value[0];
    c.cd = value[1];
    c.cm = value[2];
    c.dcl_dalpha = slope[0] * kDegPerRad;
    c.dcd_dalpha = slope[1] * kDegPerRad;
    c.mach_clamped = clamped;
    return c;
  }
  C81Airfoil() = default;
  void BuildIndex();  // after parsing, copying or moving (the indexes point into the tables)
  void BuildUniform();

  std::string name_;
  C81Table cl_, cd_, cm_;
  GridIndex alpha_[3], mach_[3];  // cl, cd, cm (Mach: only tables with >= 2 Mach numbers)
  bool shared_grid_ = false;      // the three tables have identical angle and Mach grids
  // Shared grids: per (angle i, Mach j) the cl, cd, cm values side by side,
  // packed_[(i * machs + j) * 3 + t], and the reciprocal interval widths.
  std::vector<double> packed_, inv_dalpha_, inv_dmach_;
  // Shared grids whose angles and Mach numbers all lie on uniform grids of
  // steps h_alpha, h_mach (the builtin table: 1 deg, 0.05): the table
  // resampled there (bilinear, so the interpolated function is unchanged to
  // round-off), uniform_[(i * uniform_machs_ + j) * 3 + t], and indexed by
  // arithmetic alone.
  std::vector<double> uniform_;
  std::size_t uniform_alphas_ = 0, uniform_machs_ = 0;
  double alpha0_ = 0, inv_h_alpha_ = 0, mach0_ = 0, mach_last_ = 0, inv_h_mach_ = 0;
};

// Names of the builtin airfoils ("naca0012"): C81 tables shipped in
// cases/airfoils/ and embedded into the library at build time.
const std::vector<std::string>& BuiltinAirfoilNames();

// The text of a shipped builtin C81 table, empty if the name is unknown.
std::string_view BuiltinAirfoilText(std::string_view name);

// Builds the airfoil of an AirfoilSpec. `field` names the spec in messages,
// e.g. "rotors[0].airfoil". InvalidArgument for bad parameters, unknown
// builtin names or malformed C81 files; NotFound for unreadable files.
// Builtin tables are parsed once per process and shared.
absl::StatusOr<std::shared_ptr<const Airfoil>> MakeAirfoil(const AirfoilSpec& spec,
                                                           std::string_view field);

}  // namespace rotortrim::aero
