#include "proto/convert/case_fields.h"

#include <algorithm>
#include <string>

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

}  // namespace rotortrim::convert
