// Unit tests of trim-openfoam's case writer and converters against closed
// forms: settings validation, rpm, the mesh frame and its transforms, the
// profile and blade tables, the graded mesh, the log and field readers and
// the load integration. No OpenFOAM process.
#include "worker/solvers/openfoam/case_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <vector>

#include "absl/strings/match.h"
#include "worker/aero/airfoil.h"
#include "worker/solvers/openfoam/foam_field.h"
#include "worker/solvers/openfoam/foam_log.h"
#include "worker/solvers/openfoam/loads.h"
#include "worker/solvers/openfoam/warm_start.h"

namespace rotortrim::openfoam {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

aero::CaseSpec CaradonnaTung() {
  aero::CaseSpec spec;
  spec.name = "ct";
  aero::RotorSpec r;
  r.name = "rotor";
  r.blades = 2;
  r.radius_m = 1.143;
  r.root_cutout = 1.0 / 6.0;
  r.chord_m = aero::RadialDistribution::Constant(0.1905);
  r.airfoil.kind = aero::AirfoilSpec::Kind::kBuiltin;
  r.airfoil.name = "naca0012";
  r.omega_rad_s = 0.439 * 340.3 / 1.143;
  spec.rotors = {r};
  return spec;
}

// SettlingDistance relative to the last value, as the adapter uses it with C_T.
double Relative(const std::vector<double>& v, int window) {
  return SettlingDistance(v, window, 1e-9 * std::abs(v.back())) / std::abs(v.back());
}

TEST(OpenFoamSettings, DefaultsAndErrorsNameTheKeyValueAndRule) {
  absl::StatusOr<Settings> s = ParseSettings({});
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->cells_per_radius, 8);
  EXPECT_EQ(s->ranks, 1);
  // Every documented key is a key of the parser.
  EXPECT_EQ(SettingsTable().size(), 16u);
  for (const SettingInfo& info : SettingsTable()) {
    absl::StatusOr<Settings> one = ParseSettings({{info.key, "?"}});
    EXPECT_FALSE(absl::StrContains(one.status().message(), "unknown key")) << info.key;
  }

  s = ParseSettings({{"cells_per_radius", "1"}});
  EXPECT_EQ(s.status().message(),
            "settings.cells_per_radius: \"1\" is out of range: must lie in [2, 64]");
  s = ParseSettings({{"domain_radii", "four"}});
  EXPECT_EQ(s.status().message(), "settings.domain_radii: \"four\" is not a number");
  s = ParseSettings({{"ranks", "2.5"}});
  EXPECT_EQ(s.status().message(), "settings.ranks: \"2.5\" is not an integer");
  s = ParseSettings({{"turbulence", "kEpsilon"}});
  EXPECT_EQ(s.status().message(),
            "settings.turbulence: \"kEpsilon\" is not a known model: use kOmegaSST or laminar");
  s = ParseSettings({{"grid", "L2"}});
  EXPECT_TRUE(absl::StrContains(s.status().message(), "settings.grid: unknown key")) << s.status();
  s = ParseSettings({{"domain_radii", "3"}, {"refined_radii", "3"}});
  EXPECT_EQ(s.status().message(),
            "settings.refined_radii: \"3\" must be less than domain_radii (3)");
  EXPECT_TRUE(ParseSettings({{"version", "v1912"}, {"iterations", "50"}}).ok());
}

TEST(OpenFoamRotor, RpmIsTipMachTimesSpeedOfSoundOverRadius) {
  const aero::CaseSpec spec = CaradonnaTung();
  EXPECT_NEAR(Rpm(spec.rotors[0]), 0.439 * 340.3 / 1.143 * 60.0 / (2.0 * kPi), 1e-9);
  EXPECT_NEAR(Rpm(spec.rotors[0]), 1248.11, 0.01);
}

