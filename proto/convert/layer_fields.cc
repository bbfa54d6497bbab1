#include "proto/convert/layer_fields.h"

#include <algorithm>
#include <cctype>
#include <optional>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/check.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"

namespace rotortrim::convert {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// The message holding the last field of `s.field`, and that field. Null
// message: a parent message along the path is absent (read only).
struct Leaf {
  const Message* message = nullptr;
  const FieldDescriptor* field = nullptr;
};

// "unsteady.dpsi_deg" -> {"unsteady", "dpsi_deg"}.
std::vector<std::string_view> Split(std::string_view path) {
  std::vector<std::string_view> parts;
  for (size_t start = 0;;) {
    const size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string_view::npos ? dot : dot - start));
    if (dot == std::string_view::npos) return parts;
    start = dot + 1;
  }
}

const FieldDescriptor* FieldOf(const Message& m, std::string_view name) {
  const FieldDescriptor* f = m.GetDescriptor()->FindFieldByName(std::string(name));
  // The catalogue's paths are checked against the descriptors by a test; a
  // wrong path is a programming error, not an input.
  ROTORTRIM_CHECK(f != nullptr);
  return f;
}

Leaf Find(const v1::Layer& layer, const core::LayerSetting& s) {
  const std::vector<std::string_view> parts = Split(s.field);
  const Message* m = &layer;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const FieldDescriptor* f = FieldOf(*m, parts[i]);
    if (!m->GetReflection()->HasField(*m, f)) return {nullptr, nullptr};
    m = &m->GetReflection()->GetMessage(*m, f);
  }
  return {m, FieldOf(*m, parts.back())};
}

std::pair<Message*, const FieldDescriptor*> FindMutable(v1::Layer* layer,
                                                        const core::LayerSetting& s) {
  const std::vector<std::string_view> parts = Split(s.field);
  Message* m = layer;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    m = m->GetReflection()->MutableMessage(m, FieldOf(*m, parts[i]));
  }
  return {m, FieldOf(*m, parts.back())};
}

}  // namespace

core::GivenSettings GivenLayerSettings(const v1::Layer& layer) {
  core::GivenSettings out;
  for (const core::LayerSetting* s : core::kLayerSettings) {
    const Leaf leaf = Find(layer, *s);
    if (leaf.message == nullptr) continue;
    const Message& m = *leaf.message;
    const auto* r = m.GetReflection();
    const FieldDescriptor* f = leaf.field;
    core::SettingValue v;
    bool given = false;
    if (f->is_repeated()) {
      given = r->FieldSize(m, f) > 0;
    } else {
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          v.number = r->GetDouble(m, f);
          given = v.number != 0;
          break;
        case FieldDescriptor::CPPTYPE_INT32:
          v.number = r->GetInt32(m, f);
          given = v.number != 0;
          break;
        case FieldDescriptor::CPPTYPE_BOOL:
          v.boolean = r->GetBool(m, f);
          given = v.boolean;
          if (s->wire_negated) v.boolean = !v.boolean;
          break;
        case FieldDescriptor::CPPTYPE_STRING:
          v.text = r->GetString(m, f);
          given = !v.text.empty();
          break;
        case FieldDescriptor::CPPTYPE_ENUM: {
          const int number = r->GetEnumValue(m, f);
          given = number != 0;
          v.text = std::to_string(number);  // an unknown value: no choice matches
          const auto* value = f->enum_type()->FindValueByNumber(number);
          for (std::string_view c : s->choices) {
            if (value != nullptr && EnumNameIsChoice(value->name(), c)) v.text = std::string(c);
          }
          break;
        }
        case FieldDescriptor::CPPTYPE_MESSAGE:
          given = r->HasField(m, f);
          break;
        default:
          ROTORTRIM_CHECK(false && "a catalogued field of an unexpected type");
      }
    }
    if (given)
      out.push_back({s, s->kind == core::SettingKind::kSpecial ? core::SettingValue{} : v});
  }
  return out;
}

