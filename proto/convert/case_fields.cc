#include "proto/convert/case_fields.h"

#include <algorithm>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/check.h"
#include "google/protobuf/descriptor.h"
#include "proto/convert/layer_fields.h"

namespace rotortrim::convert {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

const FieldDescriptor* FieldOf(const Message& m, const core::CaseSetting& s) {
  const FieldDescriptor* f = m.GetDescriptor()->FindFieldByName(std::string(s.field));
  // The catalogue's fields are checked against the descriptors by a test; a
  // wrong name is a programming error, not an input.
  ROTORTRIM_CHECK(f != nullptr);
  return f;
}

core::GivenCaseSettings Given(const Message& m, core::CaseLevel level) {
  core::GivenCaseSettings out;
  const auto* r = m.GetReflection();
  for (const core::CaseSetting* s : core::CaseSettings(level)) {
    const bool name = s == &core::kRotorName;
    if (s->kind == core::SettingKind::kSpecial && !name) continue;
    const FieldDescriptor* f = FieldOf(m, *s);
    core::SettingValue v;
    bool zero = false;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        v.number = r->GetDouble(m, f);
        zero = v.number == 0;
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        v.number = r->GetInt32(m, f);
        zero = v.number == 0;
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        v.boolean = r->GetBool(m, f);
        zero = !v.boolean;
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        v.text = r->GetString(m, f);
        zero = v.text.empty();
        break;
      case FieldDescriptor::CPPTYPE_ENUM: {
        const int number = r->GetEnumValue(m, f);
        zero = number == 0;
        v.text = std::to_string(number);  // an unknown value: no choice matches
        const auto* value = f->enum_type()->FindValueByNumber(number);
        for (std::string_view c : s->choices) {
          if (value != nullptr && EnumNameIsChoice(value->name(), c)) v.text = std::string(c);
        }
        break;
      }
      default:
        ROTORTRIM_CHECK(false && "a catalogued field of an unexpected type");
    }
    bool given = false;
    if (f->containing_oneof() != nullptr) {
      given = r->HasField(m, f);
    } else {
      const bool zero_is_default =
          s->kind == core::SettingKind::kChoice || (!s->required && s->default_value == 0);
      given = !zero || !zero_is_default;
    }
    if (given) out.push_back({s, std::move(v)});
  }
  return out;
}

}  // namespace

core::GivenCaseSettings GivenFlightSettings(const v1::Flight& flight) {
  return Given(flight, core::CaseLevel::kFlight);
}

core::GivenCaseSettings GivenRotorSettings(const v1::Rotor& rotor) {
  return Given(rotor, core::CaseLevel::kRotor);
}

void SetCaseSetting(Message* message, const core::CaseSetting& s, const core::SettingValue& value) {
  ROTORTRIM_CHECK(s.kind != core::SettingKind::kSpecial);
  const FieldDescriptor* f = FieldOf(*message, s);
  const auto* r = message->GetReflection();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      r->SetDouble(message, f, value.number);
      break;
    case FieldDescriptor::CPPTYPE_INT32:
      r->SetInt32(message, f, static_cast<int32_t>(value.number));
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      r->SetBool(message, f, value.boolean);
      break;
    case FieldDescriptor::CPPTYPE_ENUM: {
      const auto* type = f->enum_type();
      for (int i = 0; i < type->value_count(); ++i) {
        if (EnumNameIsChoice(type->value(i)->name(), value.text)) {
          r->SetEnumValue(message, f, type->value(i)->number());
          return;
        }
      }
      ROTORTRIM_CHECK(false && "a choice without an enum value");
      break;
    }
    default:
      ROTORTRIM_CHECK(false && "a catalogued field of an unexpected type");
  }
}

void WriteCaseSettings(Message* message, core::CaseLevel level,
                       const core::GivenCaseSettings& given) {
  for (const core::CaseSetting* s : core::CaseSettings(level)) {
    const auto g = std::find_if(given.begin(), given.end(),
                                [&](const core::GivenCaseSetting& x) { return x.setting == s; });
    if (g != given.end()) {
      if (s->kind != core::SettingKind::kSpecial) SetCaseSetting(message, *s, g->value);
      continue;
    }
    if (!s->HasDefault()) continue;
    core::SettingValue v;
    v.number = s->default_value;
    v.boolean = v.number != 0;
    v.text = std::string(s->DefaultChoice());
    SetCaseSetting(message, *s, v);
  }
}

