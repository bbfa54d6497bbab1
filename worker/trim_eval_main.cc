// trim-eval: the built-in models (actuator, unsteady) behind the
// external-solver protocol (docs/external_solvers.md). The program itself:
// worker/trim_eval.cc.
#include "core/check.h"
#include "worker/models/builtin_models.h"
#include "worker/trim_eval.h"

int main(int argc, char** argv) {
  rotortrim::worker::ModelRegistry models;
  ROTORTRIM_CHECK(rotortrim::worker::RegisterBuiltinModels(models).ok());
  return rotortrim::worker::TrimEvalMain(argc, argv, models);
}
