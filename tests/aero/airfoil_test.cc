#include "worker/aero/airfoil.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "tests/aero/test_cases.h"
#include "worker/aero/airfoil.h"

namespace rotortrim::aero {
namespace {

using testing::Deg;
using testing::kPi;

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(0.3), 0.3);
  EXPECT_NEAR(WrapAngle(0.3 + 2 * kPi), 0.3, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.3 - 4 * kPi), -0.3, 1e-12);
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
}

TEST(LinearAirfoil, LinearLiftConstantDragNoStall) {
  const LinearAirfoil a(5.73, 0.01);
  for (double alpha : {Deg(-30), Deg(-10), 0.0, Deg(5), Deg(20), Deg(44)}) {
    EXPECT_NEAR(a.At(alpha, 0.3).cl, 5.73 * alpha, 1e-12);
    EXPECT_EQ(a.At(alpha, 0.3).cd, 0.01);
  }
  EXPECT_EQ(a.At(0.1, 0.0).cl, a.At(0.1, 0.9).cl);  // Mach ignored
}

TEST(LinearAirfoil, ReverseFlowIsPeriodicWithHalfTurnAndContinuous) {
  const LinearAirfoil a(2 * kPi, 0.0);
  // Flow from the trailing edge: alpha near +-180 deg behaves like alpha -+ 180.
  EXPECT_NEAR(a.At(kPi - 0.1, 0).cl, a.At(-0.1, 0).cl, 1e-12);
  EXPECT_NEAR(a.At(-kPi + 0.1, 0).cl, a.At(0.1, 0).cl, 1e-12);
  for (double alpha = -3.0; alpha < 3.0; alpha += 0.05) {
    EXPECT_NEAR(a.At(alpha + kPi, 0).cl, a.At(alpha, 0).cl, 1e-9);
  }
  // Flat-plate-like: no lift with the chord normal to the flow; continuous
  // through 45 and 90 deg.
  EXPECT_NEAR(a.At(kPi / 2, 0).cl, 0.0, 1e-12);
  EXPECT_NEAR(a.At(-kPi / 2, 0).cl, 0.0, 1e-12);
  const double e = 1e-9;
  for (double edge : {kPi / 4, kPi / 2, 3 * kPi / 4, kPi, -kPi / 4, -kPi / 2}) {
    EXPECT_NEAR(a.At(edge - e, 0).cl, a.At(edge + e, 0).cl, 1e-7) << edge;
  }
}

// The builtin naca0012 is the shipped C81 table read by the same reader.
std::shared_ptr<const Airfoil> Builtin() {
  AirfoilSpec spec;
  spec.kind = AirfoilSpec::Kind::kBuiltin;
  spec.name = "naca0012";
  absl::StatusOr<std::shared_ptr<const Airfoil>> a = MakeAirfoil(spec, "a");
  EXPECT_TRUE(a.ok()) << a.status();
  return *a;
}

TEST(BuiltinNaca0012, IsTheShippedC81FileCoveringTheFullRange) {
  const absl::StatusOr<C81Airfoil> shipped =
      C81Airfoil::ReadFile(std::string(ROTORTRIM_SOURCE_DIR) + "/cases/airfoils/naca0012.c81");
  ASSERT_TRUE(shipped.ok()) << shipped.status();
  EXPECT_EQ(BuiltinAirfoilText("naca0012").size() > 1000, true);
  const std::shared_ptr<const Airfoil> b = Builtin();
  for (const C81Table* t : {&shipped->lift(), &shipped->drag(), &shipped->moment()}) {
    EXPECT_EQ(t->alphas_deg.front(), -180.0);
    EXPECT_EQ(t->alphas_deg.back(), 180.0);
    EXPECT_EQ(t->machs.front(), 0.0);
    EXPECT_EQ(t->machs.back(), 0.9);
  }
  for (double alpha = -180; alpha <= 180; alpha += 7.3) {
    for (double mach : {0.0, 0.35, 0.62, 0.9}) {
      const Airfoil::Coeffs x = b->At(Deg(alpha), mach), y = shipped->At(Deg(alpha), mach);
      EXPECT_EQ(x.cl, y.cl);
      EXPECT_EQ(x.cd, y.cd);
      EXPECT_EQ(x.cm, y.cm);
    }
  }
}

