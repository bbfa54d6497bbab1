#include "client/format.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/query_filters.h"
#include "proto/convert/wire.h"

namespace rotortrim::client {
namespace {

constexpr const char* kLoadNames[6] = {"CFX", "CFY", "CFZ", "CMX", "CMY", "CMZ"};

nlohmann::ordered_json LoadsJson(const v1::Loads& l) {
  const auto a = convert::LoadsFromProto(l);
  nlohmann::ordered_json j;
  for (int i = 0; i < 6; ++i) j[kLoadNames[i]] = a[i];
  return j;
}

double LoadByName(const v1::Loads& l, const std::string& name) {
  const auto a = convert::LoadsFromProto(l);
  for (int i = 0; i < 6; ++i) {
    if (name == kLoadNames[i]) return a[i];
  }
  return 0;
}

// "CFY" for a total, "upper.CMY" for one rotor's share.
std::string TargetName(const v1::Target& t) {
  return t.rotor().empty() ? t.load() : absl::StrCat(t.rotor(), ".", t.load());
}

// The residual (target - computed) of target i. The job's loads are totals,
// so a rotor's share is only known through the job's residuals.
std::optional<double> Residual(const v1::Job& job, int i) {
  const v1::Target& t = job.request().targets(i);
  if (i < job.residuals_size()) return job.residuals(i);
  if (t.rotor().empty()) return t.value() - LoadByName(job.loads(), t.load());
  return std::nullopt;
}

// ISO 8601 UTC for tables, "-" for not yet.
std::string Time(int64_t us) { return us == 0 ? "-" : IsoTime(us); }

// ISO 8601 UTC for JSON, null for not yet.
nlohmann::ordered_json JsonTime(int64_t us) {
  return us == 0 ? nlohmann::ordered_json() : nlohmann::ordered_json(IsoTime(us));
}

// "converged: 2 layers, 14 evaluations", not "converged: converged: 2 layers, ...":
// trimd's messages often start with the status already.
std::string StatusAndMessage(v1::JobStatus status, const std::string& message) {
  const std::string name = convert::JobStatusName(status);
  if (message.empty()) return name;
  if (absl::StartsWith(message, name)) return message;
  return absl::StrCat(name, ": ", message);
}

std::string ControlsCompact(const v1::Evaluation& e) {
  std::vector<std::string> parts;
  for (const auto& c : e.controls()) {
    if (!c.frozen()) parts.push_back(absl::StrFormat("%s=%.4f", c.name(), c.value_deg()));
  }
  return absl::StrJoin(parts, " ");
}

}  // namespace

std::string PeriodicityWarning(int layer, const v1::LayerSummary& l) {
  if (l.not_periodic_evaluations() == 0) return "";
  if (absl::StartsWith(l.model(), "external:")) {
    return absl::StrFormat(
        "warning: layer %d (%s): %d of %d evaluations ended before the solver reported them "
        "periodic (largest change between its last two revolutions %.2g): their loads carry "
        "that error; let the solver run longer",
        layer + 1, l.model(), l.not_periodic_evaluations(), l.evaluations(), l.max_last_change());
  }
  return absl::StrFormat(
      "warning: layer %d (%s): %d of %d evaluations stopped at max_revolutions before they were "
      "periodic (largest change between the last two revolutions %.2g): their loads are the "
      "means of the last average_revolutions and carry the march's wander "
      "(docs/unsteady_model.md, \"Periodicity\")",
      layer + 1, l.model(), l.not_periodic_evaluations(), l.evaluations(), l.max_last_change());
}

std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& r : rows) {
    for (size_t c = 0; c < r.size() && c < width.size(); ++c)
      width[c] = std::max(width[c], r[c].size());
  }
  std::string out;
  auto line = [&](const std::vector<std::string>& r) {
    std::string l;
    for (size_t c = 0; c < r.size(); ++c) {
      l += r[c];
      if (c + 1 < r.size()) l += std::string(width[c] - r[c].size() + 2, ' ');
    }
    out += l + "\n";
  };
  line(header);
  for (const auto& r : rows) line(r);
  return out;
}

