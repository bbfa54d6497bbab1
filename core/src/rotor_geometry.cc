#include "core/rotor_geometry.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace rotortrim::core {
namespace {

using Member = GeometryPath::Member;
using Field = GeometryPath::Field;

GeometryError Error(GeometryRule rule, Member member, int row, Field field, std::string message) {
  return GeometryError{rule, GeometryPath{member, row, field}, std::move(message)};
}

bool Positive(double v) { return std::isfinite(v) && v > 0; }

std::optional<GeometryError> CheckTable(const GivenRadialTable& t, Member member, bool positive) {
  if (t.r_over_r.empty() && t.value.empty()) {
    return Error(GeometryRule::kTableEmpty, member, -1, Field::kNone, "the table is empty");
  }
  if (t.r_over_r.size() != t.value.size()) {
    return Error(GeometryRule::kTableLengths, member, -1, Field::kNone,
                 absl::StrCat(t.r_over_r.size(), " r/R but ", t.value.size(), " values"));
  }
  for (int i = 0; i < static_cast<int>(t.r_over_r.size()); ++i) {
    const double r = t.r_over_r[i], v = t.value[i];
    if (!std::isfinite(r) || r < 0 || r > 1) {
      return Error(GeometryRule::kTableRadius, member, i, Field::kRadius,
                   absl::StrCat("r/R must be in [0, 1], got ", r));
    }
    if (i > 0 && r <= t.r_over_r[i - 1]) {
      return Error(
          GeometryRule::kTableIncreasing, member, i, Field::kRadius,
          absl::StrCat("r/R must be strictly increasing, got ", r, " after ", t.r_over_r[i - 1]));
    }
    if (positive && !Positive(v)) {
      return Error(GeometryRule::kTableChord, member, i, Field::kValue,
                   absl::StrCat("must be > 0, got ", v));
    }
    if (!positive && !std::isfinite(v)) {
      return Error(GeometryRule::kTableTwist, member, i, Field::kValue,
                   absl::StrCat("must be finite, got ", v));
    }
  }
  return std::nullopt;
}

std::optional<GeometryError> CheckAirfoil(const GivenAirfoil& a, Member member, int row) {
  switch (a.kind) {
    case GivenAirfoil::Kind::kBuiltin: {
      if (a.name.empty()) break;
      std::string known;
      for (std::string_view name : kBuiltinAirfoils) {
        if (a.name == name) return std::nullopt;
        absl::StrAppend(&known, known.empty() ? "" : ", ",
                        absl::string_view(name.data(), name.size()));
      }
      return Error(GeometryRule::kAirfoilBuiltin, member, row, Field::kNone,
                   absl::StrCat("unknown builtin airfoil '", a.name, "' (known: ", known,
                                "; or a C81 file: a path with a '/' or a .c81 extension)"));
    }
    case GivenAirfoil::Kind::kC81:
      if (!a.name.empty()) return std::nullopt;
      break;
    case GivenAirfoil::Kind::kLinear:
      if (!Positive(a.lift_slope_per_rad)) {
        return Error(GeometryRule::kLiftSlope, member, row, Field::kLiftSlope,
                     absl::StrCat("must be > 0, got ", a.lift_slope_per_rad));
      }
      if (!std::isfinite(a.cd0) || a.cd0 < 0) {
        return Error(GeometryRule::kCd0, member, row, Field::kCd0,
                     absl::StrCat("must be >= 0, got ", a.cd0));
      }
      return std::nullopt;
    case GivenAirfoil::Kind::kNone:
      break;
  }
  return Error(GeometryRule::kAirfoilMissing, member, row, Field::kNone,
               "missing: give a builtin airfoil's name, a C81 file or {lift_slope, cd0}");
}

}  // namespace

std::optional<GeometryError> ValidateRotorGeometry(const GivenRotorGeometry& g) {
  if (g.chord_table_m) {
    if (auto e = CheckTable(*g.chord_table_m, Member::kChord, true)) return e;
  } else if (!g.chord_m) {
    return Error(GeometryRule::kChordMissing, Member::kChord, -1, Field::kNone,
                 "missing: give a chord (m) or a table [[r/R, chord], ...]");
  } else if (!Positive(*g.chord_m)) {
    return Error(GeometryRule::kChordValue, Member::kChord, -1, Field::kNone,
                 absl::StrCat("must be > 0, got ", *g.chord_m));
  }
  if (g.twist_table_deg) {
    if (auto e = CheckTable(*g.twist_table_deg, Member::kTwist, false)) return e;
  } else if (g.twist_deg && !std::isfinite(*g.twist_deg)) {
    return Error(GeometryRule::kTwistValue, Member::kTwist, -1, Field::kNone,
                 absl::StrCat("must be finite, got ", *g.twist_deg));
  }
  if (g.stations.empty()) {
    if (auto e = CheckAirfoil(g.airfoil, Member::kAirfoil, -1)) return e;
  }
  for (int k = 0; k < static_cast<int>(g.stations.size()); ++k) {
    const double r = g.stations[k].r_over_r;
    if (!std::isfinite(r) || r < 0 || r > 1) {
      return Error(GeometryRule::kStationRadius, Member::kStations, k, Field::kRadius,
                   absl::StrCat("r/R must be in [0, 1], got ", r));
    }
    if (k > 0 && r <= g.stations[k - 1].r_over_r) {
      return Error(GeometryRule::kStationIncreasing, Member::kStations, k, Field::kRadius,
                   absl::StrCat("r/R must be strictly increasing, got ", r, " after ",
                                g.stations[k - 1].r_over_r));
    }
    if (auto e = CheckAirfoil(g.stations[k].airfoil, Member::kStations, k)) return e;
  }
  if (!g.hub_m.empty() && g.hub_m.size() != 3) {
    return Error(GeometryRule::kHubCount, Member::kHub, -1, Field::kNone,
                 absl::StrCat("needs 3 values (x, y, z), got ", g.hub_m.size()));
  }
  for (int i = 0; i < static_cast<int>(g.hub_m.size()); ++i) {
    if (!std::isfinite(g.hub_m[i])) {
      return Error(GeometryRule::kHubValue, Member::kHub, i, Field::kNone,
                   absl::StrCat("must be finite, got ", g.hub_m[i]));
    }
  }
  return std::nullopt;
}

}  // namespace rotortrim::core
