// The numerics a checkpoint records (common/checkpoint/checkpoint.proto: the matmul precision
// requested, the one that ran and the kernel set), and the warning when a run restored from it
// (--resume, --init-from) would run another set or precision here: with bf16_inference the
// numbers depend on the CPU, so a resumed run on another host continues with other numerics, and
// the log says so naming both. Never an error: the state restores exactly either way.
//
// Stateless functions; any thread.
#pragma once

#include <optional>
#include <string>

#include "common/checkpoint/checkpoint.pb.h"
#include "common/nn/matmul_precision.h"

namespace dfc::learner {

// Stamps `requested`, EffectivePrecision(requested) and the active kernel set into ckpt.
void RecordNumerics(nn::MatmulPrecision requested, checkpoint::Checkpoint* ckpt);

// "<kernel set> / <effective precision>" as recorded ("unrecorded set / fp32" for a checkpoint
// from before bf16, which ran fp32).
std::string RecordedNumerics(const checkpoint::Checkpoint& ckpt);

// The warning when what would run here for `requested` (kernel set and effective precision)
// differs from what the checkpoint ran; nullopt when they agree. A checkpoint from before bf16
// records no set: only its precision (fp32) is compared. `what` names the restore ("--resume
// RUN", "--init-from FILE").
std::optional<std::string> NumericsMismatch(const checkpoint::Checkpoint& ckpt,
                                            nn::MatmulPrecision requested, const std::string& what);

}  // namespace dfc::learner
