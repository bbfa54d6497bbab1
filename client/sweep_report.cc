#include "client/sweep_report.h"

#include <set>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/format.h"
#include "server/trim/trim_spec.h"

namespace rotortrim::client {
namespace {

// Free-control names over all finished points, in first-seen order.
std::vector<std::string> ControlNames(const SweepState& state) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const PointRecord& p : state.points) {
    for (const auto& [name, v] : p.controls) {
      if (seen.insert(name).second) names.push_back(name);
    }
  }
  return names;
}

std::string Outcome(const PointRecord& p) {
  switch (p.state) {
    case PointState::kPending:
      return "pending";
    case PointState::kSubmitted:
      return "submitted";
    case PointState::kFinished:
      return p.status;
  }
  return "pending";
}

// Rows of strings: header, then one per point. `precise` keeps every digit
// (CSV), else controls to 4 decimals and loads to 6 significant digits.
std::vector<std::vector<std::string>> Rows(const SweepPlan& plan, const SweepState& state,
                                           bool precise, std::vector<std::string>* header) {
  const std::vector<std::string> controls = ControlNames(state);
  header->assign({"point"});
  if (!plan.points.empty()) {
    for (const auto& [key, v] : plan.points[0].values) header->push_back(key);
  }
  for (const char* h : {"status", "iterations", "evaluations", "reused"}) header->push_back(h);
  for (const std::string& c : controls) header->push_back(c + "_deg");
  if (precise) {
    for (const char* l : trim::kLoadNames) header->push_back(l);
    header->push_back("last_layer_evaluations");
    header->push_back("job");
    header->push_back("message");
    header->push_back("warnings");
  } else {
    header->push_back("job");
  }
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < plan.points.size() && i < state.points.size(); ++i) {
    const PointRecord& p = state.points[i];
    const bool done = p.state == PointState::kFinished;
    std::vector<std::string> r = {absl::StrCat(i)};
    for (const auto& [key, v] : plan.points[i].values) r.push_back(v);
    r.push_back(Outcome(p));
    r.push_back(done ? absl::StrCat(p.iterations) : "");
    r.push_back(done ? absl::StrCat(p.evaluations) : "");
    r.push_back(done ? absl::StrCat(p.cache_hits) : "");
    for (const std::string& c : controls) {
      const auto it = p.controls.find(c);
      if (it == p.controls.end()) {
        r.push_back("");
      } else {
        std::string v =
            precise ? absl::StrFormat("%.10g", it->second) : absl::StrFormat("%.4f", it->second);
        if (v == "-0.0000") v = "0.0000";  // a round-off below the printed digits
        r.push_back(std::move(v));
      }
    }
    if (precise) {
      for (const char* l : trim::kLoadNames) {
        const auto it = p.loads.find(l);
        r.push_back(it == p.loads.end() ? "" : absl::StrFormat("%.10g", it->second));
      }
      r.push_back(done ? absl::StrCat(p.last_layer_evaluations) : "");
      r.push_back(p.job_id);
      r.push_back(p.message);
      r.push_back(absl::StrJoin(p.warnings, "; "));
    } else {
      r.push_back(p.job_id);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace

std::string SweepToTable(const SweepPlan& plan, const SweepState& state) {
  std::vector<std::string> header;
  const auto rows = Rows(plan, state, false, &header);
  int converged = 0, finished = 0;
  for (const PointRecord& p : state.points) {
    finished += p.state == PointState::kFinished;
    converged += p.state == PointState::kFinished && p.status == "converged";
  }
  std::string out = Table(header, rows);
  for (size_t i = 0; i < state.points.size(); ++i) {
    for (const std::string& w : state.points[i].warnings) {
      absl::StrAppend(&out, "point ", i, ": ", w, "\n");
    }
  }
  return out + absl::StrCat("\n", converged, " of ", state.points.size(), " points converged (",
                            finished, " finished)\n");
}

std::string SweepToCsv(const SweepPlan& plan, const SweepState& state) {
  std::vector<std::string> header;
  const auto rows = Rows(plan, state, true, &header);
  std::string out;
  auto line = [&](const std::vector<std::string>& r) {
    std::vector<std::string> fields;
    for (const std::string& f : r) fields.push_back(CsvField(f));
    out += absl::StrJoin(fields, ",") + "\n";
  };
  line(header);
  for (const auto& r : rows) line(r);
  return out;
}

nlohmann::ordered_json SweepToJson(const SweepPlan& plan, const SweepState& state) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (size_t i = 0; i < plan.points.size() && i < state.points.size(); ++i) {
    const PointRecord& p = state.points[i];
    nlohmann::ordered_json j;
    j["point"] = i;
    nlohmann::ordered_json values = nlohmann::ordered_json::object();
    for (const auto& [key, v] : plan.points[i].values) values[key] = v;
    j["values"] = values;
    j["status"] = Outcome(p);
    j["job"] = p.job_id;
    j["start_from"] = p.start_from.empty() ? "case" : p.start_from;
    nlohmann::ordered_json start = nlohmann::ordered_json::object();
    for (const auto& [name, v] : p.start) start[name] = v;
    j["start"] = start;
    if (p.state == PointState::kFinished) {
      j["message"] = p.message;
      j["warnings"] = p.warnings;
      j["iterations"] = p.iterations;
      j["evaluations"] = p.evaluations;
      j["last_layer_evaluations"] = p.last_layer_evaluations;
      j["cache_hits"] = p.cache_hits;
      j["wall_seconds"] = p.wall_seconds;
      nlohmann::ordered_json controls = nlohmann::ordered_json::object();
      for (const auto& [name, v] : p.controls) controls[name] = v;
      j["controls"] = controls;
      nlohmann::ordered_json loads = nlohmann::ordered_json::object();
      for (const char* l : trim::kLoadNames) {
        if (const auto it = p.loads.find(l); it != p.loads.end()) loads[l] = it->second;
      }
      j["loads"] = loads;
    }
    arr.push_back(std::move(j));
  }
  return arr;
}

}  // namespace rotortrim::client
