// Biot-Savart kernel of the free-wake model (docs/unsteady_model.md): the
// velocity (m/s) induced at target points (m) by straight vortex segments of
// circulation Gamma (m^2/s) with a viscous core of radius r_c (m). Sources are
// held as a structure of arrays so that the inner loop over segments
// vectorizes; the kernel is compiled for several vector ISAs and dispatches at
// run time. The order of the additions for one target depends only on the
// segment list, so any split of the targets gives bitwise-identical results.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/model_settings.h"

namespace rotortrim::aero {

using core::VortexCore;

// Oseen's constant alpha of the Lamb-Oseen core and of Squire's core growth.
inline constexpr double kOseenAlpha = 1.25643;

// Straight segments from a to b = a + d, SoA. Segment k induces the velocity
// of a vortex of strength gamma[k] directed from a to b (right-hand rule).
// Arrays are padded with zero-strength segments to a multiple of kLanes.
class VortexSegments {
 public:
  static constexpr int kLanes = 8;

  void Clear();
  void Reserve(int n);
  // Adds a segment; core radius squared rc2 (m^2) > 0.
  void Add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gamma, double rc2);
  // Call after the last Add and before evaluating: pads to kLanes.
  void Finish();
  int size() const { return count_; }  // real segments
  int padded_size() const { return static_cast<int>(ax.size()); }

  // Per segment: start point, direction vector d = b - a, d.d, gamma / (4 pi),
  // rc^2, and rc^4 |d|^4 (Vatistas regularization).
  std::vector<double> ax, ay, az, dx, dy, dz, d2, g4pi, rc2, q;

 private:
  int count_ = 0;
};

// Adds to (ux, uy, uz)[i], i in [begin, end), the velocity induced at the
// targets (tx, ty, tz)[i] by all segments. `segments` must be Finish()ed.
void AddInducedVelocity(const VortexSegments& segments, VortexCore core, const double* tx,
                        const double* ty, const double* tz, int begin, int end, double* ux,
                        double* uy, double* uz);

// Velocity induced at p by one segment a -> b (reference implementation, no
// vectorization; same formulas).
Eigen::Vector3d SegmentVelocity(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gamma,
                                double rc2, const Eigen::Vector3d& p, VortexCore core);

// Floating-point operations counted per Vatistas interaction (adds, multiplies,
// one per sqrt and division), for the benchmark figures.
inline constexpr int kFlopsPerInteraction = 52;

}  // namespace rotortrim::aero
