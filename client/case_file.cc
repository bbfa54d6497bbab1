#include "client/case_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/yaml_tree.h"
#include "core/case.h"
#include "core/case_settings.h"
#include "core/layer_settings.h"
#include "core/model_catalogue.h"
#include "core/rotor_geometry.h"
#include "core/scalar_text.h"
#include "core/trim_problem.h"
#include "proto/convert/case_fields.h"
#include "proto/convert/layer_fields.h"

namespace rotortrim::client {
namespace {

// YAML allows no control characters but tab and line breaks: texts are
// checked before the YAML reader sees them, for a message that names the
// byte. The first such byte and its line (1-based).
struct ControlCharacter {
  int line;
  unsigned byte;
};
std::optional<ControlCharacter> FirstControlCharacter(std::string_view text) {
  int line = 1;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u == '\n') ++line;
    if ((u < 0x20 && u != '\t' && u != '\n' && u != '\r') || u == 0x7f) {
      return ControlCharacter{line, u};
    }
  }
  return std::nullopt;
}

namespace fs = std::filesystem;
using rotortrim::v1::TrimRequest;

// Thrown inside the parser only; ParseCaseText turns it into a Status.
struct CaseError {
  std::string message;
};

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : absl::StrCat(path, ".", key);
}

std::string Index(const std::string& path, size_t i) { return absl::StrCat(path, "[", i, "]"); }

// What a node is, for "expected X, got Y" messages.
std::string Describe(const yaml::Node& n) {
  switch (n.Type()) {
    case yaml::NodeType::kScalar:
      return absl::StrCat("'", n.Scalar(), "'");
    case yaml::NodeType::kSequence:
      return "a list";
    case yaml::NodeType::kMap:
      return "a map";
    case yaml::NodeType::kNull:
      return "nothing";
    case yaml::NodeType::kUndefined:
      break;
  }
  return "an undefined value";
}

constexpr const char* kYamlIntTag = "tag:yaml.org,2002:int";
constexpr const char* kYamlFloatTag = "tag:yaml.org,2002:float";

// "!!str" for "tag:yaml.org,2002:str"; other tags as written.
std::string ShortTag(const std::string& tag) {
  constexpr const char* kPrefix = "tag:yaml.org,2002:";
  return tag.rfind(kPrefix, 0) == 0 ? absl::StrCat("!!", tag.substr(std::strlen(kPrefix))) : tag;
}

using core::DecodeBool;
using core::DecodeInteger;
using core::DecodeNumber;
using core::IsDecimal;
using core::IsInfOrNan;

// The one YAML value of `text` (a --set or layer-key value) into `*value`;
// else what is wrong with it.
std::optional<std::string> LoadValue(std::string_view text, yaml::Node* value) {
  yaml::Documents read = yaml::LoadAll(text);
  if (read.error) return read.error->message;
  if (read.documents.size() > 1) return std::string("more than one YAML document");
  *value = read.documents.empty() ? yaml::Node::MakeNull() : read.documents[0];
  return std::nullopt;
}

struct Entry {
  yaml::Node key;
  yaml::Node value;
};

class Parser;

// A YAML map checked against its allowed keys.
class MapView {
 public:
  MapView(Parser* parser, yaml::Node node, std::string path,
          std::vector<std::pair<std::string, Entry>> entries)
      : parser_(parser),
        node_(std::move(node)),
        path_(std::move(path)),
        entries_(std::move(entries)) {}

  std::optional<Entry> Get(const std::string& key) const {
    for (const auto& [k, e] : entries_) {
      if (k == key) return e;
    }
    return std::nullopt;
  }
  bool Has(const std::string& key) const { return Get(key).has_value(); }
  Entry Require(const std::string& key) const;
  const yaml::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  std::string PathOf(const std::string& key) const { return Join(path_, key); }
  const std::vector<std::pair<std::string, Entry>>& entries() const { return entries_; }

 private:
  Parser* parser_;
  yaml::Node node_;
  std::string path_;
  std::vector<std::pair<std::string, Entry>> entries_;
};

class Parser {
 public:
  Parser(std::string display_name, fs::path base_dir)
      : file_(std::move(display_name)), base_dir_(std::move(base_dir)) {}

  TrimRequest Parse(const std::string& text, const std::vector<CaseOverride>& overrides);

  [[noreturn]] void Fail(const yaml::Node& at, const std::string& path,
                         const std::string& message) const {
    FailAtLine(Line(at), path, message);
  }
  [[noreturn]] void FailAtLine(int line, const std::string& path,
                               const std::string& message) const {
    const std::string where = path.empty() ? "" : path + ": ";
    for (const auto& [key, origin] : replaced_) {
      if (path == key || path.rfind(key + ".", 0) == 0 || path.rfind(key + "[", 0) == 0) {
        throw CaseError{absl::StrCat(origin, ": ", where, message)};
      }
    }
    throw CaseError{absl::StrCat(file_, ":", line, ": ", where, message)};
  }

  MapView Map(const yaml::Node& node, const std::string& path,
              const std::vector<std::string>& allowed);
  // Any keys (checked by the caller); still rejects duplicates.
  MapView AnyMap(const yaml::Node& node, const std::string& path);

 private:
  // 1-based line of a node. An empty value (`key:`) is marked by the YAML
  // reader at the next token, so it is reported at the line of its key.
  int Line(const yaml::Node& n) const {
    if (n.IsNull()) {
      for (const Entry& e : null_values_) {
        if (e.value.is(n)) return Line(e.key);
      }
    }
    return n.Line() > 0 ? n.Line() : 1;
  }

  // Fails unless `n` is a plain decimal scalar (no tag but !!int, and for
  // a number !!float; no 0x / 0o / 0b forms, no leading zeros).
  void CheckNumberForm(const yaml::Node& n, const std::string& path, bool integer) const;
  double Number(const yaml::Node& n, const std::string& path);
  int Integer(const yaml::Node& n, const std::string& path);
  bool Bool(const yaml::Node& n, const std::string& path);
  std::string String(const yaml::Node& n, const std::string& path);
  std::vector<double> Numbers(const yaml::Node& n, const std::string& path, size_t count);
  // A list of [r/R, value] (its values' rules: core::ValidateRotorGeometry).
  void ParseTable(const yaml::Node& n, const std::string& path, v1::RadialTable* table);
  // Fails with a rule of the rotor's structured values, at the value.
  [[noreturn]] void FailGeometry(const core::GeometryPath& p, const std::string& message,
                                 const MapView& rotor);

