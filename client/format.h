// Rendering of jobs and evaluations for trimctl: aligned tables for people,
// JSON and CSV for scripts. Angles in degrees.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rotortrim/v1/trim.pb.h"

namespace rotortrim::client {

// The job as one JSON object: id, status, message, controls, loads, targets,
// residuals, layers, evaluations, history.
nlohmann::ordered_json JobToJson(const v1::Job& job);
std::string JobToTable(const v1::Job& job);

nlohmann::ordered_json EvaluationToJson(const v1::Evaluation& e);
std::string EvaluationsToTable(const std::vector<v1::Evaluation>& evals);
std::string EvaluationsToCsv(const std::vector<v1::Evaluation>& evals);
// The blade load histories of an unsteady evaluation (the last revolution;
// each blade's contribution in the case's normalization): CSV with one row
// per blade and time step (evaluation, rotor, blade, psi_deg, CFX..CMZ), or
// JSON {"evaluation", "histories": [{rotor, blade, psi_deg[], loads[]}]}.
std::string HistoriesToCsv(const v1::Evaluation& e);
nlohmann::ordered_json HistoriesToJson(const v1::Evaluation& e);

std::string JobsToTable(const std::vector<v1::Job>& jobs);
nlohmann::ordered_json JobsToJson(const std::vector<v1::Job>& jobs);
std::string WorkersToTable(const std::vector<v1::WorkerInfo>& workers);
nlohmann::ordered_json WorkersToJson(const std::vector<v1::WorkerInfo>& workers);

// Left-aligned columns separated by two spaces, header first.
std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows);
// "1 iteration", "3 iterations": n and the noun in the right number.
std::string Counted(int64_t n, const std::string& singular, const std::string& plural);
// A CSV field, quoted when it holds a comma, a quote or a newline.
std::string CsvField(const std::string& s);

// "warning: layer L (model): ..." when some of a layer's unsteady evaluations
// stopped at their revolution cap before they were periodic; empty otherwise.
std::string PeriodicityWarning(int layer, const v1::LayerSummary& l);

// One line describing an event for `trimctl watch` (empty: nothing to print).
std::string EventLine(const v1::JobEvent& e, const v1::TrimRequest& request);

}  // namespace rotortrim::client