std::string Counted(int64_t n, const std::string& singular, const std::string& plural) {
  return absl::StrCat(n, " ", n == 1 ? singular : plural);
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

nlohmann::ordered_json JobToJson(const v1::Job& job) {
  nlohmann::ordered_json j;
  j["id"] = job.id();
  j["status"] = convert::JobStatusName(job.status());
  j["message"] = job.message();
  j["case"] = job.request().case_().name();
  if (!job.owner().empty()) j["owner"] = job.owner();
  nlohmann::ordered_json controls = nlohmann::ordered_json::object();
  nlohmann::ordered_json frozen = nlohmann::ordered_json::array();
  for (const auto& c : job.controls()) {
    controls[c.name()] = c.value_deg();
    if (c.frozen()) frozen.push_back(c.name());
  }
  j["controls"] = controls;
  j["frozen"] = frozen;
  j["loads"] = LoadsJson(job.loads());
  nlohmann::ordered_json targets = nlohmann::ordered_json::object();
  nlohmann::ordered_json residuals = nlohmann::ordered_json::object();
  for (int i = 0; i < job.request().targets_size(); ++i) {
    const auto& t = job.request().targets(i);
    targets[TargetName(t)] = t.value();
    const std::optional<double> r = Residual(job, i);
    residuals[TargetName(t)] = r ? nlohmann::ordered_json(*r) : nlohmann::ordered_json();
  }
  j["targets"] = targets;
  j["residuals"] = residuals;
  nlohmann::ordered_json layers = nlohmann::ordered_json::array();
  for (const auto& l : job.layers()) {
    layers.push_back({{"model", l.model()},
                      {"jacobian", l.jacobian().empty() ? "fd" : l.jacobian()},
                      {"iterations", l.iterations()},
                      {"evaluations", l.evaluations()},
                      {"jacobian_evaluations", l.jacobian_evaluations()},
                      {"converged", l.converged()},
                      {"termination", l.termination()},
                      {"message", l.message()},
                      {"wall_seconds", l.wall_seconds()},
                      {"not_periodic_evaluations", l.not_periodic_evaluations()}});
  }
  j["layers"] = layers;
  j["evaluations"] = job.evaluations();
  j["cache_hits"] = job.cache_hits();
  nlohmann::ordered_json history = nlohmann::ordered_json::array();
  for (const auto& h : job.history()) {
    nlohmann::ordered_json hc = nlohmann::ordered_json::object();
    for (const auto& c : h.controls()) {
      if (!c.frozen()) hc[c.name()] = c.value_deg();
    }
    history.push_back({{"layer", h.layer() + 1},
                       {"iteration", h.iteration()},
                       {"controls", hc},
                       {"loads", LoadsJson(h.loads())},
                       {"residual_norm", h.residual_norm()},
                       {"evaluations", h.evaluations()},
                       {"jacobian", h.jacobian()}});
  }
  j["history"] = history;
  j["created"] = JsonTime(job.created_unix_us());
  j["finished"] = JsonTime(job.finished_unix_us());
  // The request as submitted (proto3 JSON, field names as in trim.proto).
  std::string request;
  google::protobuf::util::JsonPrintOptions opt;
  opt.preserve_proto_field_names = true;
  if (google::protobuf::util::MessageToJsonString(job.request(), &request, opt).ok()) {
    j["request"] = nlohmann::ordered_json::parse(request, nullptr, false);
  }
  return j;
}

std::string JobToTable(const v1::Job& job) {
  std::string out = absl::StrCat("job ", job.id(), "  ", job.request().case_().name(), "  ",
                                 StatusAndMessage(job.status(), job.message()), "\n\n");
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : job.controls()) {
    rows.push_back(
        {c.name(), absl::StrFormat("%10.4f", c.value_deg()), c.frozen() ? "frozen" : "free"});
  }
  out += Table({"control", "value_deg", ""}, rows) + "\n";
  rows.clear();
  std::vector<std::string> targeted;
  for (int i = 0; i < job.request().targets_size(); ++i) {
    const auto& t = job.request().targets(i);
    if (t.rotor().empty()) targeted.push_back(t.load());
    const std::optional<double> r = Residual(job, i);
    const std::string computed = !t.rotor().empty()
                                     ? (r ? absl::StrFormat("%+.6e", t.value() - *r) : "-")
                                     : absl::StrFormat("%+.6e", LoadByName(job.loads(), t.load()));
    rows.push_back({TargetName(t), absl::StrFormat("%+.6e", t.value()), computed,
                    r ? absl::StrFormat("%+.2e", *r) : "-"});
  }
  for (const char* n : kLoadNames) {
    if (std::find(targeted.begin(), targeted.end(), n) == targeted.end()) {
      rows.push_back({n, "-", absl::StrFormat("%+.6e", LoadByName(job.loads(), n)), "-"});
    }
  }
  out += Table({"load", "target", "computed", "residual"}, rows) + "\n";
  rows.clear();
  for (int i = 0; i < job.layers_size(); ++i) {
    const auto& l = job.layers(i);
    rows.push_back({absl::StrCat(i + 1), l.model(), l.jacobian().empty() ? "fd" : l.jacobian(),
                    absl::StrCat(l.iterations()), absl::StrCat(l.evaluations()),
                    l.converged() ? "yes" : (l.termination().empty() ? "no" : l.termination()),
                    absl::StrFormat("%.2f", l.wall_seconds())});
  }
  out += Table({"layer", "model", "jacobian", "iterations", "evaluations", "converged", "wall_s"},
               rows);
  for (int i = 0; i < job.layers_size(); ++i) {
    if (const std::string w = PeriodicityWarning(i, job.layers(i)); !w.empty()) out += w + "\n";
  }
  out += absl::StrCat("\nevaluations: ", job.evaluations(), " (", job.cache_hits(),
                      " reused from the store)\n");
  return out;
}

