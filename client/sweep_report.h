// Rendering of a sweep's points for `trimctl sweep`: an aligned table for
// people, CSV and JSON for scripts. One row per point: the swept values, the
// outcome, the work it cost and the trimmed free controls (deg).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "client/sweep_plan.h"
#include "client/sweep_state.h"

namespace rotortrim::client {

std::string SweepToTable(const SweepPlan& plan, const SweepState& state);
std::string SweepToCsv(const SweepPlan& plan, const SweepState& state);
nlohmann::ordered_json SweepToJson(const SweepPlan& plan, const SweepState& state);

}  // namespace rotortrim::client
