#include "worker/aero/unsteady_model.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "worker/aero/blade_sections.h"
#include "worker/aero/flapping.h"
#include "worker/aero/transforms.h"

namespace rotortrim::aero {
namespace {

// Segments per revolution of the far-wake helices (AddFarWake).
constexpr int kFarWakeSegmentsPerRevolution = 12;

// The blade's own first trailed segments at its own collocation points
// (UnsteadyOptions::panel_core_at_own_blade; docs/unsteady_model.md, "Core"):
// core radius a quarter of the collocation point's panel width, widened
// towards the filament core where a segment passes nearer than half a panel,
// in reverse flow and in stall.
constexpr double kOwnCorePanelFraction = 0.25;
// Blend to the filament core over 0 <= U_T,kin <= this fraction of Omega R
// (U_T,kin the section's tangential speed from rotation and freestream).
constexpr double kOwnCoreReverseFlowBlend = 0.1;
// Blend to the filament core as the section's lift slope, the secant over
// alpha -/+ kOwnCoreSlopeWindow, falls from kOwnCoreAttachedSlope (per rad,
// half the thin-airfoil 2 pi) to kOwnCoreStalledSlope.
constexpr double kOwnCoreAttachedSlope = std::numbers::pi;
constexpr double kOwnCoreStalledSlope = 0.0;
constexpr double kOwnCoreSlopeWindow = 2.0 * std::numbers::pi / 180.0;

// 0 at x <= 0, 1 at x >= 1, C1-smooth between.
double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

absl::Status Invalid(const char* field, const char* requirement, double got) {
  return absl::InvalidArgumentError(
      absl::StrCat("unsteady.", field, " must be ", requirement, " (got ", got, ")"));
}

}  // namespace

SpanStations MakeSpanStations(double x0, int panels, SpanSpacing spacing) {
  SpanStations st;
  const double dx = (1.0 - x0) / panels;
  for (int k = 0; k <= panels; ++k) {
    st.nodes.push_back(spacing == SpanSpacing::kCosine
                           ? x0 + (1.0 - x0) * 0.5 * (1.0 - std::cos(std::numbers::pi * k / panels))
                           : x0 + k * dx);
  }
  if (spacing == SpanSpacing::kCosine) st.nodes.back() = 1.0;  // cos(pi) rounding
  for (int k = 0; k < panels; ++k) {
    // Uniform: the former x0 + (k + 0.5) dx, bitwise.
    const bool cosine = spacing == SpanSpacing::kCosine;
    st.mid.push_back(cosine ? 0.5 * (st.nodes[k] + st.nodes[k + 1]) : x0 + (k + 0.5) * dx);
    st.width.push_back(cosine ? st.nodes[k + 1] - st.nodes[k] : dx);
  }
  return st;
}

namespace {

constexpr double kPi = std::numbers::pi;

// One rotor, prepared: geometry along the span, sections, kinematics.
struct Rotor {
  const RotorSpec* spec = nullptr;
  RotorControls u;
  BladeSections sections;
  std::vector<BladeSections::Blend> blend;  // per panel
  int blades = 0;
  int first_blade = 0;  // global index of blade 0
  double radius = 0, omega = 0, sign = 1;
  Eigen::Matrix3d tilt = Eigen::Matrix3d::Identity();
  Eigen::Vector3d hub = Eigen::Vector3d::Zero(), shaft_axis = Eigen::Vector3d::UnitY();
  std::vector<double> node_rho;  // span nodes: distance from the hinge, m (Ns + 1)
  std::vector<double> mid_rho;   // panel midpoints: distance from the hinge, m
  std::vector<double> dr, chord, twist;
  double e_m = 0;  // hinge radius, m
  bool articulated = false;
  double flap_inertia = 0, nu2m1 = 0;
  double own_norm = 0;  // rho pi R^2 (Omega R)^2
  double rc0_2 = 0;     // initial core radius squared, m^2
  double rcr_2 = 0;     // initial core radius squared of the rolled-up vortices, m^2
  double gamma_scale = 0;
};

// State of one blade in time.
struct Blade {
  int rotor = 0;
  int index = 0;  // within the rotor
  double beta = 0, beta_dot = 0;
  double prev_dbeta = 0, prev_dbeta_dot = 0;  // previous derivatives (AB2)
  bool has_prev = false;
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();  // unflapped blade -> wind, current step
  double psi = 0;
};

absl::StatusOr<Rotor> Prepare(const CaseSpec& spec, int i, const RotorControls& u,
                              const UnsteadyOptions& o) {
  const RotorSpec& rs = spec.rotors[i];
  const std::string field = absl::StrCat("rotors[", i, "]");
  absl::StatusOr<BladeSections> sections = BladeSections::Make(rs, field);
  if (!sections.ok()) return sections.status();
  Rotor r;
  r.spec = &rs;
  r.u = u;
  r.sections = *std::move(sections);
  r.blades = rs.blades;
  r.radius = rs.radius_m;
  r.omega = rs.omega_rad_s;
  r.sign = RotationSign(rs.rotation);
  r.tilt = TiltMatrix(u.shaft);
  r.hub = Eigen::Vector3d(rs.hub_m[0], rs.hub_m[1], rs.hub_m[2]);
  r.shaft_axis = ShaftAxis(u.shaft);
  r.articulated = rs.flap == FlapModel::kArticulated;
  r.e_m = r.articulated ? rs.hinge_offset * r.radius : 0.0;
  const int ns = o.span_panels;
  const SpanStations st = MakeSpanStations(rs.root_cutout, ns, o.span_spacing);
  for (int k = 0; k <= ns; ++k) r.node_rho.push_back(st.nodes[k] * r.radius - r.e_m);
  for (int k = 0; k < ns; ++k) {
    const double x = st.mid[k];
    r.mid_rho.push_back(x * r.radius - r.e_m);
    r.dr.push_back(st.width[k] * r.radius);
    r.chord.push_back(rs.chord_m.At(x));
    r.twist.push_back(rs.TwistAt(x));
    r.blend.push_back(r.sections.At(x));
  }
  const double tip_speed = rs.TipSpeed();
  r.own_norm = spec.flight.density_kg_m3 * kPi * r.radius * r.radius * tip_speed * tip_speed;
  const double c75 = rs.chord_m.At(0.75);
  r.rc0_2 = std::pow(o.core_radius_chords * c75, 2);
  r.rcr_2 = std::pow(o.rollup_core_radius_chords * c75, 2);
  r.gamma_scale = tip_speed * c75;
  if (r.articulated) {
    const double mach = 0.75 * tip_speed / spec.flight.speed_of_sound_m_s;
    const double a = r.sections.Eval(r.sections.At(0.75), 0.0, mach).dcl_dalpha;
    if (!std::isfinite(a) || !(a > 0.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field,
                       ".lock_number: the section lift slope at 0.75 R (alpha = 0) defines the "
                       "blade inertia and must be > 0 (got ",
                       a, " per rad)"));
    }
    r.flap_inertia = spec.flight.density_kg_m3 * a * c75 * std::pow(r.radius, 4) / rs.lock_number;
    r.nu2m1 = FlapFrequencyExcess(rs.hinge_offset);
  }
  return r;
}

// Loads of one blade at one step (wind frame, SI).
struct BladeLoads {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m about the reference point
  double torque = 0;                                 // driving shaft torque, N m
  double hinge_moment = 0;                           // aerodynamic flap moment, N m
  int clamped = 0;
};

// Section state at a collocation point from the air velocity (wind frame):
// ut, up in the section plane, u = sqrt(ut^2 + up^2) (alpha, Mach, lift and
// circulation from it), ur the air's velocity along the flapped span
// (outward +) and u_total = sqrt(u^2 + ur^2) (the drag's dynamic pressure
// and direction; docs/unsteady_model.md, "Sections").
struct Section {
  double ut = 0, up = 0, ur = 0, u = 0, u_total = 0, cl = 0, cd = 0, dcl = 0;
  double alpha = 0;  // angle of attack, rad
  double mach = 0;   // Mach number of U
  bool clamped = false;
};

// The result's loads become the means over the last `period` revolutions:
// the period P > 1 of a periodic march (a limit cycle), or the revolutions a
// march that stopped at its cap is averaged over (`revs` holds at least the
// last `period` revolutions' rotor averages; the histories stay the last
// revolution's).
void AverageOverRevolutions(const std::vector<std::vector<UnsteadyRotorResult>>& revs, int period,
                            UnsteadyResult* result) {
  const std::size_t last = revs.size();
  std::array<double, 6> total{};
  for (std::size_t i = 0; i < result->rotors.size(); ++i) {
    UnsteadyRotorResult& rr = result->rotors[i];
    std::array<double, 6> loads{};
    double ct = 0, cq = 0, b0 = 0, b1c = 0, b1s = 0;
    for (int j = 0; j < period; ++j) {
      const UnsteadyRotorResult& r = revs[last - 1 - j][i];
      const auto a = r.loads.AsArray();
      for (int q = 0; q < 6; ++q) loads[q] += a[q] / period;
      ct += r.thrust_coefficient / period;
      cq += r.torque_coefficient / period;
      b0 += r.beta0_rad / period;
      b1c += r.beta1c_rad / period;
      b1s += r.beta1s_rad / period;
    }
    rr.loads = Coefficients::FromArray(loads);
    rr.thrust_coefficient = ct;
    rr.torque_coefficient = cq;
    rr.power_coefficient = cq;
    rr.beta0_rad = b0;
    rr.beta1c_rad = b1c;
    rr.beta1s_rad = b1s;
    for (int q = 0; q < 6; ++q) total[q] += loads[q];
  }
  result->total = Coefficients::FromArray(total);
}

class Solver {
 public:
  Solver(const CaseSpec& spec, std::vector<Rotor> rotors, const UnsteadyOptions& o,
         const Partition& p, const std::function<bool()>& cancelled)
      : spec_(spec), rotors_(std::move(rotors)), o_(o), part_(p), cancelled_(cancelled) {
    ns_ = o.span_panels;
    nn_ = ns_ + 1;
    steps_per_rev_ = std::max(4, static_cast<int>(std::lround(2.0 * kPi / o.dpsi)));
    const Rotor& ref = rotors_[spec.reference.rotor_index];
    dt_ = 2.0 * kPi / steps_per_rev_ / ref.omega;
    amax_ = o.wake_revolutions * steps_per_rev_;
    near_ = std::clamp(
        static_cast<int>(std::lround(o.near_wake_angle / (2.0 * kPi / steps_per_rev_))), 1, amax_);
    free_ = static_cast<int>(
        std::clamp<double>(std::ceil(o.free_wake_revolutions * steps_per_rev_ - 1e-9), 1.0, amax_));
    for (int i = 0; i < static_cast<int>(rotors_.size()); ++i) {
      rotors_[i].first_blade = static_cast<int>(blades_.size());
      for (int b = 0; b < rotors_[i].blades; ++b) {
        Blade blade;
        blade.rotor = i;
        blade.index = b;
        blades_.push_back(blade);
      }
    }
    nb_ = static_cast<int>(blades_.size());
    const std::size_t nodes = static_cast<std::size_t>(amax_ + 1) * nb_ * nn_;
    for (auto* v : {&px_, &py_, &pz_, &vx_, &vy_, &vz_, &qx_, &qy_, &qz_}) v->assign(nodes, 0.0);
    g_.assign(static_cast<std::size_t>(amax_ + 1) * nb_ * ns_, 0.0);
    nc_ = nb_ * ns_;
    cx_.assign(nc_, 0.0);
    cy_ = cz_ = cx_;
    gamma_.assign(nc_, 0.0);
    own_core_weight_.assign(nc_, 1.0);
    const double tip = ref.radius * ref.omega * ref.radius;
    norm_f_ = spec.flight.density_kg_m3 * kPi * ref.radius * ref.radius * ref.omega * tip;
    norm_m_ = norm_f_ * ref.radius;
    ref_point_ = Eigen::Vector3d(spec.reference.point_m[0], spec.reference.point_m[1],
                                 spec.reference.point_m[2]);
    freestream_ = Eigen::Vector3d(0.0, 0.0, spec.flight.speed_m_s);
  }