namespace {

core::GivenRadialTable TableOf(const v1::RadialTable& t) {
  return core::GivenRadialTable{{t.r_over_r().begin(), t.r_over_r().end()},
                                {t.value().begin(), t.value().end()}};
}

core::GivenAirfoil AirfoilOf(const v1::Airfoil& a) {
  core::GivenAirfoil out;
  switch (a.kind_case()) {
    case v1::Airfoil::kBuiltin:
      out.kind = core::GivenAirfoil::Kind::kBuiltin;
      out.name = a.builtin();
      break;
    case v1::Airfoil::kC81Path:
      out.kind = core::GivenAirfoil::Kind::kC81;
      out.name = a.c81_path();
      break;
    case v1::Airfoil::kLinear:
      out.kind = core::GivenAirfoil::Kind::kLinear;
      out.lift_slope_per_rad = a.linear().lift_slope_per_rad();
      out.cd0 = a.linear().cd0();
      break;
    default:
      break;
  }
  return out;
}

std::string AirfoilField(const core::GeometryPath& p) {
  using F = core::GeometryPath::Field;
  if (p.field == F::kLiftSlope) return ".linear.lift_slope_per_rad";
  if (p.field == F::kCd0) return ".linear.cd0";
  return "";
}

}  // namespace

core::GivenRotorGeometry GivenRotorGeometryOf(const v1::Rotor& rotor) {
  core::GivenRotorGeometry g;
  if (rotor.chord_case() == v1::Rotor::kChordM) g.chord_m = rotor.chord_m();
  if (rotor.chord_case() == v1::Rotor::kChordTableM)
    g.chord_table_m = TableOf(rotor.chord_table_m());
  if (rotor.twist_case() == v1::Rotor::kTwistDeg) g.twist_deg = rotor.twist_deg();
  if (rotor.twist_case() == v1::Rotor::kTwistTableDeg) {
    g.twist_table_deg = TableOf(rotor.twist_table_deg());
  }
  g.airfoil = AirfoilOf(rotor.airfoil());
  for (const v1::AirfoilStation& st : rotor.airfoil_stations()) {
    g.stations.push_back(core::GivenAirfoilStation{st.r_over_r(), AirfoilOf(st.airfoil())});
  }
  g.hub_m.assign(rotor.hub_m().begin(), rotor.hub_m().end());
  return g;
}

std::string GeometryWireField(const v1::Rotor& rotor, const core::GeometryPath& p) {
  using M = core::GeometryPath::Member;
  using F = core::GeometryPath::Field;
  auto table = [&](const char* name) {
    std::string f = name;
    if (p.row >= 0) {
      absl::StrAppend(&f, p.field == F::kRadius ? ".r_over_r[" : ".value[", p.row, "]");
    }
    return f;
  };
  switch (p.member) {
    case M::kChord:
      if (rotor.chord_case() == v1::Rotor::kChordTableM) return table("chord_table_m");
      return rotor.chord_case() == v1::Rotor::kChordM ? "chord_m" : "chord";
    case M::kTwist:
      if (rotor.twist_case() == v1::Rotor::kTwistTableDeg) return table("twist_table_deg");
      return "twist_deg";
    case M::kAirfoil:
      return absl::StrCat("airfoil", AirfoilField(p));
    case M::kStations: {
      std::string f = absl::StrCat("airfoil_stations[", p.row, "]");
      if (p.field == F::kRadius) return f + ".r_over_r";
      return absl::StrCat(f, ".airfoil", AirfoilField(p));
    }
    case M::kHub:
      return p.row >= 0 ? absl::StrCat("hub_m[", p.row, "]") : std::string("hub_m");
  }
  return "";
}

}  // namespace rotortrim::convert
