#include "worker/aero/vortex_kernel.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace rotortrim::aero {
namespace {

constexpr int W = VortexSegments::kLanes;
// Added to |r|^2 before the square root: keeps a target on a segment end point
// finite (its velocity is then exactly 0 from that segment: r1 x d = 0).
constexpr double kEps2 = 1e-24;  // m^2

// Lamb-Oseen factor (1 - exp(-x)) / c2 with x = alpha c2 / (d2 rc2), finite at c2 -> 0.
inline double LambOseenFactor(double c2, double d2, double rc2) {
  const double k = kOseenAlpha / (d2 * rc2);
  const double x = k * c2;
  if (x < 1e-8) return k * (1.0 - 0.5 * x);
  return -std::expm1(-x) / c2;
}

}  // namespace

void VortexSegments::Clear() {
  for (std::vector<double>* v : {&ax, &ay, &az, &dx, &dy, &dz, &d2, &g4pi, &rc2, &q}) v->clear();
  count_ = 0;
}

void VortexSegments::Reserve(int n) {
  for (std::vector<double>* v : {&ax, &ay, &az, &dx, &dy, &dz, &d2, &g4pi, &rc2, &q}) {
    v->reserve(static_cast<std::size_t>(n + W));
  }
}

void VortexSegments::Add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gamma,
                         double core2) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  ax.push_back(a.x());
  ay.push_back(a.y());
  az.push_back(a.z());
  dx.push_back(d.x());
  dy.push_back(d.y());
  dz.push_back(d.z());
  // A zero-length segment induces nothing; keep the arithmetic finite.
  d2.push_back(dd > 0.0 ? dd : 1.0);
  g4pi.push_back(dd > 0.0 ? gamma / (4.0 * std::numbers::pi) : 0.0);
  rc2.push_back(core2);
  q.push_back(dd > 0.0 ? core2 * core2 * dd * dd : 1.0);
  ++count_;
}

void VortexSegments::Finish() {
  while (ax.size() % W != 0) {
    ax.push_back(0.0);
    ay.push_back(0.0);
    az.push_back(0.0);
    dx.push_back(1.0);
    dy.push_back(0.0);
    dz.push_back(0.0);
    d2.push_back(1.0);
    g4pi.push_back(0.0);
    rc2.push_back(1.0);
    q.push_back(1.0);
  }
}

namespace {

// One clone per instruction set, chosen at load time by an ifunc resolver.
// ThreadSanitizer's instrumentation of the resolver runs before its runtime
// is up (the process crashes at load), so its builds have one version.
#if defined(__SANITIZE_THREAD__)
#define ROTORTRIM_KERNEL_CLONES
#else
#define ROTORTRIM_KERNEL_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif

// Vatistas (n = 2) kernel, lanes of W segments accumulated separately and
// summed in a fixed order.
ROTORTRIM_KERNEL_CLONES void VatistasLoop(const VortexSegments& s, const double* tx,
                                          const double* ty, const double* tz, int begin, int end,
                                          double* ux, double* uy, double* uz) {
  const int n = s.padded_size();
  const double* __restrict ax = s.ax.data();
  const double* __restrict ay = s.ay.data();
  const double* __restrict az = s.az.data();
  const double* __restrict dx = s.dx.data();
  const double* __restrict dy = s.dy.data();
  const double* __restrict dz = s.dz.data();
  const double* __restrict d2 = s.d2.data();
  const double* __restrict g4 = s.g4pi.data();
  const double* __restrict q = s.q.data();
  for (int i = begin; i < end; ++i) {
    const double px = tx[i], py = ty[i], pz = tz[i];
    double vx[W] = {}, vy[W] = {}, vz[W] = {};
    for (int j = 0; j < n; j += W) {
#pragma GCC unroll 8
      for (int l = 0; l < W; ++l) {
        const int k = j + l;
        const double r1x = px - ax[k], r1y = py - ay[k], r1z = pz - az[k];
        const double r2x = r1x - dx[k], r2y = r1y - dy[k], r2z = r1z - dz[k];
        // r1 x r2 = d x r1
        const double cx = dy[k] * r1z - dz[k] * r1y;
        const double cy = dz[k] * r1x - dx[k] * r1z;
        const double cz = dx[k] * r1y - dy[k] * r1x;
        const double c2 = cx * cx + cy * cy + cz * cz;
        const double n1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z + kEps2);
        const double n2 = std::sqrt(r2x * r2x + r2y * r2y + r2z * r2z + kEps2);
        const double dr1 = dx[k] * r1x + dy[k] * r1y + dz[k] * r1z;
        const double dr2 = dr1 - d2[k];
        const double den = std::sqrt(c2 * c2 + q[k]);
        const double kk = g4[k] * (dr1 * n2 - dr2 * n1) / (n1 * n2 * den);
        vx[l] += kk * cx;
        vy[l] += kk * cy;
        vz[l] += kk * cz;
      }
    }
    double sx = 0, sy = 0, sz = 0;
    for (int l = 0; l < W; ++l) {
      sx += vx[l];
      sy += vy[l];
      sz += vz[l];
    }
    ux[i] += sx;
    uy[i] += sy;
    uz[i] += sz;
  }
}