TEST(BuiltinNaca0012, SymmetricPositiveDragAndClampCount) {
  const std::shared_ptr<const Airfoil> a = Builtin();
  for (double alpha = Deg(-179); alpha < Deg(180); alpha += Deg(1.0)) {
    for (double mach : {0.1, 0.5, 0.85}) {
      EXPECT_NEAR(a->At(-alpha, mach).cl, -a->At(alpha, mach).cl, 1e-12) << alpha;
      EXPECT_NEAR(a->At(-alpha, mach).cd, a->At(alpha, mach).cd, 1e-12) << alpha;
      EXPECT_GT(a->At(alpha, mach).cd, 0.0);
      EXPECT_FALSE(a->At(alpha, mach).mach_clamped);
    }
  }
  EXPECT_TRUE(a->At(0.05, 0.95).mach_clamped);
  EXPECT_EQ(a->At(0.05, 0.95).cl, a->At(0.05, 0.9).cl);  // held at the last column
}

// Low-speed lift: slope 0.106 / deg (tolerance 0.002 / deg), maximum lift
// 1.35 +- 0.05 between 13 and 16 deg; drag of Sheldahl & Klimas (SAND80-2114)
// at Re = 2e6 within 0.0003.
TEST(BuiltinNaca0012, MatchesLowSpeedData) {
  const std::shared_ptr<const Airfoil> a = Builtin();
  EXPECT_NEAR(a->At(Deg(4), 0.0).cl / 4.0, 0.106, 0.002);
  EXPECT_NEAR(a->At(Deg(4), 0.0).dcl_dalpha, 0.106 * 180 / kPi, 0.002 * 180 / kPi);
  double clmax = 0, at = 0;
  for (double alpha = 0; alpha < 25; alpha += 0.25) {
    const double cl = a->At(Deg(alpha), 0.0).cl;
    if (cl > clmax) clmax = cl, at = alpha;
  }
  EXPECT_NEAR(clmax, 1.35, 0.05);
  EXPECT_GE(at, 13.0);
  EXPECT_LE(at, 16.0);
  const struct {
    double alpha_deg, cd;
  } data[] = {{0, 0.0064}, {2, 0.0066},  {4, 0.0073},  {6, 0.0090},
              {8, 0.0105}, {10, 0.0128}, {12, 0.0155}, {14, 0.0191}};
  for (const auto& d : data) {
    EXPECT_NEAR(a->At(Deg(d.alpha_deg), 0.0).cd, d.cd, 0.0003) << d.alpha_deg;
  }
  // Separated flow with the chord normal to the flow.
  EXPECT_NEAR(a->At(Deg(90), 0.2).cd, 1.9, 0.05);
  EXPECT_NEAR(a->At(Deg(90), 0.2).cl, 0.0, 0.01);
  // Reverse flow (trailing edge leading): negative lift for alpha just below 180 deg.
  EXPECT_LT(a->At(Deg(175), 0.2).cl, -0.3);
}

// Prandtl-Glauert below stall: cl(M) / cl(0) = 1 / sqrt(1 - M^2) within 1% up
// to M = 0.6 at 2 deg; drag divergence: cd at 0 deg rises by more than 0.005
// between M = 0.7 and 0.85.
TEST(BuiltinNaca0012, CompressibilityTrends) {
  const std::shared_ptr<const Airfoil> a = Builtin();
  for (double mach : {0.3, 0.4, 0.5, 0.6}) {
    EXPECT_NEAR(a->At(Deg(2), mach).cl / a->At(Deg(2), 0.0).cl, 1.0 / std::sqrt(1 - mach * mach),
                0.01)
        << mach;
  }
  EXPECT_GT(a->At(0.0, 0.85).cd - a->At(0.0, 0.7).cd, 0.005);
  // Maximum lift falls with Mach.
  double prev = 10;
  for (double mach : {0.0, 0.3, 0.5, 0.7, 0.9}) {
    double clmax = 0;
    for (double alpha = 0; alpha < 25; alpha += 0.25) {
      clmax = std::max(clmax, a->At(Deg(alpha), mach).cl);
    }
    EXPECT_LT(clmax, prev) << mach;
    prev = clmax;
  }
}

