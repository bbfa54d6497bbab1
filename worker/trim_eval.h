// The trim-eval program, given the models it offers: trim-eval runs it with
// the built-in models (worker/trim_eval_main.cc), trim-eval-test with the
// analytic test model added (worker/testing/trim_eval_test_main.cc).
#pragma once

#include "worker/models/model.h"

namespace rotortrim::worker {

// main() of trim-eval (worker/trim_eval.cc); returns the exit status.
int TrimEvalMain(int argc, char** argv, const ModelRegistry& models);

}  // namespace rotortrim::worker