  void ParseFlight(const MapView& top);
  void ParseRotor(const yaml::Node& n, const std::string& path, v1::Rotor* rotor);
  void ParseAirfoil(const yaml::Node& n, const std::string& path, v1::Airfoil* airfoil);
  void ParseAirfoilStations(const yaml::Node& n, const std::string& path, v1::Rotor* rotor);
  // The value of `n` typed as `kind` declares (kSpecial: none).
  core::SettingValue Typed(core::SettingKind kind, const yaml::Node& n, const std::string& path);
  // The case settings of map `m` (of `level`) that are given, each typed as
  // its kind declares, and where each was read; a rotor's `flap` map is read
  // into its settings (`flap` its `model`, `flap.KEY` its other keys).
  struct CaseValues {
    core::GivenCaseSettings given;
    std::vector<std::pair<yaml::Node, std::string>> where;  // given[i]: node and key path
  };
  CaseValues ReadCaseSettings(const MapView& m, core::CaseLevel level);
  // Fails with `e`'s rule at the setting's value, or, for a setting not
  // given, at the map holding its key.
  [[noreturn]] void FailCaseSetting(const core::CaseSettingError& e, const CaseValues& values,
                                    const MapView& m);
  // Where each part of the trim problem (core/trim_problem.h) was read, to
  // report its rules at FILE:LINE and the case-file key.
  struct ToleranceWhere {
    std::optional<Entry> force, moment;
    std::string path;  // "tolerance", "layers[1].tolerance"
  };
  struct ControlWhere {
    Entry entry;
    std::string path;  // "controls.main.theta0"
    yaml::Node value;  // its init or value
    std::string value_path;
    std::optional<Entry> drives;
    std::vector<yaml::Node> drive_items;
  };
  struct TargetWhere {
    Entry entry;
    std::string path;
  };
  struct LayerWhere {
    yaml::Node node;
    std::string path;
    bool tolerance_given = false;
    ToleranceWhere tolerance;
    std::vector<Entry> settings;  // where each of the layer's given settings was read
    std::optional<Entry> solver;
    std::vector<yaml::Node> solver_setting_keys;
  };
  struct TrimWhere {
    yaml::Node controls, targets;  // their keys
    std::vector<ControlWhere> control;
    std::vector<TargetWhere> target;
    ToleranceWhere tolerance;
    std::vector<LayerWhere> layer;
  };
  // init / value / frozen of a control entry into `c`, and where the value is.
  void ControlValue(const MapView& cm, core::GivenControl* c, ControlWhere* where);
  // Where the flight's or a rotor's settings were read.
  struct SettingsWhere {
    std::optional<MapView> map;
    CaseValues values;
  };
  struct ReferenceWhere {
    std::optional<Entry> rotor, point;
  };
  void ParseReference(const MapView& top);
  void ParseControls(const MapView& top);
  void ParseTargets(const MapView& top);
  // A {force, moment} map (either may be left out) into `tol`.
  void ParseToleranceMap(const Entry& e, const std::string& path, core::GivenTolerance* tol,
                         ToleranceWhere* where);
  // Every rule of the case (core::ValidateCase), reported at FILE:LINE and
  // the case-file key; then the checked values into `request`.
  void ValidateAndWrite(TrimRequest* request);
  [[noreturn]] void FailCase(const core::CaseError& e);
  // The resolved trim problem's controls, targets and tolerances into `request`.
  void WriteTrim(const core::ResolvedTrimProblem& resolved, TrimRequest* request);
  [[noreturn]] void FailTrim(const core::TrimError& e);
  void ParseLayer(const yaml::Node& n, const std::string& path, v1::Layer* layer);
  void ParseExternal(const MapView& m, v1::ExternalSettings* external, core::GivenExternal* given,
                     LayerWhere* where);
  // Replaces the value at o.key in the document (see CaseOverride).
  void ApplyOverride(yaml::Node root, const CaseOverride& o);

  std::string file_;
  fs::path base_dir_;
  core::GivenCase given_;  // every part as given but the trim problem's
  core::GivenTrimProblem trim_;
  SettingsWhere flight_where_;
  std::vector<SettingsWhere> rotor_where_;
  yaml::Node rotors_node_;  // the value of `rotors`, and of `layers`
  yaml::Node layers_node_;
  ReferenceWhere reference_where_;
  TrimWhere trim_where_;
  std::vector<Entry> null_values_;  // map entries with an empty value
  // Key paths whose value was replaced, and where the replacement came from.
  std::vector<std::pair<std::string, std::string>> replaced_;
};

Entry MapView::Require(const std::string& key) const {
  if (std::optional<Entry> e = Get(key)) return *e;
  parser_->Fail(node_, PathOf(key), "missing required key");
}

MapView Parser::AnyMap(const yaml::Node& node, const std::string& path) {
  if (!node.IsMap()) {
    Fail(node, path.empty() ? std::string("(top level)") : path,
         absl::StrCat("expected a map, got ", Describe(node)));
  }
  std::vector<std::pair<std::string, Entry>> entries;
  // Key -> its index in `entries`: one hash lookup per key, so a map of n
  // keys is checked in O(n) (a scan of the earlier keys was O(n^2)).
  std::unordered_map<std::string, size_t> seen;
  for (const auto& [key, value] : node.entries()) {
    if (!key.IsScalar()) {
      Fail(key, path.empty() ? std::string("(top level)") : path,
           absl::StrCat("expected a name as key, got ", Describe(key)));
    }
    const std::string name = key.Scalar();
    const auto [first, inserted] = seen.emplace(name, entries.size());
    if (!inserted) {
      Fail(key, Join(path, name),
           absl::StrCat("duplicate key (first given on line ",
                        Line(entries[first->second].second.key), ")"));
    }
    if (value.IsNull()) null_values_.push_back(Entry{key, value});
    entries.push_back({name, Entry{key, value}});
  }
  return MapView(this, node, path, std::move(entries));
}