// ---------------------------------------------------------------------------
// C81 tables.

std::string F7(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%7.*f", decimals, v);
  return buf;
}

std::string Header(const std::string& name, std::vector<int> counts) {
  std::string h = name;
  h.resize(30, ' ');
  for (int c : counts) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%2d", c);
    h += buf;
  }
  return h + "\n";
}

// A table with values f(alpha_deg, mach), 9 values a line.
std::string Table(const std::vector<double>& machs, const std::vector<double>& alphas,
                  double (*f)(double, double)) {
  std::string t = "       ";
  for (std::size_t j = 0; j < machs.size(); ++j) {
    if (j > 0 && j % 9 == 0) t += "\n       ";
    t += F7(machs[j], 3);
  }
  t += "\n";
  for (double alpha : alphas) {
    t += F7(alpha, 2);
    for (std::size_t j = 0; j < machs.size(); ++j) {
      if (j > 0 && j % 9 == 0) t += "\n       ";
      t += F7(f(alpha, machs[j]), 4);
    }
    t += "\n";
  }
  return t;
}

double LiftOf(double alpha_deg, double mach) { return 0.1 * alpha_deg * (1.0 + mach) / 10.0; }
double DragOf(double alpha_deg, double mach) {
  return 0.01 + 0.001 * std::abs(alpha_deg) + mach * 0.01;
}
double MomentOf(double alpha_deg, double) { return -0.001 * alpha_deg; }

const std::vector<double> kAlphas = {-180, -90, -10, 0, 10, 90, 180};

std::string SmallC81(const std::vector<double>& machs) {
  const int n = static_cast<int>(machs.size());
  const int na = static_cast<int>(kAlphas.size());
  return Header("TEST0012", {n, na, n, na, n, na}) + Table(machs, kAlphas, LiftOf) +
         Table(machs, kAlphas, DragOf) + Table(machs, kAlphas, MomentOf);
}

TEST(C81Airfoil, ParsesAndInterpolatesBilinearly) {
  absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(SmallC81({0.0, 0.5}), "mem.c81");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->name(), "TEST0012");
  EXPECT_EQ(a->lift().machs.size(), 2u);
  EXPECT_EQ(a->lift().alphas_deg.size(), kAlphas.size());
  // Tabulated values are linear in alpha within [-10, 10] and in Mach.
  const Airfoil::Coeffs c = a->At(Deg(5.0), 0.25);
  EXPECT_NEAR(c.cl, LiftOf(5.0, 0.25), 1e-4);
  EXPECT_NEAR(c.cd, DragOf(5.0, 0.25), 1e-4);
  EXPECT_NEAR(c.cm, MomentOf(5.0, 0.25), 1e-4);
  // Mach beyond the table holds the last column.
  EXPECT_NEAR(a->At(Deg(5.0), 0.9).cl, LiftOf(5.0, 0.5), 1e-4);
  EXPECT_NEAR(a->At(Deg(5.0), -0.1).cl, LiftOf(5.0, 0.0), 1e-4);
  // Angles are wrapped before the lookup.
  EXPECT_NEAR(a->At(Deg(5.0) + 2 * kPi, 0.25).cl, c.cl, 1e-12);
}

TEST(C81Airfoil, ReadsContinuationLinesForMoreThanNineMachs) {
  std::vector<double> machs;
  for (int j = 0; j < 11; ++j) machs.push_back(0.08 * j);
  absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(SmallC81(machs), "mem.c81");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->drag().machs.size(), 11u);
  EXPECT_NEAR(a->drag().machs.back(), 0.8, 1e-12);
  EXPECT_NEAR(a->At(Deg(10.0), 0.8).cd, DragOf(10.0, 0.8), 1e-4);
  EXPECT_NEAR(a->At(Deg(-10.0), 0.7).cl, LiftOf(-10.0, 0.7), 1e-4);
}

