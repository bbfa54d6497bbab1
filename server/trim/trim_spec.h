// What a trim job asks for, as the trim engine takes it: the types are
// core's (core/trim_spec.h), named here in the engine's namespace.
#pragma once

#include "core/trim_spec.h"

namespace rotortrim::trim {

using core::ControlDef;
using core::ControlSlot;
using core::ControlVar;
using core::kCFX;
using core::kCFY;
using core::kCFZ;
using core::kCMX;
using core::kCMY;
using core::kCMZ;
using core::kControlVarNames;
using core::kLayerJacobianNames;
using core::kLoadNames;
using core::kShaft;
using core::kTheta0;
using core::kTheta1c;
using core::kTheta1s;
using core::kVarsPerRotor;
using core::LayerJacobian;
using core::LayerSpec;
using core::LoadIndex;
using core::TargetDef;
using core::TrimSpec;

}  // namespace rotortrim::trim