void SetLayerSetting(v1::Layer* layer, const core::LayerSetting& s,
                     const core::SettingValue& value) {
  ROTORTRIM_CHECK(s.kind != core::SettingKind::kSpecial);
  auto [m, f] = FindMutable(layer, s);
  const auto* r = m->GetReflection();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      r->SetDouble(m, f, value.number);
      break;
    case FieldDescriptor::CPPTYPE_INT32:
      r->SetInt32(m, f, static_cast<int32_t>(value.number));
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      r->SetBool(m, f, s.wire_negated ? !value.boolean : value.boolean);
      break;
    case FieldDescriptor::CPPTYPE_STRING:
      r->SetString(m, f, value.text);
      break;
    case FieldDescriptor::CPPTYPE_ENUM: {
      const auto* type = f->enum_type();
      for (int i = 0; i < type->value_count(); ++i) {
        if (EnumNameIsChoice(type->value(i)->name(), value.text)) {
          r->SetEnumValue(m, f, type->value(i)->number());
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

void ClearLayerSetting(v1::Layer* layer, const core::LayerSetting& s) {
  if (Find(*layer, s).message == nullptr) return;
  auto [m, f] = FindMutable(layer, s);
  m->GetReflection()->ClearField(m, f);
}

absl::StatusOr<v1::Layer> LayerFromTexts(const std::map<std::string, std::string>& texts) {
  auto bad = [](const std::string& key, const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat(key, ": ", what));
  };
  const auto model_text = texts.find("model");
  if (model_text == texts.end()) return bad("model", "missing required key");
  const std::optional<core::Model> model = core::ModelFromName(model_text->second);
  if (!model) return bad("model", core::UnknownModelMessage(model_text->second));
  v1::Layer layer;
  layer.set_model(model_text->second);
  core::GivenSettings given;
  for (const auto& [key, text] : texts) {
    const core::LayerSetting* s = core::FindLayerSetting(key);
    if (s == &core::kModelSetting) continue;
    if (s == nullptr) return bad(key, "unknown key");
    if (!s->Takes(*model)) return bad(key, core::NotForModelMessage(*s, *model));
    core::SettingValue v;
    if (std::optional<std::string> e = core::SettingFromText(*s, text, &v)) return bad(key, *e);
    given.push_back({s, std::move(v)});
  }
  if (std::optional<core::SettingError> e = core::ValidateLayerSettings(*model, 1, given)) {
    return bad(std::string(e->setting->key), e->message);
  }
  for (const core::GivenSetting& g : given) SetLayerSetting(&layer, *g.setting, g.value);
  WriteModelDefaults(&layer);
  return layer;
}

bool EnumNameIsChoice(std::string_view name, std::string_view c) {
  if (name.size() <= c.size() || name[name.size() - c.size() - 1] != '_') return false;
  const std::string_view tail = name.substr(name.size() - c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    const char want = c[i] == '-' ? '_' : static_cast<char>(std::toupper(c[i]));
    if (tail[i] != want) return false;
  }
  return true;
}

void WriteModelDefaults(v1::Layer* layer) {
  const std::optional<core::Model> model = core::ModelFromName(layer->model());
  if (!model) return;
  const core::GivenSettings given = GivenLayerSettings(*layer);
  for (const core::LayerSetting* s : core::kLayerSettings) {
    if (s->role != core::SettingRole::kModel || !s->Takes(*model) ||
        s->kind == core::SettingKind::kSpecial) {
      continue;
    }
    if (std::any_of(given.begin(), given.end(),
                    [&](const core::GivenSetting& g) { return g.setting == s; })) {
      continue;
    }
    core::SettingValue v;
    v.number = s->Default(*model);
    v.boolean = v.number != 0;
    v.text = std::string(s->DefaultChoice());
    SetLayerSetting(layer, *s, v);
  }
}

}  // namespace rotortrim::convert
