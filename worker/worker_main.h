// The trim-worker program, given the models it computes and offers in its
// hello. trim-worker runs it with the built-in models (worker/main.cc),
// trim-worker-test with the analytic test model added
// (worker/testing/trim_worker_test_main.cc).
#pragma once

#include "worker/models/model.h"

namespace rotortrim::worker {

// main() of trim-worker: MPI_Init_thread, flags, the coordinator session on
// rank 0 and the evaluation loop on the others; returns the exit status.
int WorkerMain(int argc, char** argv, const ModelRegistry& models);

}  // namespace rotortrim::worker