TEST(OpenFoamRotor, MeshFrameIsTheShaftFrameAndMirrorsACwRotor) {
  const double a = 10.0 * kDeg;
  const DiskFrame ccw = MakeDiskFrame(a, aero::Rotation::kCcw);
  // Mesh y (rotorDisk's axis) is the shaft axis s = (0, cos a, -sin a); mesh z
  // (refDirection, psi = 0) the shaft frame's aft direction (0, sin a, cos a).
  EXPECT_TRUE(ccw.mesh_to_wind.col(1).isApprox(Eigen::Vector3d(0, std::cos(a), -std::sin(a))));
  EXPECT_TRUE(ccw.mesh_to_wind.col(2).isApprox(Eigen::Vector3d(0, std::sin(a), std::cos(a))));
  EXPECT_TRUE(ccw.mesh_to_wind.col(0).isApprox(Eigen::Vector3d(1, 0, 0)));
  // psi = 90 deg (e_psi = axis x refDirection = mesh x) is starboard: advancing side.
  EXPECT_TRUE(
      Eigen::Vector3d(0, 1, 0).cross(Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector3d(1, 0, 0)));
  // Freestream (0, 0, V) enters the forward-tilted disk from above: -V sin a along the axis.
  const Eigen::Vector3d u = FreestreamInMesh(ccw, 50.0);
  EXPECT_NEAR(u.y(), -50.0 * std::sin(a), 1e-12);
  EXPECT_NEAR(u.z(), 50.0 * std::cos(a), 1e-12);
  EXPECT_NEAR(u.x(), 0.0, 1e-12);
  // Thrust along the mesh axis gives a propulsive (-Z) force in the wind frame.
  EXPECT_TRUE(ForceToWind(ccw, {0, 100, 0})
                  .isApprox(Eigen::Vector3d(0, 100 * std::cos(a), -100 * std::sin(a))));

  // cw: the ccw mirror image through YZ: CFX, CMY, CMZ change sign (docs/conventions.md).
  const DiskFrame cw = MakeDiskFrame(0.0, aero::Rotation::kCw);
  EXPECT_TRUE(ForceToWind(cw, {1, 2, 3}).isApprox(Eigen::Vector3d(-1, 2, 3)));
  EXPECT_TRUE(MomentToWind(cw, {4, 5, 6}).isApprox(Eigen::Vector3d(4, -5, -6)));
  EXPECT_TRUE(MomentToWind(ccw, {4, 0, 0}).isApprox(Eigen::Vector3d(4, 0, 0)));
}

TEST(OpenFoamRotor, ProfileTableSamplesTheAirfoilInDegreesAsAlphaCdCl) {
  const aero::LinearAirfoil linear(5.73, 0.011);
  const std::vector<ProfileRow> rows = ProfileTable(linear, 0.3);
  ASSERT_EQ(rows.front().alpha_deg, -180);
  ASSERT_EQ(rows.back().alpha_deg, 180);
  for (size_t i = 1; i < rows.size(); ++i) ASSERT_GT(rows[i].alpha_deg, rows[i - 1].alpha_deg);
  for (const ProfileRow& r : rows) {
    if (std::abs(r.alpha_deg) <= 30) {
      EXPECT_NEAR(r.cl, 5.73 * r.alpha_deg * kDeg, 1e-12) << r.alpha_deg;
      EXPECT_EQ(std::fmod(r.alpha_deg, 1.0), 0.0);
    }
    EXPECT_DOUBLE_EQ(r.cd, 0.011);
  }
  // The builtin C81 table at its own sample points.
  aero::AirfoilSpec spec;
  spec.kind = aero::AirfoilSpec::Kind::kBuiltin;
  spec.name = "naca0012";
  absl::StatusOr<std::shared_ptr<const aero::Airfoil>> naca = aero::MakeAirfoil(spec, "a");
  ASSERT_TRUE(naca.ok());
  for (const ProfileRow& r : ProfileTable(**naca, 0.33)) {
    const aero::Airfoil::Coeffs c = (*naca)->At(r.alpha_deg * kDeg, 0.33);
    EXPECT_DOUBLE_EQ(r.cl, c.cl);
    EXPECT_DOUBLE_EQ(r.cd, c.cd);
  }
}

