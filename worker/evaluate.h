// Worker-side adapter: turns an Assignment from the coordinator into a call
// of the model its layer names, looked up in the worker's model registry, and
// the model's answer into an EvaluationResult. Every MPI rank calls it with
// the same assignment; `partition` says which share of the elements this rank
// computes and how shares are summed.
#pragma once

#include <functional>

#include "rotortrim/v1/trim.pb.h"
#include "worker/aero/actuator_model.h"  // aero::Partition
#include "worker/aero/rotor_case.h"
#include "worker/models/model.h"

namespace rotortrim::worker {

// Never throws; a bad assignment, a model the registry lacks or a model
// failure is an EvaluationResult with ok = false and the message. Identical
// on every rank for the same input. `cancelled` (may be empty) is polled by
// models that can stop early.
v1::EvaluationResult Evaluate(const ModelRegistry& models, const v1::Assignment& assignment,
                              const aero::Partition& partition,
                              const std::function<bool()>& cancelled = {});

}  // namespace rotortrim::worker
