// trim-worker: an MPI solver job offering the built-in models (actuator,
// unsteady; worker/models/builtin_models.h).
//   mpirun -np K trim-worker --coordinator HOST:PORT [--name NAME]
//                            [--external NAME=COMMAND ...] [--idle-exit SECONDS]
//                            [--drain-hand-back]
// The program itself: worker/worker_main.h.
#include "core/check.h"
#include "worker/models/builtin_models.h"
#include "worker/worker_main.h"

int main(int argc, char** argv) {
  rotortrim::worker::ModelRegistry models;
  ROTORTRIM_CHECK(rotortrim::worker::RegisterBuiltinModels(models).ok());
  return rotortrim::worker::WorkerMain(argc, argv, models);
}
