// The fallback notice of matmul_precision (matmul_precision.h): a process that asks for
// bf16_inference where the active kernel set has no bf16 dot products runs fp32, and says so
// once, naming the set and the fix. Every place that builds a bf16-requesting workspace (the
// learner's agent, an actor's policy, `dfc eval`, the benches) asks for the notice; only the first
// call of the process that falls back gets the text, the others get nothing, so the log holds
// one line however many networks a process builds.
//
// Thread-safety: any thread; the once-ness is one atomic exchange.
#pragma once

#include <optional>
#include <string>

#include "common/nn/matmul_precision.h"

namespace dfc::nn {

// The fallback line for `requested`, the first time in this process that it falls back to fp32;
// nullopt when it does not fall back (fp32 requested, or bf16 available) or the line was given.
std::optional<std::string> TakePrecisionFallbackNotice(MatmulPrecision requested);

// The line itself, whether or not it was given (for tests and --help texts).
std::string PrecisionFallbackText();

}  // namespace dfc::nn