TEST(C81Airfoil, RejectsMalformedFiles) {
  const auto expect_error = [](const std::string& text, const std::string& fragment) {
    absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(text, "bad.c81");
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(a.status().message().find(fragment), std::string::npos) << a.status();
    EXPECT_EQ(a.status().message().rfind("bad.c81:", 0), 0u) << a.status();
  };
  expect_error("", "missing header");
  expect_error(Header("X", {2, 7, 2}) + "", "header must hold");
  const std::string good = SmallC81({0.0, 0.5});
  // Truncated after the CL table (header, Mach row and 7 angle rows).
  std::size_t end = 0;
  for (int line = 0; line < 9; ++line) end = good.find('\n', end) + 1;
  expect_error(good.substr(0, end), "CD Mach count 2 needs 9 lines after the header");
  // Mach numbers not increasing.
  expect_error(Header("X", {2, 7, 2, 7, 2, 7}) + Table({0.5, 0.5}, kAlphas, LiftOf) +
                   Table({0.5, 0.5}, kAlphas, DragOf) + Table({0.5, 0.5}, kAlphas, MomentOf),
               "strictly increasing");
  // Angles not spanning -180..180.
  const std::vector<double> short_alphas = {-10, 0, 10};
  expect_error(Header("X", {1, 3, 1, 3, 1, 3}) + Table({0.0}, short_alphas, LiftOf) +
                   Table({0.0}, short_alphas, DragOf) + Table({0.0}, short_alphas, MomentOf),
               "must span -180..180");
  // A non-numeric field.
  std::string corrupt = good;
  corrupt.replace(corrupt.find("\n") + 1 + 7, 7, "  abc  ");
  expect_error(corrupt, "not a number");
}

TEST(C81Airfoil, ErrorsGiveFileAndLine) {
  const std::string good = SmallC81({0.0, 0.5});
  // Drop the last angle row of the CM table: the file ends early.
  std::string truncated = good.substr(0, good.rfind('\n', good.size() - 2) + 1);
  absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(truncated, "t.c81");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message(),
            "t.c81:1: CM angle count 7 (with CM Mach count 2) needs 24 lines after the header, "
            "the file holds only 23 (it ends at line 24): the header counts must match the "
            "tables present");
  // Angles not increasing: swap two rows of the CL table (lines 4 and 5).
  std::vector<std::string> lines;
  std::size_t b = 0;
  while (b < good.size()) {
    const std::size_t e = good.find('\n', b);
    lines.push_back(good.substr(b, e - b));
    b = e + 1;
  }
  std::swap(lines[3], lines[4]);
  std::string swapped;
  for (const std::string& l : lines) swapped += l + "\n";
  a = C81Airfoil::Parse(swapped, "s.c81");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message(),
            "s.c81:5: CL table: angles must be strictly increasing (-90 after -10)");
}

// Header counts are checked against the documented maximum table size and
// against the numbers the file actually holds before anything is allocated:
// a 28-byte file asking for 2^31 angle rows is an error, not a bad_alloc.
TEST(C81Airfoil, RejectsHeaderCountsBeyondTheFile) {
  const auto expect_error = [](const std::string& text, const std::string& fragment) {
    absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(text, "big.c81");
    ASSERT_FALSE(a.ok()) << text;
    EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(a.status().message().rfind("big.c81:1: ", 0), 0u) << a.status();
    EXPECT_NE(a.status().message().find(fragment), std::string::npos) << a.status();
  };
  // The file.
  expect_error("X 2 2000000000 1 2 1 2\n0 1\n", "CL table size 2 x 2000000000");
  // 99 Mach numbers present, then 2^31 - 1 angle rows asked for: 1.7 TB.
  std::string machs;
  for (int k = 0; k < 99; ++k) machs += absl::StrCat(k * 0.01, " ");
  expect_error("X 99 2147483647 1 2 1 2\n" + machs + "\n", "exceeds the maximum");
  expect_error("X 99 10000 1 2 1 2\n" + machs + "\n", "the file holds only");
  expect_error("X 1 2 1 2 1 200000\n0 -180 0 180 0 0 -180 0 180 0 0\n", "CM angle count 200000");
  // Fixed format: 2-digit counts, still more rows than lines.
  expect_error(Header("X", {99, 99, 99, 99, 99, 99}) + "        0.000\n", "the file holds only");
}