TEST(OpenFoamRotor, BladeTableRunsFromTheRootCutoutToTheTipWithTwistFromTheAxis) {
  aero::RotorSpec r = CaradonnaTung().rotors[0];
  r.twist_linear_rad = -8.0 * kDeg;
  const std::vector<BladeRow> rows = BladeTable(r, 11);
  ASSERT_EQ(rows.size(), 11u);
  EXPECT_NEAR(rows.front().radius_m, 1.143 / 6.0, 1e-12);
  EXPECT_NEAR(rows.back().radius_m, 1.143, 1e-12);
  for (const BladeRow& b : rows) {
    EXPECT_NEAR(b.twist_deg, -8.0 * b.radius_m / 1.143, 1e-9);
    EXPECT_DOUBLE_EQ(b.chord_m, 0.1905);
  }
}

TEST(OpenFoamRotor, InducedVelocityGuessIsBladeElementMomentumInHover) {
  const aero::RotorSpec r = CaradonnaTung().rotors[0];
  const double sigma = 2 * 0.1905 / (kPi * 1.143), a = 2 * kPi, th = 8 * kDeg;
  const double lambda = sigma * a / 16 * (std::sqrt(1 + 32 * th / (sigma * a)) - 1);
  EXPECT_NEAR(InducedVelocityGuess(r, th, 0, a), lambda * r.TipSpeed(), 1e-9);
  const double vh = lambda * r.TipSpeed();
  EXPECT_NEAR(InducedVelocityGuess(r, th, 30, a), vh * vh / std::sqrt(900 + vh * vh), 1e-9);
  EXPECT_EQ(InducedVelocityGuess(r, -1 * kDeg, 0, a), 0.0);
}

TEST(OpenFoamMesh, GradedAxisHasAnOddUniformCoreAndFillsTheDomain) {
  const GradedAxis a = MakeGradedAxis(0.1, 0.5, 3.0, 1.2);
  EXPECT_EQ(a.cells[1] % 2, 1);
  EXPECT_NEAR(a.knots[2], 0.5 * a.cells[1] * 0.1, 1e-12);
  EXPECT_GE(a.knots[2], 0.5);
  EXPECT_EQ(a.knots[3], 3.0);
  // The outer segment: first cell h, geometric, total length outer - inner.
  const int n = a.cells[2];
  const double g = std::pow(a.ratio[2], 1.0 / (n - 1));
  EXPECT_LE(g, 1.2 + 1e-9);
  EXPECT_NEAR(0.1 * (std::pow(g, n) - 1) / (g - 1), a.knots[3] - a.knots[2], 1e-6);
  EXPECT_NEAR(a.ratio[0], 1.0 / a.ratio[2], 1e-12);
  const GradedAxis u = MakeGradedAxis(0.1, 0.5, 3.0, 1.0);
  EXPECT_EQ(u.ratio[2], 1.0);
  EXPECT_EQ(u.cells[2], static_cast<int>(std::ceil((3.0 - u.knots[2]) / 0.1 - 1e-9)));
}

TEST(OpenFoamMesh, DecomposedMeshesAreCutBetweenLayersAwayFromTheDisk) {
  for (int ranks : {1, 2, 3, 4, 7}) {
    absl::StatusOr<Settings> s = ParseSettings({{"ranks", std::to_string(ranks)}});
    ASSERT_TRUE(s.ok());
    const MeshPlan p = PlanMesh(1.143, *s);
    const int layers = p.y.cells[0] + p.y.cells[1] + p.y.cells[2];
    if (ranks > 1) {
      EXPECT_EQ(layers % ranks, 0) << ranks;
      const int disk = p.y.cells[0] + (p.y.cells[1] - 1) / 2;
      for (int m = 1; m < ranks; ++m) {
        const int cut = m * layers / ranks;
        EXPECT_TRUE(cut <= disk - kClearLayers || cut >= disk + 1 + kClearLayers)
            << ranks << " ranks, cut " << cut << ", disk layer " << disk;
      }
    }
    // The upper segment still fills the domain from a first cell h.
    const int n = p.y.cells[2];
    const double g = std::pow(p.y.ratio[2], 1.0 / (n - 1));
    EXPECT_NEAR(p.h * (std::pow(g, n) - 1) / (g - 1), p.y.knots[3] - p.y.knots[2], 1e-6) << ranks;
  }
}