void LambOseenLoop(const VortexSegments& s, const double* tx, const double* ty, const double* tz,
                   int begin, int end, double* ux, double* uy, double* uz) {
  const int n = s.padded_size();
  for (int i = begin; i < end; ++i) {
    const double px = tx[i], py = ty[i], pz = tz[i];
    double sx = 0, sy = 0, sz = 0;
    for (int k = 0; k < n; ++k) {
      const double r1x = px - s.ax[k], r1y = py - s.ay[k], r1z = pz - s.az[k];
      const double r2x = r1x - s.dx[k], r2y = r1y - s.dy[k], r2z = r1z - s.dz[k];
      const double cx = s.dy[k] * r1z - s.dz[k] * r1y;
      const double cy = s.dz[k] * r1x - s.dx[k] * r1z;
      const double cz = s.dx[k] * r1y - s.dy[k] * r1x;
      const double c2 = cx * cx + cy * cy + cz * cz;
      const double n1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z + kEps2);
      const double n2 = std::sqrt(r2x * r2x + r2y * r2y + r2z * r2z + kEps2);
      const double dr1 = s.dx[k] * r1x + s.dy[k] * r1y + s.dz[k] * r1z;
      const double dr2 = dr1 - s.d2[k];
      const double kk =
          s.g4pi[k] * (dr1 * n2 - dr2 * n1) / (n1 * n2) * LambOseenFactor(c2, s.d2[k], s.rc2[k]);
      sx += kk * cx;
      sy += kk * cy;
      sz += kk * cz;
    }
    ux[i] += sx;
    uy[i] += sy;
    uz[i] += sz;
  }
}

}  // namespace

void AddInducedVelocity(const VortexSegments& segments, VortexCore core, const double* tx,
                        const double* ty, const double* tz, int begin, int end, double* ux,
                        double* uy, double* uz) {
  if (begin >= end || segments.size() == 0) return;
  if (core == VortexCore::kLambOseen) {
    LambOseenLoop(segments, tx, ty, tz, begin, end, ux, uy, uz);
  } else {
    VatistasLoop(segments, tx, ty, tz, begin, end, ux, uy, uz);
  }
}

Eigen::Vector3d SegmentVelocity(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gamma,
                                double rc2, const Eigen::Vector3d& p, VortexCore core) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  if (!(dd > 0.0)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d r1 = p - a, r2 = p - b;
  const Eigen::Vector3d c = d.cross(r1);
  const double c2 = c.squaredNorm();
  const double n1 = std::sqrt(r1.squaredNorm() + kEps2), n2 = std::sqrt(r2.squaredNorm() + kEps2);
  const double dr1 = d.dot(r1), dr2 = d.dot(r2);
  const double g = gamma / (4.0 * std::numbers::pi);
  double k;
  if (core == VortexCore::kLambOseen) {
    k = g * (dr1 * n2 - dr2 * n1) / (n1 * n2) * LambOseenFactor(c2, dd, rc2);
  } else {
    k = g * (dr1 * n2 - dr2 * n1) / (n1 * n2 * std::sqrt(c2 * c2 + rc2 * rc2 * dd * dd));
  }
  return k * c;
}

}  // namespace rotortrim::aero