MapView Parser::Map(const yaml::Node& node, const std::string& path,
                    const std::vector<std::string>& allowed) {
  MapView view = AnyMap(node, path);
  for (const auto& [name, e] : view.entries()) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      Fail(e.key, Join(path, name), "unknown key");
    }
  }
  return view;
}

void Parser::CheckNumberForm(const yaml::Node& n, const std::string& path, bool integer) const {
  const char* what = integer ? "an integer" : "a number";
  if (!n.IsScalar()) Fail(n, path, absl::StrCat("expected ", what, ", got ", Describe(n)));
  // A quoted scalar (tag "!") is a string even if it looks like a number.
  if (n.Tag() == "!") Fail(n, path, absl::StrCat("expected ", what, ", got ", Describe(n)));
  const std::string& tag = n.Tag();
  const bool untagged = tag.empty() || tag == "?";
  if (!untagged && tag != kYamlIntTag && (integer || tag != kYamlFloatTag)) {
    Fail(n, path,
         absl::StrCat("expected ", what, ", got ", Describe(n), " with tag ", ShortTag(tag),
                      " (a number may carry no tag other than ",
                      integer ? "!!int" : "!!int or !!float", ")"));
  }
  // Words ("two") and decimals where an integer is expected ("40.5") get
  // the plain "expected an integer / a number" of the callers.
  const std::string& text = n.Scalar();
  const size_t sign = !text.empty() && (text[0] == '+' || text[0] == '-') ? 1 : 0;
  const bool numeric_start =
      sign < text.size() && std::isdigit(static_cast<unsigned char>(text[sign]));
  if (numeric_start && !IsDecimal(text, integer) && !(integer && IsDecimal(text, false))) {
    Fail(n, path,
         absl::StrCat("expected a decimal ", integer ? "integer" : "number", ", got ", Describe(n),
                      " (hexadecimal, octal and binary forms and leading zeros are not accepted)"));
  }
}

double Parser::Number(const yaml::Node& n, const std::string& path) {
  double v = 0;
  if (!IsInfOrNan(n.IsScalar() ? n.Scalar() : std::string())) CheckNumberForm(n, path, false);
  if (!n.IsScalar() || n.Tag() == "!" || !DecodeNumber(n.Scalar(), &v)) {
    Fail(n, path, absl::StrCat("expected a number, got ", Describe(n)));
  }
  if (!std::isfinite(v)) Fail(n, path, absl::StrCat("must be finite, got ", Describe(n)));
  return v;
}

int Parser::Integer(const yaml::Node& n, const std::string& path) {
  int v = 0;
  CheckNumberForm(n, path, true);
  if (!DecodeInteger(n.Scalar(), &v)) {
    Fail(n, path, absl::StrCat("expected an integer, got ", Describe(n)));
  }
  return v;
}

bool Parser::Bool(const yaml::Node& n, const std::string& path) {
  bool v = false;
  if (!n.IsScalar() || n.Tag() == "!" || !DecodeBool(n.Scalar(), &v)) {
    Fail(n, path, absl::StrCat("expected true or false, got ", Describe(n)));
  }
  return v;
}

std::string Parser::String(const yaml::Node& n, const std::string& path) {
  if (!n.IsScalar() || n.Scalar().empty()) {
    Fail(n, path, absl::StrCat("expected a string, got ", Describe(n)));
  }
  if (const size_t bad = FirstInvalidUtf8(n.Scalar()); bad != std::string::npos) {
    Fail(n, path,
         absl::StrCat("'", absl::CHexEscape(n.Scalar()), "' is not valid UTF-8 (byte 0x",
                      absl::Hex(static_cast<unsigned char>(n.Scalar()[bad]), absl::kZeroPad2),
                      " at offset ", bad, "): strings are sent to trimd as UTF-8"));
  }
  return n.Scalar();
}

std::vector<double> Parser::Numbers(const yaml::Node& n, const std::string& path, size_t count) {
  if (!n.IsSequence() || n.size() != count) {
    Fail(n, path,
         absl::StrCat("expected a list of ", count, " numbers, got ",
                      n.IsSequence() ? absl::StrCat("a list of ", n.size()) : Describe(n)));
  }
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) out.push_back(Number(n[i], Index(path, i)));
  return out;
}

void Parser::ParseTable(const yaml::Node& n, const std::string& path, v1::RadialTable* table) {
  if (!n.IsSequence()) {
    Fail(n, path,
         absl::StrCat("expected a number or a table [[r/R, value], ...], got ", Describe(n)));
  }
  for (size_t i = 0; i < n.size(); ++i) {
    const std::vector<double> row = Numbers(n[i], Index(path, i), 2);
    table->add_r_over_r(row[0]);
    table->add_value(row[1]);
  }
}

core::SettingValue Parser::Typed(core::SettingKind kind, const yaml::Node& n,
                                 const std::string& path) {
  core::SettingValue v;
  switch (kind) {
    case core::SettingKind::kNumber:
      v.number = Number(n, path);
      break;
    case core::SettingKind::kInteger:
      v.number = Integer(n, path);
      break;
    case core::SettingKind::kBool:
      v.boolean = Bool(n, path);
      break;
    case core::SettingKind::kChoice:
      v.text = String(n, path);
      break;
    case core::SettingKind::kSpecial:
      break;
  }
  return v;
}

