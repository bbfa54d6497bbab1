#include "client/plot_azimuth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "proto/convert/wire.h"
#include "server/trim/trim_spec.h"

namespace rotortrim::client {
namespace {

// Azimuth in [0, 360) deg.
double Wrapped(double psi_deg) {
  double w = std::fmod(psi_deg, 360.0);
  if (w < 0) w += 360.0;
  return w > 360.0 - 1e-9 ? 0.0 : w;  // a step's round-off just short of a revolution
}

// (psi, loads) samples of one curve, drawn in order of azimuth.
using Samples = std::vector<std::pair<double, std::array<double, 6>>>;

void AddCurves(const Samples& samples, const std::string& name, int style, Panel* forces,
               Panel* moments) {
  Samples sorted = samples;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (int q = 0; q < 6; ++q) {
    Series s;
    s.title = absl::StrCat(name, " ", trim::kLoadNames[q]);
    s.colour = q % 3 + 1;
    s.style = style;
    for (const auto& [psi, loads] : sorted) {
      s.x.push_back(psi);
      s.y.push_back(loads[q]);
    }
    (q < 3 ? forces : moments)->series.push_back(std::move(s));
  }
}

}  // namespace

absl::StatusOr<Figure> AzimuthFigure(const EvaluationRecord& record) {
  const v1::Evaluation& e = record.evaluation;
  if (e.unsteady().histories_size() == 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "evaluation ", e.id(), " (", convert::EvaluationStatusName(e.status()), ", model ",
        e.model(),
        ") has no blade load histories: they come from layers with `model: unsteady` and "
        "`histories: true` (docs/case_file.md)"));
  }
  Figure f;
  f.title = absl::StrCat(EvaluationTitle(record), ": blade loads, last revolution");
  Panel forces;
  forces.title = "force coefficients: each blade's contribution and the rotor's sum (wind frame)";
  forces.xlabel = "blade azimuth psi (deg, 0 = aft, increasing with the rotation)";
  forces.ylabel = "force coefficient (-)";
  forces.xrange = {{0.0, 360.0}};
  forces.xtics = 45;
  Panel moments = forces;
  moments.title = "moment coefficients about the reference point (wind frame)";
  moments.ylabel = "moment coefficient (-)";

  // The rotors' sums, step by step, against their first blade's azimuth.
  std::vector<std::string> rotors;
  std::map<std::string, Samples> sums;
  for (const v1::BladeHistory& h : e.unsteady().histories()) {
    Samples blade;
    Samples& sum = sums[h.rotor()];
    if (std::find(rotors.begin(), rotors.end(), h.rotor()) == rotors.end()) {
      rotors.push_back(h.rotor());
    }
    const bool first = sum.empty();
    for (int i = 0; i < h.psi_deg_size() && i < h.loads_size(); ++i) {
      const std::array<double, 6> loads = convert::LoadsFromProto(h.loads(i));
      blade.emplace_back(Wrapped(h.psi_deg(i)), loads);
      if (first) {
        sum.emplace_back(Wrapped(h.psi_deg(i)), loads);
      } else if (static_cast<size_t>(i) < sum.size()) {
        for (int q = 0; q < 6; ++q) sum[i].second[q] += loads[q];
      }
    }
    AddCurves(blade, absl::StrCat(h.rotor(), " blade ", h.blade()), h.blade() + 1, &forces,
              &moments);
  }
  for (const std::string& rotor : rotors) {
    AddCurves(sums[rotor], absl::StrCat(rotor, " sum"), 0, &forces, &moments);
  }
  f.panels = {std::move(forces), std::move(moments)};
  return f;
}

}  // namespace rotortrim::client