nlohmann::ordered_json EvaluationToJson(const v1::Evaluation& e) {
  nlohmann::ordered_json controls = nlohmann::ordered_json::object();
  for (const auto& c : e.controls()) controls[c.name()] = c.value_deg();
  nlohmann::ordered_json rotors = nlohmann::ordered_json::array();
  for (const v1::RotorLoads& r : e.rotor_loads()) {
    nlohmann::ordered_json rj = {{"rotor", r.rotor()},
                                 {"loads", LoadsJson(r.loads())},
                                 {"ct", r.ct()},
                                 {"cq", r.cq()},
                                 {"cp", r.cp()},
                                 {"inflow_ratio", r.inflow_ratio()},
                                 {"figure_of_merit", r.figure_of_merit()},
                                 {"beta0_deg", r.beta0_deg()},
                                 {"beta1c_deg", r.beta1c_deg()},
                                 {"beta1s_deg", r.beta1s_deg()}};
    if (r.tip_loss_factor() > 0) rj["tip_loss_factor"] = r.tip_loss_factor();  // actuator only
    if (r.has_sectional()) {
      const v1::SectionalLoads& sl = r.sectional();
      rj["sectional"] = {{"r_over_r", sl.r_over_r()},
                         {"psi_deg", sl.psi_deg()},
                         {"thrust_n_m", sl.thrust_n_m()},
                         {"inplane_n_m", sl.inplane_n_m()}};
    }
    rotors.push_back(std::move(rj));
  }
  nlohmann::ordered_json unsteady;  // null unless the unsteady model
  if (e.has_unsteady()) {
    const v1::UnsteadyInfo& u = e.unsteady();
    unsteady = {{"revolutions", u.revolutions()},
                {"periodic", u.periodic()},
                {"period_revolutions", u.period_revolutions()},
                {"averaged_revolutions", u.averaged_revolutions()},
                {"last_change", u.last_change()},
                {"steps", u.steps()},
                {"circulation_unconverged_steps", u.circulation_unconverged_steps()},
                {"circulation_fallback_steps", u.circulation_fallback_steps()},
                {"histories", HistoriesToJson(e)["histories"]}};
  }
  return {{"id", e.id()},
          {"job", e.job_id()},
          {"layer", e.layer() + 1},
          {"iteration", e.iteration()},
          {"point", e.point()},
          {"model", e.model()},
          {"status", convert::EvaluationStatusName(e.status())},
          {"controls", controls},
          {"loads", LoadsJson(e.loads())},
          {"rotors", rotors},
          {"unsteady", unsteady},
          {"worker", e.worker()},
          {"worker_credential", e.worker_credential()},
          {"build_id", e.build_id()},
          {"message", e.message()},
          {"dispatched", JsonTime(e.dispatched_unix_us())},
          {"finished", JsonTime(e.finished_unix_us())},
          {"dispatched_unix_us", e.dispatched_unix_us()},
          {"finished_unix_us", e.finished_unix_us()},
          {"compute_seconds", e.compute_seconds()},
          {"attempts", e.attempts()},
          {"cache_hit", e.cache_hit()},
          {"source_evaluation", e.source_evaluation_id()},
          {"content_key", e.content_key()}};
}