TEST(OpenFoamCase, WritesTheRotorDiskFromTheCaseAndControls) {
  const aero::CaseSpec spec = CaradonnaTung();
  aero::RotorControls c;
  c.theta0 = 8 * kDeg;
  c.theta1c = 1 * kDeg;
  c.theta1s = -2 * kDeg;
  absl::StatusOr<Settings> s = ParseSettings({{"cells_per_radius", "4"}, {"ranks", "2"}});
  ASSERT_TRUE(s.ok());
  absl::StatusOr<FoamCase> fc = BuildCase(spec, c, *s);
  ASSERT_TRUE(fc.ok()) << fc.status();
  const std::string& fv = fc->files.at("system/fvOptions");
  for (const char* want :
       {"type rotorDisk;", "nBlades 2;", "axis (0 1 0);", "refDirection (0 0 1);", "rpm 1248.10",
        "theta0 8;", "theta1c 1;", "theta1s -2;", "trimModel fixedTrim;", "type lookup;", "(-180 ",
        "rhoRef 1.225;"}) {
    EXPECT_TRUE(absl::StrContains(fv, want)) << want;
  }
  EXPECT_TRUE(absl::StrContains(fc->files.at("system/decomposeParDict"), "numberOfSubdomains 2;"));
  EXPECT_TRUE(absl::StrContains(fc->files.at("system/topoSetDict"), "cylinderAnnulusToCell"));
  EXPECT_TRUE(absl::StrContains(fc->files.at("0/U"), "pressureInletOutletVelocity"));  // hover
  EXPECT_NE(fc->MeshKey(), "");

  aero::CaseSpec forward = spec;
  forward.flight.speed_m_s = 40;
  fc = BuildCase(forward, c, *s);
  ASSERT_TRUE(fc.ok());
  EXPECT_TRUE(absl::StrContains(fc->files.at("0/U"), "freestreamVelocity"));

  aero::CaseSpec two = spec;
  two.rotors.push_back(spec.rotors[0]);
  EXPECT_EQ(BuildCase(two, c, *s).status().message(),
            "case.rotors: 2 rotors; trim-openfoam computes one rotor");
}

TEST(OpenFoamLog, ReadsIterationsResidualsAndThrustAcrossSplitChunks) {
  const std::string text =
      "Time = 1\n\nrotorDisk output:\n    Effective drag = -1\n    Effective lift = 500.5\n"
      "smoothSolver:  Solving for Ux, Initial residual = 0.2, Final residual = 0.01, No Iterations "
      "1\n"
      "smoothSolver:  Solving for Uy, Initial residual = 0.3, Final residual = 0.01, No Iterations "
      "1\n"
      "GAMG:  Solving for p, Initial residual = 0.05, Final residual = 0.001, No Iterations 3\n"
      "ExecutionTime = 0.12 s  ClockTime = 0 s\n\n"
      "Time = 2\n    Effective lift = 501\n"
      "smoothSolver:  Solving for Ux, Initial residual = 0.02, Final residual = 0.01, No "
      "Iterations 1\n"
      "smoothSolver:  Solving for Uy, Initial residual = 0.01, Final residual = 0.01, No "
      "Iterations 1\n";
  SolverLogParser p;
  for (size_t i = 0; i < text.size(); i += 7) p.Feed(text.substr(i, 7));
  const SolverLog& log = p.log();
  EXPECT_EQ(log.iterations, 2);
  EXPECT_EQ(log.time, "2");
  EXPECT_EQ(log.completed, 1);
  EXPECT_EQ(log.completed_time, "1");  // the iteration whose fields are written
  ASSERT_EQ(log.lift.size(), 2u);
  EXPECT_DOUBLE_EQ(log.lift[1], 501);
  EXPECT_DOUBLE_EQ(log.last_residual.at("U"), 0.02);
  EXPECT_DOUBLE_EQ(log.last_residual.at("p"), 0.05);
  EXPECT_DOUBLE_EQ(LargestResidual(log), 0.05);
  EXPECT_TRUE(std::isinf(Relative(log.lift, 1)));  // needs kSettlingMinWindows windows + 1
  std::vector<double> with_nan(kSettlingMinWindows * 2 + 1, 1.0);
  EXPECT_EQ(Relative(with_nan, 2), 0.0);
  with_nan[3] = NAN;
  EXPECT_TRUE(std::isinf(Relative(with_nan, 2)));
  EXPECT_EQ(Tail("a\nb\nc\n", 2), "b\nc\n");
}