// The keys of `level`'s map (a nested map's once, by its name).
std::vector<std::string> CaseKeys(core::CaseLevel level) {
  std::vector<std::string> keys;
  for (const core::CaseSetting* s : core::CaseSettings(level)) {
    const std::string key(s->key.substr(0, s->key.find('.')));
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  return keys;
}

Parser::CaseValues Parser::ReadCaseSettings(const MapView& m, core::CaseLevel level) {
  CaseValues out;
  auto add = [&](const core::CaseSetting* s, const yaml::Node& n, const std::string& at) {
    core::SettingValue v =
        s == &core::kRotorName ? core::SettingValue{.text = String(n, at)} : Typed(s->kind, n, at);
    out.given.push_back({s, std::move(v)});
    out.where.emplace_back(n, at);
  };
  for (const auto& [key, entry] : m.entries()) {
    const core::CaseSetting* s = core::FindCaseSetting(level, key);
    const std::string at = m.PathOf(key);
    if (s == &core::kFlap && entry.value.IsMap()) {
      // {model: M, KEY: ...}: the flap model and its settings.
      const std::string prefix = key + ".";
      std::vector<std::string> keys = {"model"};
      for (const core::CaseSetting* t : core::CaseSettings(level)) {
        if (t->key.starts_with(prefix)) keys.emplace_back(t->key.substr(prefix.size()));
      }
      const MapView fm = Map(entry.value, at, keys);
      add(s, fm.Require("model").value, fm.PathOf("model"));
      for (const auto& [fkey, fentry] : fm.entries()) {
        if (fkey != "model") {
          add(core::FindCaseSetting(level, prefix + fkey), fentry.value, fm.PathOf(fkey));
        }
      }
      continue;
    }
    // Structured values are read by their own parsers.
    if (s->kind == core::SettingKind::kSpecial && s != &core::kRotorName) continue;
    add(s, entry.value, at);
  }
  return out;
}

void Parser::FailCaseSetting(const core::CaseSettingError& e, const CaseValues& values,
                             const MapView& m) {
  for (size_t i = 0; i < values.given.size(); ++i) {
    if (values.given[i].setting == e.setting) {
      Fail(values.where[i].first, values.where[i].second, e.message);
    }
  }
  // Not given: at the nested map holding its key, if there is one, else at `m`.
  const std::string key(e.setting->key);
  const size_t dot = key.find('.');
  if (dot != std::string::npos) {
    if (const std::optional<Entry> parent = m.Get(key.substr(0, dot))) {
      Fail(parent->value, m.PathOf(key), e.message);
    }
  }
  Fail(m.node(), m.PathOf(key), e.message);
}

void Parser::ParseFlight(const MapView& top) {
  const Entry e = top.Require("flight");
  const MapView m = Map(e.value, "flight", CaseKeys(core::CaseLevel::kFlight));
  flight_where_ = SettingsWhere{m, ReadCaseSettings(m, core::CaseLevel::kFlight)};
  given_.flight = flight_where_.values.given;
}

void Parser::ParseAirfoil(const yaml::Node& n, const std::string& path, v1::Airfoil* airfoil) {
  if (n.IsMap()) {
    const MapView m = Map(n, path, {"lift_slope", "cd0"});
    airfoil->mutable_linear()->set_lift_slope_per_rad(
        Number(m.Require("lift_slope").value, m.PathOf("lift_slope")));
    double cd0 = 0;
    if (const std::optional<Entry> e = m.Get("cd0")) cd0 = Number(e->value, m.PathOf("cd0"));
    airfoil->mutable_linear()->set_cd0(cd0);
    return;
  }
  if (!n.IsScalar() || n.Scalar().empty()) {
    Fail(n, path,
         absl::StrCat("expected a builtin name, a C81 file path or {lift_slope, cd0}, got ",
                      Describe(n)));
  }
  const std::string s = n.Scalar();
  const bool is_c81 = s.find('/') != std::string::npos ||
                      (s.size() > 4 && (s.ends_with(".c81") || s.ends_with(".C81")));
  if (is_c81) {
    fs::path p(s);
    if (p.is_relative()) p = base_dir_ / p;
    airfoil->set_c81_path(p.lexically_normal().string());
    return;
  }
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // A builtin's name in any case; another name is refused by its rule
  // (core::ValidateRotorGeometry).
  for (std::string_view known : core::kBuiltinAirfoils) {
    if (lower == known) {
      airfoil->set_builtin(std::string(known));
      return;
    }
  }
  airfoil->set_builtin(s);
}

void Parser::ParseRotor(const yaml::Node& n, const std::string& path, v1::Rotor* rotor) {
  const MapView m = Map(n, path, CaseKeys(core::CaseLevel::kRotor));
  rotor->set_name(String(m.Require("name").value, m.PathOf("name")));
  // The scalar settings (written out once checked: ValidateAndWrite).
  rotor_where_.push_back(SettingsWhere{m, ReadCaseSettings(m, core::CaseLevel::kRotor)});
  {
    const Entry e = m.Require("chord");
    if (e.value.IsSequence()) {
      ParseTable(e.value, m.PathOf("chord"), rotor->mutable_chord_table_m());
    } else {
      rotor->set_chord_m(Number(e.value, m.PathOf("chord")));
    }
  }
  if (const std::optional<Entry> e = m.Get("twist")) {
    if (e->value.IsSequence()) {
      ParseTable(e->value, m.PathOf("twist"), rotor->mutable_twist_table_deg());
    } else {
      rotor->set_twist_deg(Number(e->value, m.PathOf("twist")));
    }
  } else {
    rotor->set_twist_deg(0.0);
  }
  {
    const Entry e = m.Require("airfoil");
    if (e.value.IsSequence()) {
      ParseAirfoilStations(e.value, m.PathOf("airfoil"), rotor);
    } else {
      ParseAirfoil(e.value, m.PathOf("airfoil"), rotor->mutable_airfoil());
    }
  }
  std::vector<double> hub = {0.0, 0.0, 0.0};
  if (const std::optional<Entry> e = m.Get("hub")) hub = Numbers(e->value, m.PathOf("hub"), 3);
  for (double v : hub) rotor->add_hub_m(v);
  given_.rotors.push_back(
      core::GivenRotor{rotor_where_.back().values.given, convert::GivenRotorGeometryOf(*rotor)});
}

void Parser::FailGeometry(const core::GeometryPath& p, const std::string& message,
                          const MapView& rotor) {
  using M = core::GeometryPath::Member;
  using F = core::GeometryPath::Field;
  const std::string& e_message = message;
  const char* key = p.member == M::kChord   ? "chord"
                    : p.member == M::kTwist ? "twist"
                    : p.member == M::kHub   ? "hub"
                                            : "airfoil";
  const std::optional<Entry> entry = rotor.Get(key);
  if (!entry) Fail(rotor.node(), rotor.PathOf(key), e_message);
  yaml::Node node = entry->value;
  std::string path = rotor.PathOf(key);
  if (p.row >= 0 && node.IsSequence() && static_cast<size_t>(p.row) < node.size()) {
    node = node[p.row];
    path = Index(path, p.row);
    if (p.member == M::kChord || p.member == M::kTwist || p.member == M::kStations) {
      // A table row [r/R, value] or a station [r/R, airfoil].
      const size_t column = p.field == F::kRadius ? 0 : 1;
      node = node[column];
      path = Index(path, column);
    }
  }
  if ((p.field == F::kLiftSlope || p.field == F::kCd0) && node.IsMap()) {
    const char* sub = p.field == F::kLiftSlope ? "lift_slope" : "cd0";
    if (node[sub].IsDefined()) node = node[sub];
    path = Join(path, sub);
  }
  Fail(node, path, e_message);
}

void Parser::ParseAirfoilStations(const yaml::Node& n, const std::string& path, v1::Rotor* rotor) {
  if (n.size() == 0) {
    Fail(n, path,
         "expected an airfoil or a table [[r/R, airfoil], ...] of spanwise stations, got an "
         "empty list");
  }
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string row_path = Index(path, i);
    const yaml::Node row = n[i];
    if (!row.IsSequence() || row.size() != 2) {
      Fail(row, row_path,
           absl::StrCat("expected a station [r/R, airfoil], got ",
                        row.IsSequence() ? absl::StrCat("a list of ", row.size()) : Describe(row)));
    }
    const double r = Number(row[0], Index(row_path, 0));
    v1::AirfoilStation* station = rotor->add_airfoil_stations();
    station->set_r_over_r(r);
    ParseAirfoil(row[1], Index(row_path, 1), station->mutable_airfoil());
  }
}