std::string EvaluationsToTable(const std::vector<v1::Evaluation>& evals) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& e : evals) {
    rows.push_back({e.id(), absl::StrCat(e.layer() + 1), absl::StrCat(e.iteration()),
                    absl::StrCat(e.point()), e.model(), convert::EvaluationStatusName(e.status()),
                    e.cache_hit() ? absl::StrCat("reused ", e.source_evaluation_id()) : e.worker(),
                    absl::StrFormat("%.2f", e.compute_seconds() * 1e3),
                    absl::StrFormat("%+.5e", e.loads().cfy()), ControlsCompact(e)});
  }
  return Table({"id", "layer", "iter", "point", "model", "status", "worker", "compute_ms", "CFY",
                "free controls (deg)"},
               rows);
}

std::string EvaluationsToCsv(const std::vector<v1::Evaluation>& evals) {
  // One column per control and per rotor result of any row, in the order
  // first met; a row without one leaves it empty.
  std::vector<std::string> controls, rotors;
  for (const auto& e : evals) {
    for (const auto& c : e.controls()) {
      if (std::find(controls.begin(), controls.end(), c.name()) == controls.end()) {
        controls.push_back(c.name());
      }
    }
    for (const auto& r : e.rotor_loads()) {
      if (std::find(rotors.begin(), rotors.end(), r.rotor()) == rotors.end()) {
        rotors.push_back(r.rotor());
      }
    }
  }
  constexpr const char* kRotorColumns[] = {
      "CFX", "CFY", "CFZ",          "CMX",       "CMY",        "CMZ",       "CT",
      "CQ",  "CP",  "inflow_ratio", "beta0_deg", "beta1c_deg", "beta1s_deg"};
  std::string out =
      "id,job,layer,iteration,point,model,status,worker,worker_credential,build_id,dispatched,"
      "finished,"
      "compute_seconds,attempts,cache_hit,source_evaluation,CFX,CFY,CFZ,CMX,CMY,CMZ";
  for (const std::string& c : controls) absl::StrAppend(&out, ",", CsvField(c + "_deg"));
  for (const std::string& r : rotors) {
    for (const char* col : kRotorColumns) absl::StrAppend(&out, ",", CsvField(r + "." + col));
  }
  out += ",message\n";
  for (const auto& e : evals) {
    const bool done = e.status() == v1::EVALUATION_STATUS_DONE;
    out += absl::StrCat(CsvField(e.id()), ",", CsvField(e.job_id()), ",", e.layer() + 1, ",",
                        e.iteration(), ",", e.point(), ",", CsvField(e.model()), ",",
                        convert::EvaluationStatusName(e.status()), ",", CsvField(e.worker()), ",",
                        CsvField(e.worker_credential()), ",", CsvField(e.build_id()), ",",
                        IsoTime(e.dispatched_unix_us()), ",", IsoTime(e.finished_unix_us()), ",",
                        absl::StrFormat("%.6f", e.compute_seconds()), ",", e.attempts(), ",",
                        e.cache_hit() ? 1 : 0, ",", CsvField(e.source_evaluation_id()));
    for (double v : convert::LoadsFromProto(e.loads())) {
      out += done ? absl::StrFormat(",%.12e", v) : ",";
    }
    for (const std::string& name : controls) {
      out += ",";
      for (const auto& c : e.controls()) {
        if (c.name() == name) out += absl::StrFormat("%.12g", c.value_deg());
      }
    }
    for (const std::string& name : rotors) {
      const v1::RotorLoads* rl = nullptr;
      for (const auto& r : e.rotor_loads()) {
        if (r.rotor() == name) rl = &r;
      }
      if (rl == nullptr) {
        out += std::string(std::size(kRotorColumns), ',');
        continue;
      }
      for (double v : convert::LoadsFromProto(rl->loads())) out += absl::StrFormat(",%.12e", v);
      for (double v : {rl->ct(), rl->cq(), rl->cp(), rl->inflow_ratio(), rl->beta0_deg(),
                       rl->beta1c_deg(), rl->beta1s_deg()}) {
        out += absl::StrFormat(",%.12e", v);
      }
    }
    absl::StrAppend(&out, ",", CsvField(e.message()), "\n");
  }
  return out;
}