  absl::StatusOr<UnsteadyResult> Run();

 private:
  std::size_t Node(int row, int g, int k) const {
    return (static_cast<std::size_t>(row) * nb_ + g) * nn_ + k;
  }
  std::size_t Ring(int row, int g, int k) const {
    return (static_cast<std::size_t>(row) * nb_ + g) * ns_ + k;
  }
  Eigen::Vector3d P(int row, int g, int k) const {
    const std::size_t i = Node(row, g, k);
    return {px_[i], py_[i], pz_[i]};
  }
  double Core2(const Rotor& r, double age, bool rolled = false) const {
    return (rolled ? r.rcr_2 : r.rc0_2) +
           4.0 * kOseenAlpha * o_.core_delta * o_.kinematic_viscosity_m2_s * age;
  }
  // Core radius squared of the segment a -> b of blade g's ring 0 (a
  // trailed segment) at blade g's collocation point c, the filament core
  // being rc2 (docs/unsteady_model.md, "Core").
  double OwnTrailerCore2(int c, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         double rc2) const;
  // own_core_weight_ from the sections this step's circulation solve left.
  void UpdateOwnCoreWeights();
  void PlaceBlades(double t);
  double FarStrength(int a, int g) const;
  // The span nodes the rolled-up root and tip vortices of ring a of blade g
  // follow (Betz: the centroids of the trailed vorticity inboard and
  // outboard of the peak circulation).
  struct RolledNodes {
    int root = 0, tip = 0;
  };
  RolledNodes Rolled(int a, int g) const;
  // The span nodes of node row a (> near_) whose motion is needed: those of
  // the rolled rings a - 1 and a that share the row. Returns their count.
  int RolledRowNodes(int a, int g, int out[4]) const;
  // The far wake: the root and tip vortices of the oldest ring continued as
  // prescribed helices (docs/unsteady_model.md, "Far wake").
  void AddFarWake();
  void BuildOldWake();
  void BuildRingZero(VortexSegments& out) const;
  void RingZeroInfluence();
  Section Evaluate(int c, const Eigen::Vector3d& v_ind) const;
  double Residual(std::vector<double>& f, Eigen::MatrixXd* jac);
  // How a step's circulation was solved.
  enum CirculationOutcome { kCirculationNewton, kCirculationGaussSeidel, kCirculationUnconverged };
  CirculationOutcome SolveCirculation();
  // Solves panel c's own equation Gamma_c = 1/2 U c Cl (the other panels'
  // circulations held) by bracketing and the Illinois method.
  void SolvePanel(int c);
  void Loads(std::vector<BladeLoads>& out) const;
  void Convect();

