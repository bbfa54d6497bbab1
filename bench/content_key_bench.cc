// The cost of an evaluation's content key on trimd's dispatch path
// (docs/performance.md, "Content keys"): the whole key (copies, the
// catalogue-driven clearing of the layer's Newton settings by protobuf
// reflection, deterministic serialization, SHA-256), and the clearing alone,
// for an unsteady layer with every setting written out as trimd stores it.
//   build/bin/content_key_bench
#include <benchmark/benchmark.h>

#include "core/layer_settings.h"
#include "proto/convert/case_convert.h"
#include "proto/convert/layer_fields.h"
#include "server/store/content_key.h"
#include "tests/integration/small_case.h"

using namespace rotortrim;

namespace {

v1::TrimRequest Request() {
  v1::TrimRequest req;
  testing::FillSmallCase(req.mutable_case_(), "bench", 0.2);
  for (const char* name : {"main.theta0", "main.theta1c", "main.theta1s"}) {
    v1::ControlSpec* s = req.add_controls();
    s->set_name(name);
    s->set_init_deg(5.0);
  }
  req.add_layers()->set_model("unsteady");
  return convert::WithModelDefaults(req);  // as trimd stores it
}

google::protobuf::RepeatedPtrField<v1::ControlValue> Controls() {
  google::protobuf::RepeatedPtrField<v1::ControlValue> out;
  for (auto [name, deg] : {std::pair{"main.theta0", 8.1},
                           {"main.theta1c", -1.2},
                           {"main.theta1s", 2.3},
                           {"main.shaft", 4.0}}) {
    v1::ControlValue* c = out.Add();
    c->set_name(name);
    c->set_value_deg(deg);
  }
  return out;
}

void BM_ContentKey(benchmark::State& state) {
  const v1::TrimRequest req = Request();
  const auto controls = Controls();
  for (auto _ : state) {
    benchmark::DoNotOptimize(store::ContentKey(req.case_(), req.layers(0), controls));
  }
}
BENCHMARK(BM_ContentKey);

void BM_ClearNewtonSettings(benchmark::State& state) {
  const v1::TrimRequest req = Request();
  for (auto _ : state) {
    v1::Layer model = req.layers(0);
    for (const core::LayerSetting* setting : core::kLayerSettings) {
      if (setting->role == core::SettingRole::kNewton) convert::ClearLayerSetting(&model, *setting);
    }
    benchmark::DoNotOptimize(model);
  }
}
BENCHMARK(BM_ClearNewtonSettings);

void BM_CopyLayer(benchmark::State& state) {  // the copy the clearing starts from
  const v1::TrimRequest req = Request();
  for (auto _ : state) {
    v1::Layer model = req.layers(0);
    benchmark::DoNotOptimize(model);
  }
}
BENCHMARK(BM_CopyLayer);

}  // namespace

BENCHMARK_MAIN();