nlohmann::ordered_json HistoriesToJson(const v1::Evaluation& e) {
  nlohmann::ordered_json histories = nlohmann::ordered_json::array();
  for (const v1::BladeHistory& h : e.unsteady().histories()) {
    nlohmann::ordered_json loads = nlohmann::ordered_json::array();
    for (const v1::Loads& l : h.loads()) loads.push_back(LoadsJson(l));
    histories.push_back(
        {{"rotor", h.rotor()}, {"blade", h.blade()}, {"psi_deg", h.psi_deg()}, {"loads", loads}});
  }
  return {{"evaluation", e.id()}, {"histories", histories}};
}

std::string HistoriesToCsv(const v1::Evaluation& e) {
  std::string out = "evaluation,rotor,blade,psi_deg,CFX,CFY,CFZ,CMX,CMY,CMZ\n";
  for (const v1::BladeHistory& h : e.unsteady().histories()) {
    for (int i = 0; i < h.psi_deg_size() && i < h.loads_size(); ++i) {
      absl::StrAppend(&out, CsvField(e.id()), ",", CsvField(h.rotor()), ",", h.blade(),
                      absl::StrFormat(",%.6f", h.psi_deg(i)));
      for (double v : convert::LoadsFromProto(h.loads(i))) out += absl::StrFormat(",%.12e", v);
      out += "\n";
    }
  }
  return out;
}

namespace {
// A finished job's wall time, s; none while it runs.
std::optional<double> WallSeconds(const v1::Job& j) {
  if (j.finished_unix_us() == 0 || j.created_unix_us() == 0) return std::nullopt;
  return (j.finished_unix_us() - j.created_unix_us()) * 1e-6;
}
}  // namespace

std::string JobsToTable(const std::vector<v1::Job>& jobs) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& j : jobs) {
    const std::optional<double> wall = WallSeconds(j);
    rows.push_back({j.id(), j.case_name().empty() ? "-" : j.case_name(),
                    convert::JobStatusName(j.status()), absl::StrCat(j.layers_size()),
                    absl::StrCat(j.evaluations()), wall ? absl::StrFormat("%.1f", *wall) : "-",
                    Time(j.created_unix_us()), j.owner().empty() ? "-" : j.owner(), j.message()});
  }
  return Table(
      {"id", "case", "status", "layers", "evaluations", "wall_s", "created", "owner", "message"},
      rows);
}

nlohmann::ordered_json JobsToJson(const std::vector<v1::Job>& jobs) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& j : jobs) {
    const std::optional<double> wall = WallSeconds(j);
    arr.push_back(
        {{"id", j.id()},
         {"case", j.case_name()},
         {"owner", j.owner()},
         {"status", convert::JobStatusName(j.status())},
         {"message", j.message()},
         {"layers", j.layers_size()},
         {"evaluations", j.evaluations()},
         {"cache_hits", j.cache_hits()},
         {"wall_seconds", wall ? nlohmann::ordered_json(*wall) : nlohmann::ordered_json()},
         {"created", JsonTime(j.created_unix_us())},
         {"finished", JsonTime(j.finished_unix_us())}});
  }
  return arr;
}