// Fuzz-style: many truncated and mutated variants of the shipped table and
// crafted headers. Each must come back as a Status or an airfoil (whose
// lookups then run), never throw or abort. Deterministic (fixed LCG seed).
TEST(C81Airfoil, MutatedAndTruncatedFilesNeverAbort) {
  std::ifstream in(std::string(ROTORTRIM_SOURCE_DIR) + "/cases/airfoils/naca0012.c81",
                   std::ios::binary);
  ASSERT_TRUE(in);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(good.size(), 1000u);
  const std::size_t header_end = good.find('\n');
  const std::string body = good.substr(header_end);

  std::vector<std::string> variants;
  // Truncations: every byte of the first lines, then every 37th byte.
  for (std::size_t n = 0; n < good.size(); n += n < 400 ? 1 : 37) {
    variants.push_back(good.substr(0, n));
  }
  // Crafted headers, fixed (columns 31-42) and free format, on the real body.
  const std::vector<std::string> counts = {
      "2000000000", "2147483647",           "2147483648", "-1", "0",   "-2147483648", "1e9", "abc",
      "0x10",       "99999999999999999999", "",           "+5", "1.5", "2",           "11",  "99"};
  for (const std::string& c : counts) {
    for (int slot = 0; slot < 6; ++slot) {
      std::string free = "NACA";
      for (int k = 0; k < 6; ++k) free += " " + (k == slot ? c : std::string(k % 2 ? "59" : "11"));
      variants.push_back(free + body);
      variants.push_back(free + "\n0 1\n");
      std::string fixed = good.substr(0, header_end);
      if (c.size() <= 2) {
        fixed.replace(30 + 2 * slot, 2, std::string(2 - c.size(), ' ') + c);
        variants.push_back(fixed + body);
      }
    }
  }
  variants.push_back("X 2 2000000000 1 2 1 2");
  variants.push_back("X 2 2000000000 1 2 1 2\n");
  variants.push_back("\n\n\n");
  variants.push_back(std::string(1, '\0'));
  variants.push_back(std::string(200, '9'));
  // Byte mutations of the whole file.
  const std::string alphabet =
      std::string("0123456789 -+.eEx\n\t\r\xff", 23) + std::string(1, '\0');
  std::uint64_t state = 0x2545F4914F6CDD1DULL;
  const auto next = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::size_t>(state >> 33);
  };
  for (int trial = 0; trial < 1500; ++trial) {
    std::string m = good;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = (trial % 3 == 0 ? next() % (header_end + 1) : next()) % m.size();
      switch (next() % 4) {
        case 0:
          m[at] = alphabet[next() % alphabet.size()];
          break;
        case 1:
          m.erase(at, 1 + next() % 16);
          break;
        case 2:
          m.insert(at, m.substr(next() % m.size(), 1 + next() % 80));
          break;
        default:
          m = m.substr(0, at);
          break;
      }
      if (m.empty()) break;
    }
    variants.push_back(m);
  }

  int ok = 0, errors = 0;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    try {
      const absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(variants[v], "fuzz.c81");
      if (a.ok()) {
        ++ok;
        for (double alpha : {-3.0, -0.1, 0.0, 0.2, 3.1}) {
          for (double mach : {-1.0, 0.0, 0.45, 0.9, 5.0}) (void)a->At(alpha, mach);
        }
      } else {
        ++errors;
        EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument) << "variant " << v;
        EXPECT_EQ(a.status().message().rfind("fuzz.c81:", 0), 0u)
            << "variant " << v << ": " << a.status();
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "variant " << v << " threw " << e.what();
    }
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(errors, 1000);
}

// Seven-column fields may run together: "-1.1610-1.1610" is two numbers.
TEST(C81Airfoil, FieldsRunTogetherAreSplitByColumns) {
  const std::string text = Header("RUN", {2, 3, 1, 3, 1, 3}) +
                           "        0.000  0.500\n"
                           "-180.00-1.1610-1.1610\n"
                           "   0.00 0.0000 0.0000\n"
                           " 180.00-1.1610-1.1610\n"
                           "        0.000\n-180.00 0.0200\n   0.00 0.0100\n 180.00 0.0200\n"
                           "        0.000\n-180.00 0.0000\n   0.00 0.0000\n 180.00 0.0000\n";
  absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(text, "run.c81");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->lift().values[0], -1.161);
  EXPECT_EQ(a->lift().values[1], -1.161);
  EXPECT_NEAR(a->At(Deg(-90), 0.25).cl, -0.5805, 1e-12);
}

