#include "replay/datasets/hdf5_dataset.h"

#include "replay/datasets/hdf5_internal.h"

namespace dfc::replay {

// The layout is told apart by its keys: Minari's episode groups, the generic layout's
// next_observations and rewards, else D4RL.
StatusOr<Dataset> LoadHdf5Dataset(const std::string& path, const tasks::TaskInfo* task,
                                  MinariLoadInfo* minari_info) {
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::OpenReadOnly(path));
  if (hdf5_detail::LooksLikeMinari(file)) {
    DFC_ASSIGN_OR_RETURN(auto d, hdf5_detail::LoadMinariFile(file, minari_info));
    DFC_RETURN_IF_ERROR(hdf5_detail::CheckTaskDims(
        path, "episode_*/observations", "episode_*/actions", d.obs_dim, d.action_dim, task));
    return d;
  }
  DFC_ASSIGN_OR_RETURN(auto entries, file.ListDatasets());
  if (hdf5_detail::Has(entries, "next_observations") && hdf5_detail::Has(entries, "rewards")) {
    return hdf5_detail::LoadGeneric(file, entries, task);
  }
  return hdf5_detail::LoadD4rl(file, entries, task);
}

}  // namespace dfc::replay
