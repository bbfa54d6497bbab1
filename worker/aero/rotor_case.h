// The case's physics as the aerodynamic models take it: the types are core's
// (core/case_spec.h), named here in the models' namespace.
#pragma once

#include "core/case_spec.h"

namespace rotortrim::aero {

using core::AirfoilSpec;
using core::AirfoilStation;
using core::CaseSpec;
using core::Coefficients;
using core::FlapModel;
using core::FlightSpec;
using core::RadialDistribution;
using core::ReferenceSpec;
using core::Rotation;
using core::RotorControls;
using core::RotorSpec;

}  // namespace rotortrim::aero