void Parser::ParseReference(const MapView& top) {
  const std::optional<Entry> e = top.Get("reference");
  if (!e) return;
  const MapView m = Map(e->value, "reference", {"rotor", "point"});
  if (const std::optional<Entry> r = m.Get("rotor")) {
    given_.reference.rotor = String(r->value, "reference.rotor");
    reference_where_.rotor = r;
  }
  if (const std::optional<Entry> p = m.Get("point")) {
    given_.reference.point_m = Numbers(p->value, "reference.point", 3);
    reference_where_.point = p;
  }
}

void Parser::ControlValue(const MapView& cm, core::GivenControl* c, ControlWhere* where) {
  const std::optional<Entry> init = cm.Get("init");
  const std::optional<Entry> value = cm.Get("value");
  const std::optional<Entry> frozen_entry = cm.Get("frozen");
  c->frozen = frozen_entry ? Bool(frozen_entry->value, cm.PathOf("frozen")) : false;
  if (init && value) {
    Fail(value->key, cm.PathOf("value"),
         "give 'init' (a free control) or 'value' with 'frozen: true', not both");
  }
  if (init) {
    if (c->frozen) {
      Fail(frozen_entry->value, cm.PathOf("frozen"), "a frozen control takes 'value', not 'init'");
    }
    where->value_path = cm.PathOf("init");
    where->value = init->value;
  } else if (value) {
    if (!c->frozen) {
      Fail(frozen_entry ? frozen_entry->value : value->key, cm.PathOf("frozen"),
           "'value' fixes a frozen control and needs 'frozen: true' (use 'init' for a free "
           "control)");
    }
    where->value_path = cm.PathOf("value");
    where->value = value->value;
  } else {
    Fail(cm.node(), cm.PathOf("init"),
         "missing: give 'init' (a free control) or 'value' with 'frozen: true'");
  }
  c->init_deg = Number(where->value, where->value_path);
}

void Parser::ParseControls(const MapView& top) {
  const Entry e = top.Require("controls");
  const MapView m = AnyMap(e.value, "controls");
  trim_where_.controls = e.key;
  for (const auto& [name, entry] : m.entries()) {
    const std::string path = m.PathOf(name);
    const bool linked = name.find('.') == std::string::npos;
    if (linked && !(entry.value.IsMap() && entry.value["drives"].IsDefined())) {
      Fail(entry.key, path,
           absl::StrCat("a control is ROTOR.VAR with VAR in ",
                        absl::StrJoin(core::kControlVarNames, ", "),
                        ", or a linked control (a name without '.') with 'drives: [ROTOR.VAR, "
                        "...]'"));
    }
    const MapView cm = Map(entry.value, path, {"init", "value", "frozen", "drives"});
    core::GivenControl c;
    c.name = name;
    ControlWhere where;
    where.entry = entry;
    where.path = path;
    ControlValue(cm, &c, &where);
    if (const std::optional<Entry> d = cm.Get("drives")) {
      where.drives = d;
      const std::string drives_path = cm.PathOf("drives");
      if (!d->value.IsSequence()) {
        Fail(d->value, drives_path,
             absl::StrCat("expected a list of ROTOR.VAR, got ", Describe(d->value)));
      }
      for (size_t k = 0; k < d->value.size(); ++k) {
        const yaml::Node item = d->value[k];
        c.drives.push_back(String(item, Index(drives_path, k)));
        where.drive_items.push_back(item);
      }
    }
    trim_.controls.push_back(std::move(c));
    trim_where_.control.push_back(std::move(where));
  }
}

void Parser::ParseTargets(const MapView& top) {
  const Entry e = top.Require("targets");
  const MapView m = AnyMap(e.value, "targets");
  trim_where_.targets = e.key;
  for (const auto& [name, entry] : m.entries()) {
    const std::string path = m.PathOf(name);
    const size_t dot = name.find('.');
    core::GivenTarget t;
    t.rotor = dot == std::string::npos ? "" : name.substr(0, dot);
    t.load = dot == std::string::npos ? name : name.substr(dot + 1);
    t.value = Number(entry.value, path);
    trim_.targets.push_back(std::move(t));
    trim_where_.target.push_back(TargetWhere{entry, path});
  }
}

void Parser::ParseToleranceMap(const Entry& e, const std::string& path, core::GivenTolerance* tol,
                               ToleranceWhere* where) {
  const MapView m = Map(e.value, path, {"force", "moment"});
  where->path = path;
  if (const std::optional<Entry> f = m.Get("force")) {
    tol->force = Number(f->value, m.PathOf("force"));
    where->force = f;
  }
  if (const std::optional<Entry> mo = m.Get("moment")) {
    tol->moment = Number(mo->value, m.PathOf("moment"));
    where->moment = mo;
  }
}