  const CaseSpec& spec_;
  std::vector<Rotor> rotors_;
  const UnsteadyOptions& o_;
  const Partition& part_;
  const std::function<bool()>& cancelled_;
  int ns_ = 0, nn_ = 0, nb_ = 0, nc_ = 0, steps_per_rev_ = 0, amax_ = 0;
  int rows_ = 0;  // the highest node row present (rows 0..rows_)
  int free_ = 1;  // node rows 0..free_-1 move freely, older rows with a frozen velocity
  int near_ = 1;  // rings 0..near_-1 are the full lattice, older rings rolled up
  std::vector<std::size_t> targets_;  // node indices whose velocity is needed this step
  std::vector<double> tx_, ty_, tz_;  // their positions
  double dt_ = 0, norm_f_ = 0, norm_m_ = 0;
  Eigen::Vector3d ref_point_ = Eigen::Vector3d::Zero(), freestream_ = Eigen::Vector3d::Zero();
  std::vector<Blade> blades_;
  // Wake nodes (row, blade, span node): position, velocity now, velocity of
  // the same material point one step earlier.
  std::vector<double> px_, py_, pz_, vx_, vy_, vz_, qx_, qy_, qz_;
  std::vector<double> g_;  // ring strengths (row, blade, panel), signed, m^2/s
  // Collocation points (blade, panel): position, induced velocity of the old wake.
  std::vector<double> cx_, cy_, cz_;
  std::vector<Eigen::Vector3d> v_old_, v_ind_;
  std::vector<double> gamma_;  // |Gamma| at the collocation points, m^2/s
  // Per collocation point, in [0, 1]: how far its own first trailed segments
  // get the panel core (1) rather than the filament core (0), from the
  // previous step's lift slope (1 before the first step).
  std::vector<double> own_core_weight_;
  std::vector<Eigen::Vector3d> infl_;  // [c * nc + g]: velocity at c per unit ring-0 strength
  VortexSegments old_, ring0_;
  std::vector<double> buffer_;
};

void Solver::PlaceBlades(double t) {
  for (int g = 0; g < nb_; ++g) {
    Blade& b = blades_[g];
    const Rotor& r = rotors_[b.rotor];
    b.psi = r.omega * t + 2.0 * kPi * b.index / r.blades;
    b.m = r.tilt * AzimuthMatrix(b.psi, r.spec->rotation);
    const double cb = std::cos(b.beta), sb = std::sin(b.beta);
    for (int k = 0; k < nn_; ++k) {
      const double rho = r.node_rho[k];
      const Eigen::Vector3d p = r.hub + b.m * Eigen::Vector3d(0.0, rho * sb, r.e_m + rho * cb);
      const std::size_t i = Node(0, g, k);
      px_[i] = p.x();
      py_[i] = p.y();
      pz_[i] = p.z();
    }
    for (int k = 0; k < ns_; ++k) {
      const double rho = r.mid_rho[k];
      const Eigen::Vector3d p = r.hub + b.m * Eigen::Vector3d(0.0, rho * sb, r.e_m + rho * cb);
      const int c = g * ns_ + k;
      cx_[c] = p.x();
      cy_[c] = p.y();
      cz_[c] = p.z();
    }
  }
}

// Strength of the rolled-up far-wake ring a of blade g: the panel strength
// of largest magnitude (the peak bound circulation when it was released).
double Solver::FarStrength(int a, int g) const {
  double peak = 0;
  for (int k = 0; k < ns_; ++k) {
    const double v = g_[Ring(a, g, k)];
    if (std::abs(v) > std::abs(peak)) peak = v;
  }
  return peak;
}

Solver::RolledNodes Solver::Rolled(int a, int g) const {
  if (!o_.rollup_at_centroids) return RolledNodes{0, ns_};
  const Rotor& r = rotors_[blades_[g].rotor];
  int peak = 0;
  for (int k = 1; k < ns_; ++k) {
    if (std::abs(g_[Ring(a, g, k)]) > std::abs(g_[Ring(a, g, peak)])) peak = k;
  }
  // Trailed strength at node k: panel k - 1 minus panel k. Inboard nodes
  // 0..peak carry -Gamma_peak in all, outboard nodes peak+1..ns_ +Gamma_peak.
  auto trailed = [&](int k) {
    return (k > 0 ? g_[Ring(a, g, k - 1)] : 0.0) - (k < ns_ ? g_[Ring(a, g, k)] : 0.0);
  };
  auto nearest = [&](int first, int last) {
    double sum = 0, moment = 0;
    for (int k = first; k <= last; ++k) {
      sum += trailed(k);
      moment += trailed(k) * r.node_rho[k];
    }
    if (sum == 0.0) return first == 0 ? 0 : ns_;
    const double centroid = moment / sum;
    int best = first;
    for (int k = first; k <= last; ++k) {
      if (std::abs(r.node_rho[k] - centroid) < std::abs(r.node_rho[best] - centroid)) best = k;
    }
    return best;
  };
  return RolledNodes{nearest(0, peak), nearest(peak + 1, ns_)};
}

int Solver::RolledRowNodes(int a, int g, int out[4]) const {
  int n = 0;
  auto add = [&](int k) {
    for (int i = 0; i < n; ++i) {
      if (out[i] == k) return;
    }
    out[n++] = k;
  };
  const RolledNodes now = Rolled(a, g), before = Rolled(a - 1, g);
  add(now.root);
  add(now.tip);
  if (a - 1 >= near_) {
    add(before.root);
    add(before.tip);
  }
  return n;
}

// Beyond the oldest ring (once the wake has its full length), each blade's
// root and tip vortex goes on as a helix of far_wake_revolutions turns
// (kFarWakeSegmentsPerRevolution segments each) with the oldest ring's
// strength: a point older by dt than the wake's end node P_e is where a
// point of it released dt earlier is, at P_e turned back by Omega dt about
// the shaft axis through the centre c of the last turn of the explicit wake
// and moved on by the mean velocity v of that turn's nodes:
//   P(dt) = c + R(-Omega dt) (P_e - c) + v dt.
// Its core is that of the wake's end, grown with age (Squire). It closes the
// truncated wake, whose end would otherwise see none of the wake below it.
void Solver::AddFarWake() {
  if (o_.far_wake_revolutions <= 0 || rows_ < amax_ || amax_ - steps_per_rev_ < near_) return;
  const int end = amax_;
  const int turn_steps =
      static_cast<int>(std::ceil(o_.far_wake_revolutions * kFarWakeSegmentsPerRevolution - 1e-9));
  for (int g = 0; g < nb_; ++g) {
    const Rotor& r = rotors_[blades_[g].rotor];
    const double gf = FarStrength(end - 1, g);
    const RolledNodes k = Rolled(end - 1, g);
    const double omega_dt = 2.0 * kPi / kFarWakeSegmentsPerRevolution;
    const double step_s = omega_dt / r.omega;
    const Eigen::Matrix3d turn =
        r.tilt * RotationY(-RotationSign(r.spec->rotation) * omega_dt) * r.tilt.transpose();
    for (const auto& [node, strength] : {std::pair{k.root, -gf}, std::pair{k.tip, gf}}) {
      // Centre and mean velocity of the last turn of this vortex.
      Eigen::Vector3d c = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
      int n = 0;
      for (int a = end - steps_per_rev_ + 1; a <= end; ++a) {
        const int kn = a < end ? (node == k.root ? Rolled(a, g).root : Rolled(a, g).tip) : node;
        const std::size_t i = Node(a, g, kn);
        c += Eigen::Vector3d(px_[i], py_[i], pz_[i]);
        v += Eigen::Vector3d(vx_[i], vy_[i], vz_[i]);
        ++n;
      }
      c /= n;
      v /= n;
      Eigen::Vector3d offset = P(end, g, node) - c, at = P(end, g, node);
      for (int m = 1; m <= turn_steps; ++m) {
        offset = turn * offset;
        c += v * step_s;
        const Eigen::Vector3d next = c + offset;
        const double age = end * dt_ + (m - 0.5) * step_s;
        old_.Add(at, next, strength, Core2(r, age, /*rolled=*/true));
        at = next;
      }
    }
  }
}

// Rings 1..rows_-1 (strengths known from earlier steps) as filaments. Ring a
// spans node rows a and a + 1; its near edge is shared with ring a - 1. Rings
// a < near_ are the full lattice (a trailer at every span node, a shed
// segment on every panel); rings a >= near_ are rolled up into one ring
// between the span nodes nearest the centroids of the trailed vorticity
// inboard and outboard of the peak circulation (a root and a tip vortex of
// the peak strength, one shed segment; Betz). The far edge of the oldest
// ring goes on as the far wake (AddFarWake).
void Solver::BuildOldWake() {
  old_.Clear();
  for (int g = 0; g < nb_; ++g) {
    const Rotor& r = rotors_[blades_[g].rotor];
    for (int a = 1; a < rows_; ++a) {
      const bool rolled = a >= near_;
      const double rc_row = Core2(r, a * dt_, rolled), rc_trail = Core2(r, (a + 0.5) * dt_, rolled);
      // Spanwise (shed) segments on row a: near edge of ring a minus far edge
      // of ring a - 1 (ring 0's far edge belongs to the ring-0 set).
      if (a <= near_) {
        for (int k = 0; k < ns_; ++k) {
          const double s =
              (a < near_ ? g_[Ring(a, g, k)] : 0.0) - (a >= 2 ? g_[Ring(a - 1, g, k)] : 0.0);
          old_.Add(P(a, g, k), P(a, g, k + 1), s, rc_row);
        }
        if (a == near_) {
          const RolledNodes k = Rolled(a, g);
          old_.Add(P(a, g, k.root), P(a, g, k.tip), FarStrength(a, g), rc_row);
        }
      } else {
        // Near edge of ring a, far edge of ring a - 1 (one segment when they
        // follow the same nodes).
        const RolledNodes k = Rolled(a, g), prev = Rolled(a - 1, g);
        if (k.root == prev.root && k.tip == prev.tip) {
          old_.Add(P(a, g, k.root), P(a, g, k.tip), FarStrength(a, g) - FarStrength(a - 1, g),
                   rc_row);
        } else {
          old_.Add(P(a, g, k.root), P(a, g, k.tip), FarStrength(a, g), rc_row);
          old_.Add(P(a, g, prev.root), P(a, g, prev.tip), -FarStrength(a - 1, g), rc_row);
        }
      }
      // Trailed segments of ring a.
      if (a < near_) {
        for (int k = 0; k < nn_; ++k) {
          const double left = k > 0 ? g_[Ring(a, g, k - 1)] : 0.0;
          const double right = k < ns_ ? g_[Ring(a, g, k)] : 0.0;
          old_.Add(P(a, g, k), P(a + 1, g, k), left - right, rc_trail);
        }
      } else {
        const double gf = FarStrength(a, g);
        const RolledNodes k = Rolled(a, g);
        old_.Add(P(a, g, k.root), P(a + 1, g, k.root), -gf, rc_trail);
        old_.Add(P(a, g, k.tip), P(a + 1, g, k.tip), gf, rc_trail);
      }
    }
  }
  AddFarWake();
  old_.Finish();
}

// Ring 0 of every blade (bound vortex, first trailed segments, the far edge
// on row 1) with the current strengths.
void Solver::BuildRingZero(VortexSegments& out) const {
  out.Clear();
  for (int g = 0; g < nb_; ++g) {
    const Rotor& r = rotors_[blades_[g].rotor];
    const double rc_bound = r.rc0_2, rc_trail = Core2(r, 0.5 * dt_), rc_row = Core2(r, dt_);
    for (int k = 0; k < ns_; ++k) out.Add(P(0, g, k), P(0, g, k + 1), g_[Ring(0, g, k)], rc_bound);
    if (rows_ < 1) continue;
    for (int k = 0; k < nn_; ++k) {
      const double left = k > 0 ? g_[Ring(0, g, k - 1)] : 0.0;
      const double right = k < ns_ ? g_[Ring(0, g, k)] : 0.0;
      out.Add(P(0, g, k), P(1, g, k), left - right, rc_trail);
    }
    for (int k = 0; k < ns_; ++k) out.Add(P(1, g, k), P(1, g, k + 1), -g_[Ring(0, g, k)], rc_row);
  }
  out.Finish();
}

// Velocity at every collocation point per unit strength of every ring 0.
void Solver::RingZeroInfluence() {
  infl_.assign(static_cast<std::size_t>(nc_) * nc_, Eigen::Vector3d::Zero());
  for (int g = 0; g < nb_; ++g) {
    const Rotor& r = rotors_[blades_[g].rotor];
    const double rc_bound = r.rc0_2, rc_trail = Core2(r, 0.5 * dt_), rc_row = Core2(r, dt_);
    for (int k = 0; k < ns_; ++k) {
      const int ring = g * ns_ + k;
      const Eigen::Vector3d a0 = P(0, g, k), b0 = P(0, g, k + 1);
      for (int c = 0; c < nc_; ++c) {
        const Eigen::Vector3d pc(cx_[c], cy_[c], cz_[c]);
        Eigen::Vector3d v = SegmentVelocity(a0, b0, 1.0, rc_bound, pc, o_.core);
        if (rows_ >= 1) {
          const Eigen::Vector3d a1 = P(1, g, k), b1 = P(1, g, k + 1);
          const bool own = o_.panel_core_at_own_blade && c / ns_ == g;
          v += SegmentVelocity(b0, b1, 1.0, own ? OwnTrailerCore2(c, b0, b1, rc_trail) : rc_trail,
                               pc, o_.core);
          v += SegmentVelocity(b1, a1, 1.0, rc_row, pc, o_.core);
          v += SegmentVelocity(a1, a0, 1.0, own ? OwnTrailerCore2(c, a1, a0, rc_trail) : rc_trail,
                               pc, o_.core);
        }
        infl_[static_cast<std::size_t>(c) * nc_ + ring] = v;
      }
    }
  }
}

// The filament core cuts the downwash a trailed segment half a panel away
// induces once it is wider than about half a panel, so that the tip relief
// depends on the panel width (docs/validation.md section 9.1). At its own
// blade's collocation points a ring-0 trailer gets the panel core instead,
//   r_p^2 = min(r_f^2, (w/4)^2 + max(0, (w/2)^2 - h^2)),
// w the point's panel width, h the segment's distance from it (a segment the
// sheet's spanwise sweep carries nearer than w / 2 gets at least the core it
// would have at w / 2), blended back to the filament core r_f
// - in and near reverse flow (U_T,kin from 0.1 Omega R down to 0), where the
//   trailers' feedback on the section's angle of attack changes sign;
// - in stall (the previous step's lift slope from pi per rad down to 0),
//   where it does too.
// A narrow core there makes saw-tooth circulation grow and the march
// diverge. A non-finite geometry or section state gets the filament core.
double Solver::OwnTrailerCore2(int c, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               double rc2) const {
  const Blade& blade = blades_[c / ns_];
  const Rotor& r = rotors_[blade.rotor];
  const int k = c % ns_;
  const Eigen::Vector3d pc(cx_[c], cy_[c], cz_[c]);
  const double w = r.dr[k];
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((pc - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  const double h2 = (a + t * d - pc).squaredNorm();
  const double panel =
      std::min(rc2, std::pow(kOwnCorePanelFraction * w, 2) + std::max(0.0, 0.25 * w * w - h2));
  const Eigen::Vector3d wind = blade.m.transpose() * freestream_;
  const double ut = r.omega * (r.e_m + r.mid_rho[k] * std::cos(blade.beta)) - r.sign * wind.x();
  const double weight =
      SmoothStep(ut / (kOwnCoreReverseFlowBlend * r.omega * r.radius)) * own_core_weight_[c];
  if (!std::isfinite(h2) || !std::isfinite(weight)) return rc2;
  return rc2 + (panel - rc2) * weight;
}

void Solver::UpdateOwnCoreWeights() {
  for (int c = 0; c < nc_; ++c) {
    const Blade& b = blades_[c / ns_];
    const Rotor& r = rotors_[b.rotor];
    const int k = c % ns_;
    const Section s = Evaluate(c, v_ind_[c]);
    const double slope = (r.sections.Eval(r.blend[k], s.alpha + kOwnCoreSlopeWindow, s.mach).cl -
                          r.sections.Eval(r.blend[k], s.alpha - kOwnCoreSlopeWindow, s.mach).cl) /
                         (2.0 * kOwnCoreSlopeWindow);
    own_core_weight_[c] = std::isfinite(slope)
                              ? SmoothStep((slope - kOwnCoreStalledSlope) /
                                           (kOwnCoreAttachedSlope - kOwnCoreStalledSlope))
                              : 0.0;
  }
}

Section Solver::Evaluate(int c, const Eigen::Vector3d& v_ind) const {
  const int g = c / ns_, k = c % ns_;
  const Blade& b = blades_[g];
  const Rotor& r = rotors_[b.rotor];
  const Eigen::Vector3d w = b.m.transpose() * (freestream_ + v_ind);
  const double cb = std::cos(b.beta), sb = std::sin(b.beta);
  const double rho = r.mid_rho[k];
  const double arm = r.e_m + rho * cb;
  Section s;
  s.ut = r.omega * arm - r.sign * w.x();
  s.up = -(w.y() * cb - w.z() * sb) + rho * b.beta_dot;
  s.ur = w.y() * sb + w.z() * cb;  // the blade's own motion has no span component
  s.u = std::hypot(s.ut, s.up);
  s.u_total = std::hypot(s.u, s.ur);
  const double theta =
      r.u.theta0 + r.u.theta1c * std::cos(b.psi) + r.u.theta1s * std::sin(b.psi) + r.twist[k];
  s.alpha = theta - std::atan2(s.up, s.ut);
  s.mach = s.u / spec_.flight.speed_of_sound_m_s;
  const Airfoil::Coeffs co = r.sections.Eval(r.blend[k], s.alpha, s.mach);
  s.cl = co.cl;
  s.cd = co.cd;
  s.dcl = co.dcl_dalpha;
  s.clamped = co.mach_clamped;
  return s;
}

// Newton iteration on f(Gamma) = Gamma - 1/2 U c Cl(alpha(Gamma)), the
// induced velocity linear in the ring-0 strengths through the influence
// matrix. The Jacobian is refreshed when the residual falls by less than half
// per iteration; a step that increases the residual is halved (up to 8 times).
// Returns 1 if the iteration hit max_circulation_iterations.
double Solver::Residual(std::vector<double>& f, Eigen::MatrixXd* jac) {
  // Induced velocity at the collocation points: old wake + ring 0 (first nc_ rings).
  for (int c = 0; c < nc_; ++c) {
    Eigen::Vector3d v = v_old_[c];
    const Eigen::Vector3d* row = &infl_[static_cast<std::size_t>(c) * nc_];
    for (int j = 0; j < nc_; ++j) v += row[j] * g_[j];
    v_ind_[c] = v;
  }
  double worst = 0;
  for (int c = 0; c < nc_; ++c) {
    const Blade& b = blades_[c / ns_];
    const Rotor& r = rotors_[b.rotor];
    const double chord = r.chord[c % ns_];
    const Section s = Evaluate(c, v_ind_[c]);
    f[c] = gamma_[c] - 0.5 * s.u * chord * s.cl;
    worst = std::max(worst, std::abs(f[c]) / r.gamma_scale);
    if (jac == nullptr) continue;
    // d(U Cl)/d ut and d up, then d/d Gamma_j through the influence.
    const double u = s.u > 0.0 ? s.u : 1e-300;
    const double d_ut = s.cl * s.ut / u + s.dcl * s.up / u;
    const double d_up = s.cl * s.up / u - s.dcl * s.ut / u;
    const double cb = std::cos(b.beta), sb = std::sin(b.beta);
    const Eigen::Matrix3d mt = b.m.transpose();
    const Eigen::RowVector3d dut_dv = -r.sign * mt.row(0);
    const Eigen::RowVector3d dup_dv = -(cb * mt.row(1) - sb * mt.row(2));
    const Eigen::RowVector3d dtarget_dv = 0.5 * chord * (d_ut * dut_dv + d_up * dup_dv);
    for (int j = 0; j < nc_; ++j) {
      const double sign_j = rotors_[blades_[j / ns_].rotor].sign;
      (*jac)(c, j) = (c == j ? 1.0 : 0.0) -
                     dtarget_dv.dot(infl_[static_cast<std::size_t>(c) * nc_ + j]) * sign_j;
    }
  }
  if (!std::isfinite(worst)) worst = std::numeric_limits<double>::infinity();
  return worst;
}

void Solver::SolvePanel(int c) {
  const Rotor& r = rotors_[blades_[c / ns_].rotor];
  const double chord = r.chord[c % ns_];
  const double sign = r.sign;
  const Eigen::Vector3d* row = &infl_[static_cast<std::size_t>(c) * nc_];
  Eigen::Vector3d base = v_old_[c];
  for (int j = 0; j < nc_; ++j) {
    if (j != c) base += row[j] * g_[j];
  }
  const Eigen::Vector3d self = row[c] * sign;
  auto phi = [&](double gam) {
    const Section sc = Evaluate(c, base + self * gam);
    return gam - 0.5 * sc.u * chord * sc.cl;
  };
  const double tol = 0.01 * o_.circulation_tolerance * r.gamma_scale;
  double a = gamma_[c], fa = phi(a);
  if (std::abs(fa) <= tol) return;
  // Bracket: phi grows like gamma for |gamma| large (C_l is bounded), so
  // search upwards from a negative value and downwards from a positive one.
  double d = (fa < 0 ? 1.0 : -1.0) * std::max(std::abs(fa), 1e-3 * r.gamma_scale);
  double b = a + d, fb = phi(b);
  for (int k = 0; k < 60 && (fb < 0) == (fa < 0); ++k) {
    a = b;
    fa = fb;
    d *= 2;
    b = a + d;
    fb = phi(b);
  }
  if ((fb < 0) == (fa < 0)) return;  // no sign change found: leave the panel
  // Illinois (modified regula falsi) on [a, b]; the best point is kept.
  double best = std::abs(fa) < std::abs(fb) ? a : b;
  double best_f = std::min(std::abs(fa), std::abs(fb));
  int side = 0;
  for (int k = 0; k < 100 && best_f > tol; ++k) {
    const double m = (a * fb - b * fa) / (fb - fa);
    const double fm = phi(m);
    if (std::abs(fm) < best_f) {
      best = m;
      best_f = std::abs(fm);
    }
    if ((fm < 0) == (fb < 0)) {
      b = m;
      fb = fm;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = m;
      fa = fm;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
    if (std::abs(b - a) <= 1e-14 * r.gamma_scale) break;
  }
  gamma_[c] = best;
  g_[c] = sign * gamma_[c];
}

Solver::CirculationOutcome Solver::SolveCirculation() {
  std::vector<double> f(nc_), gamma0(nc_);
  Eigen::MatrixXd jac(nc_, nc_);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd step(nc_), rhs(nc_);
  double res = Residual(f, &jac);
  lu.compute(jac);
  // The best iterate is kept if the iteration does not converge (a cycling
  // Newton iteration would otherwise leave an arbitrary last iterate).
  std::vector<double> best = gamma_;
  double best_res = res;
  int best_it = 0;
  constexpr int kNewtonStall = 8;  // iterations without a new best residual
  for (int it = 0; it < o_.max_circulation_iterations; ++it) {
    if (res <= o_.circulation_tolerance) return kCirculationNewton;
    for (int c = 0; c < nc_; ++c) rhs[c] = f[c];
    step = lu.solve(rhs);
    gamma0 = gamma_;
    double t = o_.circulation_relaxation, next = res;
    for (int halving = 0; halving <= 8; ++halving, t *= 0.5) {
      for (int c = 0; c < nc_; ++c) {
        gamma_[c] = gamma0[c] - t * step[c];
        g_[c] = rotors_[blades_[c / ns_].rotor].sign * gamma_[c];
      }
      next = Residual(f, nullptr);
      if (next < res) break;
    }
    // Keep the factorized Jacobian while the residual falls fast.
    if (!(next <= 0.25 * res)) {
      Residual(f, &jac);
      lu.compute(jac);
    }
    res = next;
    if (res < best_res) {
      best_res = res;
      best = gamma_;
      best_it = it;
    } else if (it - best_it >= kNewtonStall) {
      break;  // cycling (a panel at a kink of the table): Gauss-Seidel below
    }
  }
  if (res <= o_.circulation_tolerance) return kCirculationNewton;
  if (best_res < res) {
    gamma_ = best;
    for (int c = 0; c < nc_; ++c) g_[c] = rotors_[blades_[c / ns_].rotor].sign * gamma_[c];
    res = Residual(f, nullptr);  // v_ind_ of the kept iterate
  }
  // Fallback: nonlinear Gauss-Seidel from the best iterate, each panel's own
  // equation solved by bracketing (SolvePanel), which a kink of the table
  // cannot make cycle.
  for (int sweep = 0; sweep < o_.max_circulation_iterations; ++sweep) {
    for (int c = 0; c < nc_; ++c) SolvePanel(c);
    res = Residual(f, nullptr);
    if (res <= o_.circulation_tolerance) return kCirculationGaussSeidel;
  }
  return kCirculationUnconverged;
}

void Solver::Loads(std::vector<BladeLoads>& out) const {
  out.assign(nb_, BladeLoads{});
  const double half_rho = 0.5 * spec_.flight.density_kg_m3;
  for (int c = 0; c < nc_; ++c) {
    const int g = c / ns_, k = c % ns_;
    const Blade& b = blades_[g];
    const Rotor& r = rotors_[b.rotor];
    const Section s = Evaluate(c, v_ind_[c]);
    const double cb = std::cos(b.beta), sb = std::sin(b.beta);
    const double rho = r.mid_rho[k];
    const double arm = r.e_m + rho * cb;
    const double k_dr = half_rho * r.chord[k] * r.dr[k];
    const double kq = k_dr * s.u;
    // Radial flow (yawed-flow drag, as the actuator model): the drag acts
    // along the total velocity (U_T, U_P, U_R) with the total dynamic
    // pressure, 1/2 rho U_tot^2 c cd, cd at the section plane's alpha and
    // Mach; its section-plane part is the usual one scaled by U_tot / U, its
    // radial part 1/2 rho U_tot U_R c cd lies along the flapped span.
    // A panel with U = 0 carries no load (as in the actuator model).
    const double scale = s.u > 0.0 ? s.u_total / s.u : 0.0;
    const double normal = kq * (s.cl * s.ut - scale * s.cd * s.up);
    const double opposing = kq * (s.cl * s.up + scale * s.cd * s.ut);
    const double radial = s.u > 0.0 ? k_dr * s.u_total * s.cd * s.ur : 0.0;
    // Unflapped blade frame: force (xi, eta, zeta) at (0, rho sb, arm); the
    // radial part passes through the hinge and the shaft axis (no torque, no
    // flap moment) and adds to the in-plane forces, the thrust through the
    // coning and, with a hinge offset, the hub moment.
    const Eigen::Vector3d f_u(-r.sign * opposing, normal * cb + radial * sb,
                              -normal * sb + radial * cb);
    const Eigen::Vector3d pos_u(0.0, rho * sb, arm);
    const Eigen::Vector3d f = b.m * f_u;
    const Eigen::Vector3d pos = r.hub + b.m * pos_u;
    BladeLoads& l = out[g];
    l.force += f;
    l.moment += (pos - ref_point_).cross(f);
    l.torque += arm * opposing;
    l.hinge_moment += rho * normal;
    if (s.clamped) ++l.clamped;
  }
}

// Moves nodes of rows 0..rows_ (those that survive) one step: row a -> a + 1,
// Adams-Bashforth 2 (Euler for material just released from the blade).
void Solver::Convect() {
  const int top = std::min(rows_, amax_ - 1);
  for (int a = top; a >= 0; --a) {
    for (int g = 0; g < nb_; ++g) {
      int rolled[4];
      const int n = a > near_ ? RolledRowNodes(a, g, rolled) : nn_;
      for (int m = 0; m < n; ++m) {
        const int k = a > near_ ? rolled[m] : m;
        const std::size_t i = Node(a, g, k), j = Node(a + 1, g, k);
        double wx = vx_[i], wy = vy_[i], wz = vz_[i];
        if (a > 0 && a < free_) {
          wx = 1.5 * vx_[i] - 0.5 * qx_[i];
          wy = 1.5 * vy_[i] - 0.5 * qy_[i];
          wz = 1.5 * vz_[i] - 0.5 * qz_[i];
        }
        px_[j] = px_[i] + dt_ * wx;
        py_[j] = py_[i] + dt_ * wy;
        pz_[j] = pz_[i] + dt_ * wz;
        qx_[j] = vx_[i];
        qy_[j] = vy_[i];
        qz_[j] = vz_[i];
        vx_[j] = vx_[i];  // kept if row a + 1 is frozen, else overwritten next step
        vy_[j] = vy_[i];
        vz_[j] = vz_[i];
      }
    }
    for (int g = 0; g < nb_; ++g) {
      for (int k = 0; k < ns_; ++k) g_[Ring(a + 1, g, k)] = g_[Ring(a, g, k)];
    }
  }
  rows_ = std::min(rows_ + 1, amax_);
}

absl::StatusOr<UnsteadyResult> Solver::Run() {
  UnsteadyResult result;
  result.steps_per_revolution = steps_per_rev_;
  result.time_step_s = dt_;
  const int nrot = static_cast<int>(rotors_.size());
  v_old_.assign(nc_, Eigen::Vector3d::Zero());
  v_ind_.assign(nc_, Eigen::Vector3d::Zero());
  // Per-step records of the current revolution: per blade six coefficients,
  // per rotor thrust and torque (own normalization).
  std::vector<std::vector<Coefficients>> rev_blade(nb_);
  std::vector<std::vector<double>> rev_psi(nb_), rev_beta(nb_);
  std::vector<double> rev_ct(nrot), rev_cq(nrot);
  std::vector<BladeLoads> loads;
  // The last max(wake_revolutions, average_revolutions) completed
  // revolutions: the rotors' averages (without histories), for the
  // multi-revolution periodicity test and the averages over a period or
  // over the last average_revolutions.
  std::vector<std::vector<UnsteadyRotorResult>> rev_rotors;
  int clamped_rev = 0, rev_unconverged = 0;
  const int max_steps = o_.max_revolutions * steps_per_rev_;
  for (int n = 0; n < max_steps; ++n) {
    const double t = n * dt_;
    PlaceBlades(t);
    BuildOldWake();
    // Old-wake velocity at the collocation points (every rank, all points).
    std::vector<double> ux(nc_, 0.0), uy(nc_, 0.0), uz(nc_, 0.0);
    AddInducedVelocity(old_, o_.core, cx_.data(), cy_.data(), cz_.data(), 0, nc_, ux.data(),
                       uy.data(), uz.data());
    for (int c = 0; c < nc_; ++c) v_old_[c] = Eigen::Vector3d(ux[c], uy[c], uz[c]);
    RingZeroInfluence();
    const CirculationOutcome solved = SolveCirculation();
    if (o_.panel_core_at_own_blade) UpdateOwnCoreWeights();
    const int unconverged = solved == kCirculationUnconverged ? 1 : 0;
    if (solved == kCirculationGaussSeidel) ++result.circulation_fallback_steps;
    result.circulation_unconverged_steps += unconverged;
    rev_unconverged += unconverged;
    Loads(loads);
    // Flap equation (articulated): derivatives at this step.
    std::vector<double> dbeta(nb_, 0.0), dbeta_dot(nb_, 0.0);
    for (int g = 0; g < nb_; ++g) {
      const Rotor& r = rotors_[blades_[g].rotor];
      if (!r.articulated) continue;
      const Blade& b = blades_[g];
      dbeta[g] = b.beta_dot;
      dbeta_dot[g] = loads[g].hinge_moment / r.flap_inertia -
                     r.omega * r.omega * FlapCentrifugalTerm(b.beta, r.nu2m1);
    }
    // Records.
    const int step_in_rev = n % steps_per_rev_;
    if (step_in_rev == 0) {
      for (int g = 0; g < nb_; ++g) {
        rev_blade[g].clear();
        rev_psi[g].clear();
        rev_beta[g].clear();
      }
      std::fill(rev_ct.begin(), rev_ct.end(), 0.0);
      std::fill(rev_cq.begin(), rev_cq.end(), 0.0);
      clamped_rev = 0;
    }
    for (int g = 0; g < nb_; ++g) {
      const BladeLoads& l = loads[g];
      const Rotor& r = rotors_[blades_[g].rotor];
      rev_blade[g].push_back(Coefficients{l.force.x() / norm_f_, l.force.y() / norm_f_,
                                          l.force.z() / norm_f_, l.moment.x() / norm_m_,
                                          l.moment.y() / norm_m_, l.moment.z() / norm_m_});
      double psi = std::fmod(blades_[g].psi, 2.0 * kPi);
      if (psi < 0) psi += 2.0 * kPi;
      rev_psi[g].push_back(psi);
      rev_beta[g].push_back(blades_[g].beta);
      rev_ct[blades_[g].rotor] += r.shaft_axis.dot(l.force) / r.own_norm;
      rev_cq[blades_[g].rotor] += l.torque / (r.own_norm * r.radius);
      clamped_rev += l.clamped;
    }
    // Induced velocity at the wake nodes that survive the step: split across ranks.
    BuildRingZero(ring0_);
    const int top = std::min({rows_, amax_ - 1, free_ - 1});
    targets_.clear();
    for (int a = 0; a <= top; ++a) {
      for (int g = 0; g < nb_; ++g) {
        int rolled[4];
        const int n = a > near_ ? RolledRowNodes(a, g, rolled) : nn_;
        for (int m = 0; m < n; ++m) targets_.push_back(Node(a, g, a > near_ ? rolled[m] : m));
      }
    }
    const int nt = static_cast<int>(targets_.size());
    tx_.resize(nt);
    ty_.resize(nt);
    tz_.resize(nt);
    for (int i = 0; i < nt; ++i) {
      tx_[i] = px_[targets_[i]];
      ty_[i] = py_[targets_[i]];
      tz_[i] = pz_[targets_[i]];
    }
    const int begin = static_cast<int>(static_cast<long long>(nt) * part_.rank / part_.size);
    const int end = static_cast<int>(static_cast<long long>(nt) * (part_.rank + 1) / part_.size);
    buffer_.assign(static_cast<std::size_t>(3) * nt + 1, 0.0);
    double* bx = buffer_.data();
    double* by = bx + nt;
    double* bz = by + nt;
    AddInducedVelocity(old_, o_.core, tx_.data(), ty_.data(), tz_.data(), begin, end, bx, by, bz);
    AddInducedVelocity(ring0_, o_.core, tx_.data(), ty_.data(), tz_.data(), begin, end, bx, by, bz);
    buffer_[3 * static_cast<std::size_t>(nt)] = (cancelled_ && cancelled_()) ? 1.0 : 0.0;
    if (part_.sum) part_.sum(buffer_.data(), static_cast<int>(buffer_.size()));
    if (buffer_[3 * static_cast<std::size_t>(nt)] > 0.0) {
      return absl::CancelledError(absl::StrCat("unsteady evaluation cancelled at step ", n));
    }
    for (int i = 0; i < nt; ++i) {
      const std::size_t j = targets_[i];
      vx_[j] = bx[i] + freestream_.x();
      vy_[j] = by[i] + freestream_.y();
      vz_[j] = bz[i] + freestream_.z();
    }
    Convect();
    // Flap state (AB2).
    for (int g = 0; g < nb_; ++g) {
      if (!rotors_[blades_[g].rotor].articulated) continue;
      Blade& b = blades_[g];
      if (b.has_prev) {
        b.beta += dt_ * (1.5 * dbeta[g] - 0.5 * b.prev_dbeta);
        b.beta_dot += dt_ * (1.5 * dbeta_dot[g] - 0.5 * b.prev_dbeta_dot);
      } else {
        b.beta += dt_ * dbeta[g];
        b.beta_dot += dt_ * dbeta_dot[g];
      }
      b.prev_dbeta = dbeta[g];
      b.prev_dbeta_dot = dbeta_dot[g];
      b.has_prev = true;
    }
    result.steps = n + 1;
    if (step_in_rev != steps_per_rev_ - 1) continue;
    // A revolution is complete: averages, change, histories.
    const int rev = (n + 1) / steps_per_rev_;
    result.revolutions = rev;
    result.rotors.assign(nrot, UnsteadyRotorResult{});
    std::array<double, 6> total{};
    for (int i = 0; i < nrot; ++i) {
      UnsteadyRotorResult& rr = result.rotors[i];
      const Rotor& r = rotors_[i];
      std::array<double, 6> sum{};
      for (int b = 0; b < r.blades; ++b) {
        const int g = r.first_blade + b;
        UnsteadyBladeHistory h;
        h.psi_rad = rev_psi[g];
        h.loads = rev_blade[g];
        for (const Coefficients& c : rev_blade[g]) {
          const auto a = c.AsArray();
          for (int q = 0; q < 6; ++q) sum[q] += a[q];
        }
        rr.blades.push_back(std::move(h));
      }
      for (int q = 0; q < 6; ++q) sum[q] /= steps_per_rev_;
      rr.loads = Coefficients::FromArray(sum);
      for (int q = 0; q < 6; ++q) total[q] += sum[q];
      rr.thrust_coefficient = rev_ct[i] / steps_per_rev_;
      rr.torque_coefficient = rev_cq[i] / steps_per_rev_;
      rr.power_coefficient = rr.torque_coefficient;
      if (r.articulated) {
        const std::vector<double>& beta = rev_beta[r.first_blade];
        double b0 = 0, b1c = 0, b1s = 0;
        const auto& psis = rev_psi[r.first_blade];
        for (std::size_t k = 0; k < beta.size(); ++k) {
          b0 += beta[k];
          b1c += beta[k] * std::cos(psis[k]);
          b1s += beta[k] * std::sin(psis[k]);
        }
        const double m = static_cast<double>(beta.size());
        rr.beta0_rad = b0 / m;
        rr.beta1c_rad = 2.0 * b1c / m;
        rr.beta1s_rad = 2.0 * b1s / m;
      }
    }
    result.total = Coefficients::FromArray(total);
    result.mach_clamped_count = clamped_rev;
    result.revolution_totals.push_back(result.total);
    result.revolution_unconverged_steps.push_back(rev_unconverged);
    rev_unconverged = 0;
    rev_rotors.push_back(result.rotors);
    for (UnsteadyRotorResult& rr : rev_rotors.back()) rr.blades.clear();
    // A period is at most wake_revolutions long, the mean at the cap
    // average_revolutions: older revolutions are not needed.
    if (static_cast<int>(rev_rotors.size()) >
        std::max(o_.wake_revolutions, o_.average_revolutions)) {
      rev_rotors.erase(rev_rotors.begin());
    }
    const Periodicity p =
        DetectPeriod(result.revolution_totals, o_.wake_revolutions, o_.periodic_tolerance);
    result.periodic = p.period > 0;
    result.period_revolutions = p.period;
    result.last_change = p.change;
    result.averaged_revolutions = 1;
    if (result.period_revolutions > 1) {
      AverageOverRevolutions(rev_rotors, result.period_revolutions, &result);
      result.averaged_revolutions = result.period_revolutions;
    }
    if (result.periodic && rev >= o_.min_revolutions) break;
  }
  // Not periodic at the cap: the mean of the last average_revolutions
  // revolutions (docs/unsteady_model.md, "Periodicity").
  if (!result.periodic && result.revolutions > 0) {
    const int k =
        std::min({o_.average_revolutions, result.revolutions, static_cast<int>(rev_rotors.size())});
    if (k > 1) AverageOverRevolutions(rev_rotors, k, &result);
    result.averaged_revolutions = k;
  }
  // The wake as the march left it.
  for (int i = 0; i < static_cast<int>(result.rotors.size()); ++i) {
    const Rotor& r = rotors_[i];
    for (int b = 0; b < r.blades; ++b) {
      const int g = r.first_blade + b;
      UnsteadyBladeWake w;
      w.rows = rows_ + 1;
      w.nodes = nn_;
      w.sheet_rows = std::min(rows_, near_ + 1) + 1;  // Convect moves rows > near_ rolled up
      w.xyz_m.reserve(static_cast<std::size_t>(w.rows) * nn_ * 3);
      for (int a = 0; a <= rows_; ++a) {
        // Rolled-up rows: the root and tip entries hold the nodes the
        // rolled-up vortices follow (Rolled; the root and tip nodes unless
        // rollup_at_centroids).
        const RolledNodes rolled =
            a > near_ ? Rolled(std::min(a, rows_ - 1), g) : RolledNodes{0, ns_};
        for (int k = 0; k < nn_; ++k) {
          const int node = k == 0 ? rolled.root : k == ns_ ? rolled.tip : k;
          const std::size_t j = Node(a, g, node);
          w.xyz_m.insert(w.xyz_m.end(), {px_[j], py_[j], pz_[j]});
        }
      }
      result.rotors[i].wake.push_back(std::move(w));
    }
  }
  return result;
}

}  // namespace

Periodicity DetectPeriod(const std::vector<Coefficients>& totals, int max_period,
                         double tolerance) {
  const int rev = static_cast<int>(totals.size());
  Periodicity out;
  if (rev < 2) return out;
  const Coefficients& last = totals.back();
  const double scale =
      std::max(std::sqrt(last.cfx * last.cfx + last.cfy * last.cfy + last.cfz * last.cfz), 1e-6);
  auto change_over = [&](int period) {
    double change = 0;
    for (int j = 0; j < period; ++j) {
      const auto a = totals[rev - 1 - j].AsArray();
      const auto b = totals[rev - 1 - j - period].AsArray();
      for (int q = 0; q < 6; ++q) change = std::max(change, std::abs(a[q] - b[q]));
    }
    return change / scale;
  };
  out.change = change_over(1);
  for (int period = 1; period <= max_period && 2 * period <= rev; ++period) {
    const double change = period == 1 ? out.change : change_over(period);
    if (change <= tolerance) {
      out.period = period;
      out.change = change;
      break;
    }
  }
  return out;
}

absl::Status ValidateUnsteadyOptions(const UnsteadyOptions& o) {
  const double pi = std::numbers::pi;
  if (!std::isfinite(o.dpsi) || !(o.dpsi > 0.0) || o.dpsi > pi / 4.0) {
    return Invalid("dpsi", "in (0, pi/4] rad", o.dpsi);
  }
  if (o.span_panels < 1) return Invalid("span_panels", ">= 1", o.span_panels);
  if (o.wake_revolutions < 1) return Invalid("wake_revolutions", ">= 1", o.wake_revolutions);
  if (o.max_revolutions < 1) return Invalid("max_revolutions", ">= 1", o.max_revolutions);
  if (o.average_revolutions < 1 || o.average_revolutions > 500) {
    return Invalid("average_revolutions", "in [1, 500]", o.average_revolutions);
  }
  if (o.min_revolutions < 1) return Invalid("min_revolutions", ">= 1", o.min_revolutions);
  if (!std::isfinite(o.free_wake_revolutions) || !(o.free_wake_revolutions > 0.0)) {
    return Invalid("free_wake_revolutions", "> 0", o.free_wake_revolutions);
  }
  if (!std::isfinite(o.rollup_core_radius_chords) || !(o.rollup_core_radius_chords > 0.0)) {
    return Invalid("rollup_core_radius_chords", "> 0", o.rollup_core_radius_chords);
  }
  if (!std::isfinite(o.periodic_tolerance) || !(o.periodic_tolerance > 0.0)) {
    return Invalid("periodic_tolerance", "> 0", o.periodic_tolerance);
  }
  if (o.core != VortexCore::kVatistas && o.core != VortexCore::kLambOseen) {
    return Invalid("core", "vatistas or lamb_oseen", static_cast<int>(o.core));
  }
  if (!std::isfinite(o.core_radius_chords) || !(o.core_radius_chords > 0.0)) {
    return Invalid("core_radius_chords", "> 0", o.core_radius_chords);
  }
  if (!std::isfinite(o.core_delta) || !(o.core_delta >= 1.0)) {
    return Invalid("core_delta", ">= 1", o.core_delta);
  }
  if (!std::isfinite(o.kinematic_viscosity_m2_s) || !(o.kinematic_viscosity_m2_s > 0.0)) {
    return Invalid("kinematic_viscosity_m2_s", "> 0", o.kinematic_viscosity_m2_s);
  }
  if (!std::isfinite(o.circulation_relaxation) || !(o.circulation_relaxation > 0.0) ||
      o.circulation_relaxation > 1.0) {
    return Invalid("circulation_relaxation", "in (0, 1]", o.circulation_relaxation);
  }
  if (!std::isfinite(o.circulation_tolerance) || !(o.circulation_tolerance > 0.0)) {
    return Invalid("circulation_tolerance", "> 0", o.circulation_tolerance);
  }
  if (!std::isfinite(o.far_wake_revolutions) || !(o.far_wake_revolutions >= 0.0) ||
      o.far_wake_revolutions > 1000.0) {
    return Invalid("far_wake_revolutions", "in [0, 1000]", o.far_wake_revolutions);
  }
  if (!std::isfinite(o.near_wake_angle) || !(o.near_wake_angle > 0.0)) {
    return Invalid("near_wake_angle", "> 0 rad", o.near_wake_angle);
  }
  if (o.max_circulation_iterations < 1) {
    return Invalid("max_circulation_iterations", ">= 1", o.max_circulation_iterations);
  }
  return absl::OkStatus();
}

absl::StatusOr<UnsteadyResult> EvaluateUnsteady(const CaseSpec& spec,
                                                const std::vector<RotorControls>& controls,
                                                const UnsteadyOptions& options,
                                                const Partition& partition,
                                                const std::function<bool()>& is_cancelled) {
  absl::Status s = ValidateUnsteadyOptions(options);
  if (!s.ok()) return s;
  s = ValidateActuatorInputs(spec, controls, ActuatorOptions{}, partition);
  if (!s.ok()) return s;
  std::vector<Rotor> rotors;
  for (int i = 0; i < static_cast<int>(spec.rotors.size()); ++i) {
    absl::StatusOr<Rotor> r = Prepare(spec, i, controls[i], options);
    if (!r.ok()) return r.status();
    rotors.push_back(*std::move(r));
  }
  Solver solver(spec, std::move(rotors), options, partition, is_cancelled);
  return solver.Run();
}

}  // namespace rotortrim::aero
