// trim-eval-test: trim-eval with the analytic test model besides the built-in
// ones (docs/analytic_model.md), the external solver of the tests and
// benchmarks that run the analytic model as a command. Not installed.
#include "core/check.h"
#include "worker/models/builtin_models.h"
#include "worker/testing/analytic_test_model.h"
#include "worker/trim_eval.h"

int main(int argc, char** argv) {
  rotortrim::worker::ModelRegistry models;
  ROTORTRIM_CHECK(rotortrim::worker::RegisterBuiltinModels(models).ok());
  ROTORTRIM_CHECK(rotortrim::worker::RegisterAnalyticTestModel(models).ok());
  return rotortrim::worker::TrimEvalMain(argc, argv, models);
}
