// `dfc bench nn`: times the nn core at the paper's sizes against the FMA peak measured in the same
// run (common/perf/nn_cases.h has the shapes). Human-readable table by default; with --json one
// JSON object per line: {"case": "mlp_fwd_bwd", "rows": 13056, "threads": 2, "seconds": ...,
// "gflops": ..., "peak_fraction": ...}, plus one {"case": "fma_peak", ...} line per thread count.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddBenchNnCommand(CLI::App& bench);

}  // namespace dfc::deploy