nlohmann::ordered_json WorkersToJson(const std::vector<v1::WorkerInfo>& workers) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& w : workers) {
    arr.push_back(
        {{"name", w.name()},
         {"ranks", w.ranks()},
         {"models", std::vector<std::string>(w.models().begin(), w.models().end())},
         {"busy", w.busy()},
         {"quarantined", w.quarantined()},
         {"draining", w.draining()},
         // Unix seconds; null: no known end (not a batch allocation).
         {"allocation_end_unix_s",
          w.allocation_end_unix_us() > 0
              ? nlohmann::ordered_json(static_cast<double>(w.allocation_end_unix_us()) / 1e6)
              : nlohmann::ordered_json(nullptr)},
         {"evaluations_done", w.evaluations_done()},
         {"build_id", w.build_id()},
         {"peer", w.peer()},
         {"credential", w.credential()},
         {"refused_models",
          std::vector<std::string>(w.refused_models().begin(), w.refused_models().end())}});
  }
  return arr;
}

std::string WorkersToTable(const std::vector<v1::WorkerInfo>& workers) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& w : workers) {
    std::string state = w.busy()          ? absl::StrCat("busy ", w.evaluation_id())
                        : w.quarantined() ? std::string("quarantined")
                                          : std::string("idle");
    // Stopping: it finishes what it holds and takes nothing new.
    if (w.draining()) state = w.busy() ? absl::StrCat("draining, ", state) : "draining";
    rows.push_back({w.name(), absl::StrCat(w.ranks()), absl::StrJoin(w.models(), ","), state,
                    absl::StrCat(w.evaluations_done()), w.build_id(), w.peer(),
                    w.credential().empty() ? "-" : w.credential()});
  }
  std::string out =
      Table({"name", "ranks", "models", "state", "done", "build", "peer", "credential"}, rows);
  for (const auto& w : workers) {
    for (const auto& refused : w.refused_models()) {
      absl::StrAppend(&out, "not sent to ", w.name(), ": ", refused, "\n");
    }
    if (w.quarantined()) absl::StrAppend(&out, w.name(), ": ", w.quarantine_reason(), "\n");
    if (w.allocation_end_unix_us() > 0) {
      const int64_t now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
      absl::StrAppend(&out, w.name(), ": allocation ends in ",
                      std::max<int64_t>(0, (w.allocation_end_unix_us() - now_us) / 1'000'000),
                      " s (sent only evaluations expected to finish before)\n");
    }
  }
  return out;
}

std::string EventLine(const v1::JobEvent& e, const v1::TrimRequest& request) {
  switch (e.kind()) {
    case v1::JobEvent::KIND_ITERATION_FINISHED: {
      const auto& r = e.record();
      std::string line = absl::StrFormat("layer %d  iter %2d  |r|/tol %9.3e ", r.layer() + 1,
                                         r.iteration(), r.residual_norm());
      for (int i = 0; i < r.residuals_size() && i < request.targets_size(); ++i) {
        absl::StrAppendFormat(&line, " %s %+.3e", TargetName(request.targets(i)), r.residuals(i));
      }
      absl::StrAppendFormat(&line, "  evals %d done, %d in flight", e.evaluations_done(),
                            e.evaluations_in_flight());
      return line;
    }
    case v1::JobEvent::KIND_WAITING:
      return "waiting: " + e.message();
    case v1::JobEvent::KIND_LAYER_FINISHED: {
      const auto& l = e.layer_summary();
      std::string line =
          absl::StrFormat("layer %d (%s, jacobian %s) %s: %s, %s (%d for Jacobians), %.2f s",
                          e.layer() + 1, l.model(), l.jacobian().empty() ? "fd" : l.jacobian(),
                          l.converged() ? "converged" : "stopped",
                          Counted(l.iterations(), "iteration", "iterations"),
                          Counted(l.evaluations(), "evaluation", "evaluations"),
                          l.jacobian_evaluations(), l.wall_seconds());
      if (const std::string w = PeriodicityWarning(e.layer(), l); !w.empty()) {
        absl::StrAppend(&line, "\n", w);
      }
      return line;
    }
    case v1::JobEvent::KIND_JOB_FINISHED:
      return absl::StrCat("job ", e.job_id(), " ",
                          StatusAndMessage(e.job().status(), e.job().message()));
    default:
      return "";
  }
}

}  // namespace rotortrim::client