// Free format: whitespace-separated numbers in the same order.
TEST(C81Airfoil, ReadsFreeFormat) {
  const std::string text =
      "NACA 0012 free 2 3 1 3 1 3\n"
      "0.0 0.5\n"
      "-180 0 0   0 0.0 0.2\n180 0 0\n"
      "0\n-180 0.02 0 0.01 180\n 0.02\n"
      "0 -180 0 0 0 180 0\n";
  absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(text, "free.c81");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->name(), "NACA 0012 free");
  EXPECT_EQ(a->lift().machs.size(), 2u);
  EXPECT_NEAR(a->At(0.0, 0.25).cl, 0.1, 1e-12);
  EXPECT_NEAR(a->At(0.0, 0.7).cd, 0.01, 1e-12);
  EXPECT_TRUE(a->At(0.0, 0.7).mach_clamped);
  absl::StatusOr<C81Airfoil> bad = C81Airfoil::Parse(
      "X 2 3 1 3 1 3\n0.5 0.2\n-180 0 0\n0 0 0\n180 0 0\n0 -180 0 0 0 180 0\n0 -180 0 0 0 180 0\n",
      "f.c81");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(
      bad.status().message(),
      "f.c81:2: CL table: Mach numbers must be strictly increasing (value 2 is 0.2 after 0.5)");
  bad = C81Airfoil::Parse(
      "X 1 3 1 3 1 3\n0\n-180 0\n0 zz\n180 0\n0 -180 0 0 0 180 0\n0 -180 0 0 0 180 0\n", "g.c81");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "g.c81:4: CL table: angle row 2 value 1 is not a number: 'zz'");
  bad = C81Airfoil::Parse("X 1 3 1 3 1 3\n0\n-180 0\n0 0\n", "h.c81");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(),
            "h.c81:1: CL angle count 3 (with CL Mach count 1) needs 7 numbers after the header, "
            "the file holds only 5 (it ends at line 4): the header counts must match the tables "
            "present");
}

// The fast lookups (uniform resampling for the builtin table, bucket index
// for an irregular grid, per-table indexes for unshared grids) give the
// bilinear interpolation of C81Table::At to round-off, Mach clamping included.
TEST(C81Airfoil, FastLookupMatchesTableInterpolation) {
  const absl::StatusOr<C81Airfoil> builtin =
      C81Airfoil::Parse(BuiltinAirfoilText("naca0012"), "builtin");
  ASSERT_TRUE(builtin.ok()) << builtin.status();
  // Irregular angles (7.3 deg) and Mach numbers, shared grids.
  const std::string irregular =
      "IRREGULAR 3 6 3 6 3 6\n0 0.35 0.8\n"
      "-180 0 0 0\n-10 -1 -0.9 -0.7\n0 0 0 0\n7.3 0.8 0.75 0.6\n10 1.1 1.0 0.8\n180 0 0 0\n"
      "0 0.35 0.8\n"
      "-180 0.02 0.02 0.03\n-10 0.011 0.012 0.02\n0 0.008 0.009 0.015\n7.3 0.01 0.011 0.02\n"
      "10 0.013 0.014 0.03\n180 0.02 0.02 0.03\n"
      "0 0.35 0.8\n"
      "-180 0 0 0\n-10 0.01 0.01 0.01\n0 0 0 0\n7.3 -0.01 -0.01 -0.02\n10 -0.02 -0.02 -0.03\n"
      "180 0 0 0\n";
  const absl::StatusOr<C81Airfoil> irr = C81Airfoil::Parse(irregular, "irregular");
  ASSERT_TRUE(irr.ok()) << irr.status();
  // Unshared grids: the drag table has other Mach numbers.
  std::string unshared = irregular;
  unshared.replace(unshared.find("0 0.35 0.8", 60), 10, "0 0.40 0.8");
  const absl::StatusOr<C81Airfoil> uns = C81Airfoil::Parse(unshared, "unshared");
  ASSERT_TRUE(uns.ok()) << uns.status();
  for (const C81Airfoil* a : {&*builtin, &*irr, &*uns}) {
    double max_err = 0, max_slope_err = 0;
    for (int i = 0; i <= 20000; ++i) {
      const double alpha = -kPi + 2 * kPi * i / 20000.0 + 1e-7;
      const double mach = -0.05 + 1.05 * ((i * 7919) % 20001) / 20000.0;
      const Airfoil::Coeffs c = a->At(alpha, mach);
      const double deg = WrapAngle(alpha) * 180 / kPi;
      const C81Table::Sample l = a->lift().At(deg, mach), d = a->drag().At(deg, mach);
      const C81Table::Sample m = a->moment().At(deg, mach);
      max_err = std::max(
          {max_err, std::abs(c.cl - l.value), std::abs(c.cd - d.value), std::abs(c.cm - m.value)});
      max_slope_err = std::max({max_slope_err, std::abs(c.dcl_dalpha - l.slope_per_deg * 180 / kPi),
                                std::abs(c.dcd_dalpha - d.slope_per_deg * 180 / kPi)});
      EXPECT_EQ(c.mach_clamped, l.mach_clamped || d.mach_clamped || m.mach_clamped);
    }
    EXPECT_LT(max_err, 1e-13) << a->name();
    EXPECT_LT(max_slope_err, 1e-10) << a->name();
  }
}