TEST(OpenFoamLog, SettlingEstimatesTheDistanceToTheConvergedValue) {
  // L(n) = 500 + A q^n: one mode, fitted exactly: the estimate is A q^n / L(n)
  // once the drift over a window is more than the remaining distance.
  const double a = 5.0, q = 0.99;
  std::vector<double> lift;
  for (int n = 0; n <= 300; ++n) lift.push_back(500 + a * std::pow(q, n));
  EXPECT_NEAR(Relative(lift, 20), a * std::pow(q, 300) / lift.back(), 1e-12);
  // A fast decay: the last window's own spread dominates.
  std::vector<double> fast;
  for (int n = 0; n <= 200; ++n) fast.push_back(500 + a * std::pow(0.8, n));
  EXPECT_NEAR(Relative(fast, 20), (fast[181] - fast[200]) / fast[200], 1e-15);
  // Not contracting (linear drift): unbounded. A two-iteration cycle: its amplitude.
  std::vector<double> drift, cycle;
  for (int n = 0; n <= 200; ++n) {
    drift.push_back(500 + 0.001 * n);
    cycle.push_back(n % 2 ? 502 : 498);
  }
  EXPECT_GT(Relative(drift, 20), 1.0);
  EXPECT_NEAR(Relative(cycle, 20), 4.0 / 498, 1e-15);
  // Converged to round-off.
  EXPECT_EQ(Relative(std::vector<double>(201, 269.43), 20), 0.0);
  // Too short for the span of kSettlingMinWindows windows.
  EXPECT_TRUE(std::isinf(Relative(std::vector<double>(200, 269.43), 20)));
}

// The estimate that used only the changes over the last two windows, d1 r /
// (1 - r) with r = d1 / d2, or the last window's spread if larger.
double TwoWindowRelative(const std::vector<double>& v, int w) {
  const size_t n = v.size();
  if (n < 2 * static_cast<size_t>(w) + 1) return std::numeric_limits<double>::infinity();
  double within = 0;
  for (size_t i = n - w; i < n; ++i) within = std::max(within, std::abs(v[i] - v.back()));
  const double d1 = std::abs(v.back() - v[n - 1 - w]),
               d2 = std::abs(v[n - 1 - w] - v[n - 1 - 2 * w]);
  const double r = d1 / d2;
  const double remaining = r < 1 ? d1 * r / (1 - r) : std::numeric_limits<double>::infinity();
  return std::max(within, remaining) / std::abs(v.back());
}

// Sampled histories whose limit is known (1): where each estimate first
// passes the tolerance, and whether the new one ever passes it short of the
// limit. The window is 4 samples, as the adapter's defaults give (20
// iterations written every 5).
struct StopPoint {
  long two_window = -1, settling = -1;                    // first sample within the tolerance
  double two_window_distance = 0, settling_distance = 0;  // the true distance there
  long short_stops = 0;     // samples where the estimate passes but the true distance does not
  long underestimates = 0;  // samples where the estimate is below the true distance
};
StopPoint Stops(double (*history)(int), double tolerance) {
  constexpr int kWindow = 4;
  StopPoint s;
  std::vector<double> v;
  for (int n = 0; n < 2000; ++n) {
    v.push_back(history(n));
    const double truth = std::abs(v.back() - 1) / std::abs(v.back());
    const double old = TwoWindowRelative(v, kWindow);
    const double now = Relative(v, kWindow);
    if (s.two_window < 0 && old <= tolerance) s.two_window = n, s.two_window_distance = truth;
    if (s.settling < 0 && now <= tolerance) s.settling = n, s.settling_distance = truth;
    if (now <= tolerance && truth > tolerance) ++s.short_stops;
    if (now < truth * (1 - 1e-6)) ++s.underestimates;
  }
  return s;
}

