#include "server/store/content_key.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <openssl/sha.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>

#include "core/layer_settings.h"
#include "core/model_catalogue.h"
#include "proto/convert/layer_fields.h"

namespace rotortrim::store {
namespace {

std::string Serialize(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::io::StringOutputStream raw(&out);
  google::protobuf::io::CodedOutputStream coded(&raw);
  coded.SetSerializationDeterministic(true);
  m.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

}  // namespace

std::string Sha256Hex(std::string_view data) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(data.data()), data.size(), digest);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * SHA256_DIGEST_LENGTH);
  for (unsigned char b : digest) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0xf]);
  }
  return out;
}

std::string ContentKey(const v1::Case& c, const v1::Layer& layer,
                       const google::protobuf::RepeatedPtrField<v1::ControlValue>& controls) {
  return ContentKey(c, layer, controls, core::BuiltinModelRevision(layer.model()));
}

std::string ContentKey(const v1::Case& c, const v1::Layer& layer,
                       const google::protobuf::RepeatedPtrField<v1::ControlValue>& controls,
                       int model_revision) {
  v1::Case physics = c;
  physics.clear_name();
  v1::Layer model = layer;  // Newton settings do not change a result
  for (const core::LayerSetting* setting : core::kLayerSettings) {
    if (setting->role == core::SettingRole::kNewton) convert::ClearLayerSetting(&model, *setting);
  }
  std::map<std::string, int64_t> canonical;  // sorted by name
  for (const auto& v : controls) {
    canonical[v.name()] = static_cast<int64_t>(std::llround(v.value_deg() * 1e9));
  }
  // The prefix versions what a result holds: v2 results carry per-rotor
  // loads for every model, so v1 results are never reused for them. The
  // model's revision follows (0 for an external solver).
  std::string blob = "rotortrim-eval-v2\n";
  blob += "revision=" + std::to_string(model_revision) + "\n";
  const std::string pc = Serialize(physics), pl = Serialize(model);
  blob += std::to_string(pc.size()) + ":" + pc + std::to_string(pl.size()) + ":" + pl;
  for (const auto& [name, nano_deg] : canonical) {
    blob += name + "=" + std::to_string(nano_deg) + ";";
  }
  return Sha256Hex(blob);
}

}  // namespace rotortrim::store
