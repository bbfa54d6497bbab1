// The layer settings of the catalogue (core/layer_settings.h) on the wire:
// each setting's value read from or written to its field of
// rotortrim.v1.Layer by the field path the catalogue declares. A field at
// its zero (0, false, "", absent) is not given: the setting takes its default.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/layer_settings.h"
#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::convert {

// The settings `layer` gives: every catalogued field not at its zero.
// kSpecial settings appear with an empty value (their adapters check them).
core::GivenSettings GivenLayerSettings(const v1::Layer& layer);

// Writes `value` of setting `s` (not kSpecial) into its field.
void SetLayerSetting(v1::Layer* layer, const core::LayerSetting& s,
                     const core::SettingValue& value);

// Sets the field of `s` back to its zero (the setting is no longer given).
void ClearLayerSetting(v1::Layer* layer, const core::LayerSetting& s);

// Writes the default of every model setting (SettingRole::kModel) of the
// layer's model that `layer` does not give, so that equal settings have one
// form (content keys hash them). A layer of an unknown model is left as is.
void WriteModelDefaults(v1::Layer* layer);

// A layer from its settings as texts, keyed by case-file key (an external
// layer's `settings` naming a built-in model, e.g. {model: actuator,
// inflow: linear}): typed as the catalogue declares, every rule of the
// catalogue checked (as for layer 2 of a trim: position rules do not apply),
// the model's defaults written out. InvalidArgument "KEY: what is wrong".
absl::StatusOr<v1::Layer> LayerFromTexts(const std::map<std::string, std::string>& texts);

// Whether enum value `name` is the one of choice `c` ("INFLOW_MODEL_PITT_PETERS"
// of "pitt-peters": its tail, upper case, '-' as '_').
bool EnumNameIsChoice(std::string_view name, std::string_view c);

}  // namespace rotortrim::convert
