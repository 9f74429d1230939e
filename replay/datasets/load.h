// LoadDataset / SaveDataset: one entry point for every dataset file dfc reads or writes, chosen by
// content (not by extension) on load and by extension on save.
//
//   a directory                      -> Minari (data/main_data.hdf5 + data/metadata.json)
//   HDF5 signature "\x89HDF\r\n\x1a\n" -> D4RL, generic or Minari HDF5
//   (replay/datasets/hdf5_dataset.h) zip "PK\x03\x04" / "PK\x05\x06"  -> OGBench or generic npz
//   (replay/datasets/npz_dataset.h) "DFCSNAP1"                       -> a dfc snapshot
//   (replay/snapshot.h)
//
// With an env name, the file is checked against the task's dims and, for OGBench, relabelled with
// its success rule; the error names the file, what was found and what the env expects.
#pragma once

#include <string>

#include "common/status.h"
#include "replay/dataset.h"

namespace dfc::replay {

StatusOr<Dataset> LoadDataset(const std::string& path, const std::string& env_name = "");

// By extension: .npz (compressed generic npz), .hdf5 / .h5 (generic HDF5), .dfcsnap (snapshot).
Status SaveDataset(const Dataset& dataset, const std::string& path);

// The extensions SaveDataset accepts, for help texts.
const char* SaveExtensionsHelp();

}  // namespace dfc::replay
