// trim-worker-test: trim-worker with the analytic test model besides the
// built-in ones (docs/analytic_model.md), for the service tests and the
// benchmarks (trimd --worker-binary build/bin/trim-worker-test). Not
// installed.
#include "core/check.h"
#include "worker/models/builtin_models.h"
#include "worker/testing/analytic_test_model.h"
#include "worker/worker_main.h"

int main(int argc, char** argv) {
  rotortrim::worker::ModelRegistry models;
  ROTORTRIM_CHECK(rotortrim::worker::RegisterBuiltinModels(models).ok());
  ROTORTRIM_CHECK(rotortrim::worker::RegisterAnalyticTestModel(models).ok());
  return rotortrim::worker::WorkerMain(argc, argv, models);
}