void Parser::FailTrim(const core::TrimError& error) {
  using M = core::TrimMember;
  core::TrimError e = error;
  if (e.other_control >= 0) {
    absl::StrAppend(&e.message, " (line ", Line(trim_where_.control[e.other_control].entry.key),
                    ")");
  }
  const core::TrimPath& p = e.path;
  auto tolerance = [&](const ToleranceWhere& w, const yaml::Node& fallback) {
    const std::optional<Entry>& entry = p.member == M::kForce ? w.force : w.moment;
    const std::string path = Join(w.path, p.member == M::kForce ? "force" : "moment");
    Fail(entry ? entry->value : fallback, path, e.message);
  };
  switch (p.part) {
    case core::TrimPart::kControls: {
      if (p.index < 0) Fail(trim_where_.controls, "controls", e.message);
      const ControlWhere& w = trim_where_.control[p.index];
      if (p.member == M::kInit) Fail(w.value, w.value_path, e.message);
      if (p.member == M::kDrives && w.drives) {
        const std::string drives_path = Join(w.path, "drives");
        if (p.item >= 0) Fail(w.drive_items[p.item], Index(drives_path, p.item), e.message);
        Fail(w.drives->key, drives_path, e.message);
      }
      Fail(w.entry.key, w.path, e.message);
    }
    case core::TrimPart::kTargets: {
      if (p.index < 0) Fail(trim_where_.targets, "targets", e.message);
      const TargetWhere& w = trim_where_.target[p.index];
      Fail(p.member == M::kValue ? w.entry.value : w.entry.key, w.path, e.message);
    }
    case core::TrimPart::kTolerance:
      tolerance(trim_where_.tolerance, trim_where_.controls);
      break;
    case core::TrimPart::kLayers: {
      const LayerWhere& w = trim_where_.layer[p.index];
      if (p.member == M::kForce || p.member == M::kMoment) tolerance(w.tolerance, w.node);
      Fail(w.node, w.path, e.message);  // the wire-only warm-start lists
    }
  }
  Fail(trim_where_.controls, "", e.message);
}

void Parser::FailCase(const core::CaseError& e) {
  const core::CasePath& p = e.path;
  switch (p.part) {
    case core::CasePart::kFlight:
      FailCaseSetting(core::CaseSettingError{p.setting, e.message}, flight_where_.values,
                      *flight_where_.map);
    case core::CasePart::kRotors: {
      if (p.index < 0) Fail(rotors_node_, "rotors", e.message);
      const SettingsWhere& w = rotor_where_[p.index];
      if (p.geometry) FailGeometry(*p.geometry, e.message, *w.map);
      std::string message = e.message;
      if (e.other >= 0) {
        const MapView& first = *rotor_where_[e.other].map;
        absl::StrAppend(&message, " (first on line ", Line(first.Require("name").value), ")");
      }
      FailCaseSetting(core::CaseSettingError{p.setting, message}, w.values, *w.map);
    }
    case core::CasePart::kReference: {
      const bool rotor = p.member == core::CaseMember::kReferenceRotor;
      const std::optional<Entry>& entry = rotor ? reference_where_.rotor : reference_where_.point;
      const std::string path = rotor ? "reference.rotor" : "reference.point";
      yaml::Node node = entry->value;
      if (p.item >= 0 && node.IsSequence() && static_cast<size_t>(p.item) < node.size()) {
        Fail(node[p.item], Index(path, p.item), e.message);
      }
      Fail(node, path, e.message);
    }
    case core::CasePart::kLayers: {
      if (p.index < 0) Fail(layers_node_, "layers", e.message);
      const LayerWhere& w = trim_where_.layer[p.index];
      if (p.layer_setting != nullptr) {
        const std::string path = Join(w.path, std::string(p.layer_setting->key));
        const core::GivenSettings& given = given_.layers[p.index].settings;
        for (size_t i = 0; i < given.size(); ++i) {
          if (given[i].setting == p.layer_setting) Fail(w.settings[i].value, path, e.message);
        }
        Fail(w.node, w.path, e.message);  // a rule reported at a setting the layer leaves out
      }
      if (p.member == core::CaseMember::kSolver) {
        Fail(w.solver ? w.solver->value : w.node, Join(w.path, "solver"), e.message);
      }
      if (p.member == core::CaseMember::kSolverSettings && p.item >= 0 &&
          static_cast<size_t>(p.item) < w.solver_setting_keys.size()) {
        Fail(w.solver_setting_keys[p.item], Join(w.path, "settings"), e.message);
      }
      Fail(w.node, w.path, e.message);
    }
    case core::CasePart::kTrim:
      FailTrim(core::TrimError{core::TrimRule::kCount_, *p.trim, e.message, e.other});
  }
  Fail(rotors_node_, "", e.message);
}

void Parser::ValidateAndWrite(TrimRequest* request) {
  given_.trim = trim_;
  core::ValidatedCase valid;
  if (std::optional<core::CaseError> e = core::ValidateCase(given_, &valid)) FailCase(*e);
  v1::Case* c = request->mutable_case_();
  convert::WriteCaseSettings(c->mutable_flight(), core::CaseLevel::kFlight, given_.flight);
  for (int i = 0; i < c->rotors_size(); ++i) {
    convert::WriteCaseSettings(c->mutable_rotors(i), core::CaseLevel::kRotor,
                               given_.rotors[i].settings);
  }
  v1::Reference* ref = c->mutable_reference();
  ref->set_rotor(c->rotors(valid.reference_rotor).name());
  ref->set_has_point(given_.reference.point_m.has_value());
  if (given_.reference.point_m) {
    for (double v : *given_.reference.point_m) ref->add_point_m(v);
  }
  for (int i = 0; i < request->layers_size(); ++i) {
    v1::Layer* layer = request->mutable_layers(i);
    for (const core::GivenSetting& g : given_.layers[i].settings) {
      if (g.setting->kind != core::SettingKind::kSpecial) {
        convert::SetLayerSetting(layer, *g.setting, g.value);
      }
    }
    convert::WriteModelDefaults(layer);  // the request holds every model setting
  }
  WriteTrim(valid.trim, request);
}