TEST(OpenFoamLog, SettlingIsABoundForTwoRatesAndDampedOscillations) {
  const double tol = 1e-4;
  // A fast start and a slow mode of the other sign: the history passes its
  // limit and comes back. The two-window estimate stops at the turn, 17
  // tolerances away; the fit of two modes is exact and never below the truth.
  StopPoint s =
      Stops([](int n) { return 1 + 0.05 * std::pow(0.8, n) - 0.004 * std::pow(0.97, n); }, tol);
  EXPECT_GT(s.two_window_distance, 10 * tol) << s.two_window;
  EXPECT_GT(s.settling, s.two_window);
  EXPECT_LE(s.settling_distance, tol) << s.settling;
  EXPECT_EQ(s.short_stops, 0);
  EXPECT_EQ(s.underestimates, 0);
  // A damped oscillation (period 60 samples, 3 % decay per sample): the
  // two-window estimate stops near an extremum, 40 tolerances away.
  s = Stops([](int n) { return 1 + 0.01 * std::pow(0.97, n) * std::cos(2 * kPi * n / 60); }, tol);
  EXPECT_GT(s.two_window_distance, 10 * tol) << s.two_window;
  EXPECT_LE(s.settling_distance, tol) << s.settling;
  EXPECT_EQ(s.short_stops, 0);
  EXPECT_EQ(s.underestimates, 0);
  // Three modes (a fast start and a damped oscillation), more than the fit
  // represents: its misfit keeps the estimate from passing short.
  s = Stops(
      [](int n) {
        return 1 + 0.05 * std::pow(0.8, n) +
               0.003 * std::pow(0.985, n) * std::cos(2 * kPi * n / 120);
      },
      tol);
  EXPECT_GT(s.two_window_distance, 10 * tol) << s.two_window;
  EXPECT_LE(s.settling_distance, tol) << s.settling;
  EXPECT_EQ(s.short_stops, 0);
}

TEST(OpenFoamField, ReadsUniformAndNonuniformFieldsAndRejectsNan) {
  absl::StatusOr<std::vector<double>> v = ParseInternalField(
      "FoamFile{}\ndimensions [0 1 -1 0 0 0 0];\ninternalField   nonuniform List<vector> \n2\n(\n"
      "(1 2 3)\n(4 5 -6e-1)\n)\n;\nboundaryField {}",
      3, "U");
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(*v, (std::vector<double>{1, 2, 3, 4, 5, -0.6}));
  v = ParseInternalField("internalField uniform 0.25;", 1, "V");
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, std::vector<double>{0.25});
  v = ParseInternalField("internalField nonuniform List<scalar> 2(1 nan);", 1, "p");
  EXPECT_EQ(v.status().message(), "p: internalField: entry 1 is not a finite value");
  v = ParseInternalField("internalField nonuniform List<scalar> 3(1 2);", 1, "p");
  EXPECT_FALSE(v.ok());
  v = ParseInternalField("dimensions [];", 1, "p");
  EXPECT_EQ(v.status().message(), "p: internalField: missing");
}