TEST(C81Airfoil, MissingFileIsNotFound) {
  absl::StatusOr<C81Airfoil> a = C81Airfoil::ReadFile("/nonexistent/dir/x.c81");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kNotFound);
}

TEST(MakeAirfoil, BuildsEachKind) {
  AirfoilSpec lin;
  lin.kind = AirfoilSpec::Kind::kLinear;
  lin.lift_slope_per_rad = 6.0;
  lin.cd0 = 0.01;
  absl::StatusOr<std::shared_ptr<const Airfoil>> a = MakeAirfoil(lin, "rotors[0].airfoil");
  ASSERT_TRUE(a.ok());
  EXPECT_NEAR((*a)->At(0.1, 0).cl, 0.6, 1e-12);

  AirfoilSpec builtin;
  builtin.kind = AirfoilSpec::Kind::kBuiltin;
  builtin.name = "naca0012";
  a = MakeAirfoil(builtin, "rotors[0].airfoil");
  ASSERT_TRUE(a.ok());
  EXPECT_NEAR((*a)->At(0.1, 0).cl, 0.106 * 0.1 * 180 / kPi, 1e-3);

  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "rotortrim_airfoil_test.c81";
  {
    std::ofstream out(path);
    out << SmallC81({0.0, 0.5});
  }
  AirfoilSpec c81;
  c81.kind = AirfoilSpec::Kind::kC81File;
  c81.name = path.string();
  a = MakeAirfoil(c81, "rotors[1].airfoil");
  std::filesystem::remove(path);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_NEAR((*a)->At(Deg(10.0), 0.0).cl, LiftOf(10.0, 0.0), 1e-4);
}

TEST(MakeAirfoil, ErrorsNameTheField) {
  AirfoilSpec builtin;
  builtin.kind = AirfoilSpec::Kind::kBuiltin;
  builtin.name = "x";
  absl::StatusOr<std::shared_ptr<const Airfoil>> a = MakeAirfoil(builtin, "rotors[2].airfoil");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(a.status().message(),
            "rotors[2].airfoil: unknown builtin airfoil 'x' (known: naca0012)");

  AirfoilSpec lin;
  lin.lift_slope_per_rad = -1.0;
  a = MakeAirfoil(lin, "rotors[0].airfoil");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message(),
            "rotors[0].airfoil.lift_slope_per_rad must be finite and > 0 (got -1)");
  lin.lift_slope_per_rad = 5.7;
  lin.cd0 = -0.01;
  a = MakeAirfoil(lin, "rotors[0].airfoil");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message(), "rotors[0].airfoil.cd0 must be finite and >= 0 (got -0.01)");

  AirfoilSpec c81;
  c81.kind = AirfoilSpec::Kind::kC81File;
  a = MakeAirfoil(c81, "rotors[0].airfoil");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("rotors[0].airfoil.name"), std::string::npos);
  c81.name = "/nonexistent/x.c81";
  a = MakeAirfoil(c81, "rotors[0].airfoil");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(a.status().message(),
            "rotors[0].airfoil.name: cannot open C81 file '/nonexistent/x.c81'");
}

}  // namespace
}  // namespace rotortrim::aero