void Parser::WriteTrim(const core::ResolvedTrimProblem& resolved, TrimRequest* request) {
  std::vector<std::string> rotors;
  for (const v1::Rotor& r : request->case_().rotors()) rotors.push_back(r.name());
  for (const core::ResolvedControl& c : resolved.controls) {
    v1::ControlSpec* spec = request->add_controls();
    spec->set_name(c.name);
    spec->set_init_deg(c.init_deg);
    spec->set_frozen(c.frozen);
    if (c.linked) {
      for (int slot : c.slots) spec->add_drives(core::SlotName(rotors, slot));
    }
  }
  for (const core::GivenTarget& t : trim_.targets) {
    v1::Target* target = request->add_targets();
    target->set_load(t.load);
    target->set_rotor(t.rotor);
    target->set_value(t.value);
  }
  request->mutable_tolerance()->set_force(resolved.force_tolerance);
  request->mutable_tolerance()->set_moment(resolved.moment_tolerance);
  for (int i = 0; i < request->layers_size(); ++i) {
    if (!trim_where_.layer[i].tolerance_given) continue;
    const core::GivenTolerance& t = trim_.layers[i].tolerance;
    v1::Tolerance* tol = request->mutable_layers(i)->mutable_tolerance();
    if (t.force) tol->set_force(*t.force);
    if (t.moment) tol->set_moment(*t.moment);
  }
}

void Parser::ParseExternal(const MapView& m, v1::ExternalSettings* external,
                           core::GivenExternal* given, LayerWhere* where) {
  if (const std::optional<Entry> solver = m.Get("solver")) {
    given->solver = String(solver->value, m.PathOf("solver"));
    external->set_solver(given->solver);
    where->solver = solver;
  }
  if (const std::optional<Entry> e = m.Get("settings")) {
    const MapView sm = AnyMap(e->value, m.PathOf("settings"));
    for (const auto& [key, entry] : sm.entries()) {
      if (!entry.value.IsScalar()) {
        Fail(entry.value, sm.PathOf(key),
             absl::StrCat("expected a text, number or true/false, got ", Describe(entry.value)));
      }
      (*external->mutable_settings())[key] = entry.value.Scalar();
      given->setting_keys.push_back(key);
      where->solver_setting_keys.push_back(entry.key);
    }
  }
}

void Parser::ParseLayer(const yaml::Node& n, const std::string& path, v1::Layer* layer) {
  std::vector<std::string> keys;
  for (const core::LayerSetting* s : core::kLayerSettings) {
    if (s->InCaseFiles()) keys.emplace_back(s->key);
  }
  const MapView m = Map(n, path, keys);
  const Entry model_entry = m.Require("model");
  const std::string model_name = String(model_entry.value, m.PathOf("model"));
  // The model says which settings the layer has: its name is typing.
  const std::optional<core::Model> model = core::ModelFromName(model_name);
  if (!model) Fail(model_entry.value, m.PathOf("model"), core::UnknownModelMessage(model_name));
  layer->set_model(model_name);
  // Each setting typed as its kind declares (their rules: ValidateAndWrite).
  core::GivenLayer given;
  given.model = *model;
  LayerWhere where;
  where.node = n;
  where.path = path;
  for (const auto& [key, entry] : m.entries()) {
    const core::LayerSetting* s = core::FindLayerSetting(key);
    if (s == &core::kModelSetting) continue;
    given.settings.push_back({s, Typed(s->kind, entry.value, m.PathOf(key))});
    where.settings.push_back(entry);
  }
  if (*model == core::Model::kExternal) {
    ParseExternal(m, layer->mutable_external(), &given.external, &where);
  }
  core::GivenLayerTrim trim;
  for (const core::GivenSetting& g : given.settings) {
    if (g.setting == &core::kJacobian) trim.jacobian = g.value.text;
  }
  if (const std::optional<Entry> e = m.Get("tolerance")) {
    where.tolerance_given = true;
    ParseToleranceMap(*e, m.PathOf("tolerance"), &trim.tolerance, &where.tolerance);
  }
  given_.layers.push_back(std::move(given));
  trim_.layers.push_back(std::move(trim));
  trim_where_.layer.push_back(std::move(where));
}

void Parser::ApplyOverride(yaml::Node root, const CaseOverride& o) {
  auto fail = [&](const std::string& message) -> void {
    throw CaseError{absl::StrCat(o.origin, ": ", message)};
  };
  if (const std::optional<ControlCharacter> c = FirstControlCharacter(o.value)) {
    fail(absl::StrFormat("control character 0x%02X in value: not allowed in YAML", c->byte));
  }
  yaml::Node value;
  if (const std::optional<std::string> error = LoadValue(o.value, &value)) {
    fail(absl::StrCat("malformed value '", o.value, "': ", *error));
  }
  if (value.IsNull()) fail("no value given");
  if (o.key.empty()) fail("no key given");
  yaml::Node node = root;
  std::string path;
  std::string rest = o.key;
  while (true) {
    if (rest[0] == '[') {
      const size_t close = rest.find(']');
      size_t index = 0;
      const std::string digits = rest.substr(1, close == std::string::npos ? 0 : close - 1);
      if (close == std::string::npos || digits.empty() ||
          !std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(c); })) {
        fail(absl::StrCat("key '", o.key, "': expected [INDEX] after '", path, "'"));
      }
      index = std::stoul(digits);
      if (!node.IsSequence()) fail(absl::StrCat(path, " is not a list in the case file"));
      if (index >= node.size()) {
        fail(absl::StrCat(path, " has ", node.size(), " entries in the case file, no [", index,
                          "]"));
      }
      path = Index(path, index);
      rest.erase(0, close + 1);
      if (rest.empty()) {
        node.SetElement(index, value);
        break;
      }
      node = node[index];
      if (rest[0] == '.') rest.erase(0, 1);
      if (rest.empty()) fail(absl::StrCat("key '", o.key, "' ends with '.'"));
    } else {
      if (!node.IsMap()) {
        fail(absl::StrCat(path.empty() ? "the top level" : path, " is not a map in the case file"));
      }
      // The longest existing key that the rest of the path starts with (keys
      // such as "main.theta0" contain dots).
      std::string key;
      for (const auto& entry : node.entries()) {
        if (!entry.first.IsScalar()) continue;
        const std::string& k = entry.first.Scalar();
        if (k.size() <= key.size()) continue;
        if (rest == k || rest.rfind(k + ".", 0) == 0 || rest.rfind(k + "[", 0) == 0) key = k;
      }
      if (key.empty()) {
        const bool one_key = path == "controls" || path == "targets" ||
                             rest.find_first_of(".[") == std::string::npos;
        if (!one_key) {
          fail(absl::StrCat("no key '", rest.substr(0, rest.find_first_of(".[")), "' in ",
                            path.empty() ? "the case file" : path + " of the case file"));
        }
        key = rest;
      }
      path = Join(path, key);
      rest.erase(0, key.size());
      if (rest.empty()) {
        node.SetValue(key, value);
        break;
      }
      if (rest[0] == '.') rest.erase(0, 1);
      if (rest.empty()) fail(absl::StrCat("key '", o.key, "' ends with '.'"));
      node = node[key];
    }
  }
  replaced_.emplace_back(path, o.origin);
}