TEST(OpenFoamLoads, IntegratesTheForceDensityAndNormalizesInTheWindFrame) {
  aero::CaseSpec spec = CaradonnaTung();
  spec.rotors[0].hub_m = {2.0, 0.0, 0.0};  // starboard of the reference point
  spec.reference.point_m = {0.0, 0.0, 0.0};
  // Two cells at mesh (+-0.5, 0, 0), force density (0, 10, 0) and (0, 20, 0), 0.1 m^3.
  absl::StatusOr<MeshLoads> m = IntegrateForce({0.5, 0, 0, -0.5, 0, 0, 9, 9, 9}, {0.1, 0.1, 0.1},
                                               {0, 10, 0, 0, 20, 0, 0, 0, 0}, 1.225);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_TRUE(m->force.isApprox(Eigen::Vector3d(0, 1.225 * 3, 0)));
  // M = sum c x F: (0.5,0,0)x(0,1.225,0) + (-0.5,0,0)x(0,2.45,0) = (0,0,-0.6125).
  EXPECT_TRUE(m->moment.isApprox(Eigen::Vector3d(0, 0, -0.6125)));
  const DiskFrame f = MakeDiskFrame(0, aero::Rotation::kCcw);
  const RotorCoefficients c = ToCoefficients(*m, f, spec);
  const aero::RotorSpec& r = spec.rotors[0];
  const double q = 1.225 * kPi * r.radius_m * r.radius_m * r.TipSpeed() * r.TipSpeed();
  EXPECT_NEAR(c.total.cfy, 3.675 / q, 1e-15);
  EXPECT_NEAR(c.ct, 3.675 / q, 1e-15);
  // Hub 2 m starboard: CMZ = (-0.6125 + 2 * 3.675) / (q R) (docs/conventions.md).
  EXPECT_NEAR(c.total.cmz, (-0.6125 + 2 * 3.675) / (q * r.radius_m), 1e-15);
  EXPECT_FALSE(IntegrateForce({0, 0, 0}, {1, 2}, {0, 0, 0}, 1).ok());
}

// The saved solutions stay within their bound: the least recently used go
// first, never the one just saved, never one in use, and unfinished saves
// older than a day go too.
TEST(WarmStart, SavedSolutionsAreKeptWithinTheirBoundLeastRecentlyUsedFirst) {
  namespace fs = std::filesystem;
  char tmpl[] = "/tmp/rotortrim-warm-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const fs::path dir = tmpl;
  const auto now = fs::file_time_type::clock::now();
  // Five saved solutions of 1 MB each, last used 5, 4, 3, 2 and 1 hours ago.
  for (int i = 0; i < 5; ++i) {
    const fs::path d = dir / ("eval-" + std::to_string(i));
    fs::create_directories(d);
    std::ofstream(d / "U") << std::string(1'000'000 - 8, 'u');
    std::ofstream(d / "mesh.key") << "meshkey!";
    fs::last_write_time(d / "mesh.key", now - std::chrono::hours(5 - i));
  }
  fs::create_directories(dir / ".eval-9.123");  // an adapter died while saving
  fs::last_write_time(dir / ".eval-9.123", now - std::chrono::hours(30));
  // eval-0 (the oldest) was just saved: it stays; the next two oldest go.
  const PruneSummary p = PruneSaved(dir.string(), 3'000'000, "eval-0");
  EXPECT_EQ(p.removed, 2);
  EXPECT_EQ(p.freed_bytes, 2'000'000);
  EXPECT_EQ(p.kept_bytes, 3'000'000);
  EXPECT_TRUE(fs::exists(dir / "eval-0"));
  EXPECT_FALSE(fs::exists(dir / "eval-1"));
  EXPECT_FALSE(fs::exists(dir / "eval-2"));
  EXPECT_TRUE(fs::exists(dir / "eval-3"));
  EXPECT_TRUE(fs::exists(dir / "eval-4"));
  EXPECT_FALSE(fs::exists(dir / ".eval-9.123"));
  // A start from eval-3 marks it used: with a bound of one solution, eval-4
  // (older now) goes, and eval-3, used within the last 10 minutes, stays.
  fs::create_directories(dir / "zero");
  std::ofstream(dir / "zero" / "U") << "cold";
  bool restored = false;
  std::string why;
  ASSERT_TRUE(
      RestoreFields(dir.string(), "eval-3", "meshkey!", (dir / "zero").string(), &restored, &why)
          .ok());
  EXPECT_TRUE(restored) << why;
  const PruneSummary q = PruneSaved(dir.string(), 1'000'000, "eval-0");
  EXPECT_EQ(q.removed, 1);
  EXPECT_FALSE(fs::exists(dir / "eval-4"));
  EXPECT_TRUE(fs::exists(dir / "eval-3"));
  EXPECT_EQ(q.kept_bytes, 2'000'000);  // above the bound: nothing more may go
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rotortrim::openfoam
