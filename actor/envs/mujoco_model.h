// MuJoCo models built from MJCF text in memory (our models are generated, never read from asset
// files), shared read-only by every env of a task: MuJoCo's split of a const mjModel (shared by
// threads) and one mjData per env.
//
// Thread-safety: CompileMjcf and InstallMujocoHandlers may be called from any thread. A
// SharedModel is immutable after compilation and may be read concurrently.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>

#include "common/status.h"

namespace dfc::actor {

using SharedModel = std::shared_ptr<const mjModel>;

// Compiles `xml` (an MJCF document; `name` is used in errors). The error names the model and
// carries MuJoCo's compiler message.
StatusOr<SharedModel> CompileMjcf(const std::string& xml, const std::string& name);

// Silences MuJoCo's warning printer, once per process: a bad state is reported through the env's
// result (truncated) and counters (BadStateWarnings), not as text on every step. Idempotent.
void InstallMujocoHandlers();

// The bad qpos / qvel / qacc warnings MuJoCo has raised on `d` (it resets the data after each):
// an env compares the count before and after a step to see that the simulator refused it.
inline int BadStateWarnings(const mjData* d) {
  return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number +
         d->warning[mjWARN_BADQACC].number;
}

// mjData for a model, freed with mj_deleteData.
using DataPtr = std::unique_ptr<mjData, void (*)(mjData*)>;
DataPtr MakeData(const mjModel* model);

}  // namespace dfc::actor