TrimRequest Parser::Parse(const std::string& text, const std::vector<CaseOverride>& overrides) {
  if (const std::optional<ControlCharacter> c = FirstControlCharacter(text)) {
    FailAtLine(c->line, "",
               absl::StrFormat("control character 0x%02X: not allowed in a YAML file", c->byte));
  }
  yaml::Documents read = yaml::LoadAll(text);
  if (read.error) {
    FailAtLine(read.error->line, "", absl::StrCat("malformed YAML: ", read.error->message));
  }
  const std::vector<yaml::Node>& docs = read.documents;
  if (docs.empty() || (docs.size() == 1 && docs[0].IsNull())) {
    FailAtLine(1, "", "empty case file: expected a map of case keys");
  }
  if (docs.size() > 1) Fail(docs[1], "", "more than one YAML document ('---') in a case file");
  const yaml::Node root = docs[0];
  for (const CaseOverride& o : overrides) ApplyOverride(root, o);

  const MapView top =
      Map(root, "",
          {"name", "flight", "reference", "rotors", "controls", "targets", "tolerance", "layers"});
  TrimRequest request;
  request.set_source(file_);
  v1::Case* c = request.mutable_case_();
  if (const std::optional<Entry> e = top.Get("name")) {
    c->set_name(String(e->value, "name"));
  } else {
    c->set_name(fs::path(file_).stem().string());
  }
  ParseFlight(top);

  {
    const Entry e = top.Require("rotors");
    if (!e.value.IsSequence()) {
      Fail(e.value, "rotors", absl::StrCat("expected a list of rotors, got ", Describe(e.value)));
    }
    rotors_node_ = e.value;
    for (size_t i = 0; i < e.value.size(); ++i) {
      ParseRotor(e.value[i], Index("rotors", i), c->add_rotors());
    }
  }
  ParseReference(top);
  ParseControls(top);
  ParseTargets(top);
  if (const std::optional<Entry> e = top.Get("tolerance")) {
    ParseToleranceMap(*e, "tolerance", &trim_.tolerance, &trim_where_.tolerance);
  }
  {
    const Entry e = top.Require("layers");
    if (!e.value.IsSequence()) {
      Fail(e.value, "layers", absl::StrCat("expected a list of layers, got ", Describe(e.value)));
    }
    layers_node_ = e.value;
    for (size_t i = 0; i < e.value.size(); ++i) {
      ParseLayer(e.value[i], Index("layers", i), request.add_layers());
    }
  }
  ValidateAndWrite(&request);
  return request;
}

}  // namespace

size_t FirstInvalidUtf8(std::string_view s) {
  size_t k = 0;
  while (k < s.size()) {
    const auto c = static_cast<unsigned char>(s[k]);
    size_t len = 0;
    unsigned min = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++k;
      continue;
    } else if ((c & 0xe0) == 0xc0) {
      len = 2, min = 0x80, cp = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      len = 3, min = 0x800, cp = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      len = 4, min = 0x10000, cp = c & 0x07;
    } else {
      return k;
    }
    if (k + len > s.size()) return k;
    for (size_t j = 1; j < len; ++j) {
      const auto d = static_cast<unsigned char>(s[k + j]);
      if ((d & 0xc0) != 0x80) return k;
      cp = (cp << 6) | (d & 0x3f);
    }
    // Overlong forms, UTF-16 surrogates and values beyond U+10FFFF.
    if (cp < min || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) return k;
    k += len;
  }
  return std::string_view::npos;
}

absl::StatusOr<TrimRequest> ParseCaseText(const std::string& text, const std::string& display_name,
                                          const std::vector<CaseOverride>& overrides) {
  // The path becomes TrimRequest.source and the default case name, protobuf
  // strings, which must be UTF-8 (serialization fails otherwise).
  if (const size_t bad = FirstInvalidUtf8(display_name); bad != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(
        absl::CHexEscape(display_name), ": the case file path is not valid UTF-8 (byte 0x",
        absl::Hex(static_cast<unsigned char>(display_name[bad]), absl::kZeroPad2), " at offset ",
        bad, "): trimd records it as the job's source, a UTF-8 string; rename the file"));
  }
  std::error_code ec;
  fs::path dir = fs::path(display_name).parent_path();
  fs::path base = fs::absolute(dir.empty() ? fs::path(".") : dir, ec);
  if (ec) base = dir;
  Parser parser(display_name, base.lexically_normal());
  try {
    return parser.Parse(text, overrides);
  } catch (const CaseError& e) {
    return absl::InvalidArgumentError(e.message);
  }
}

absl::StatusOr<std::string> ReadCaseFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    return absl::NotFoundError(absl::StrCat(path, ": cannot read: ", std::strerror(errno)));
  }
  std::string text;
  char buf[65536];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) return absl::NotFoundError(absl::StrCat(path, ": cannot read: ", std::strerror(err)));
  return text;
}

absl::StatusOr<TrimRequest> ParseCaseFile(const std::string& path,
                                          const std::vector<CaseOverride>& overrides) {
  absl::StatusOr<std::string> text = ReadCaseFile(path);
  if (!text.ok()) return text.status();
  return ParseCaseText(*text, path, overrides);
}

}  // namespace rotortrim::client
