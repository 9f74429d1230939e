# dfc_replay: the transition table, rate limiter, snapshots, write-ahead log and dataset loaders (D4RL HDF5,
# OGBench npz, Minari, generic npz / hdf5). Links dfc_common, HDF5, libzip and Protobuf; never DDS.
protobuf_generate_cpp(DFC_REPLAY_PROTO_SRCS DFC_REPLAY_PROTO_HDRS snapshot.proto)

dfc_add_library(dfc_replay
  SOURCES
    dataset.cc
    # --- npy / npz / OGBench loaders ---
    datasets/npy.cc
    datasets/npz.cc
    datasets/npz_dataset.cc
    # --- HDF5 / D4RL / Minari loaders ---
    datasets/hdf5_file.cc
    datasets/hdf5_dataset.cc
    datasets/hdf5_internal.cc
    datasets/hdf5_generic.cc
    datasets/d4rl_hdf5.cc
    datasets/minari_hdf5.cc
    # --- table, rate limiter, snapshot, format dispatch ---
    dataset_stats.cc
    datasets/load.cc
    direct_io.cc
    rate_limiter.cc
    sequence_streams.cc
    snapshot.cc
    table.cc
    # --- the write-ahead log (wal.h) ---
    wal.cc
    wal_codec.cc
    wal_format.cc
    wal_recovery.cc
    ${DFC_REPLAY_PROTO_SRCS}
  DEPS
    dfc_common
    hdf5::hdf5
    PkgConfig::LIBZIP
    ZLIB::ZLIB
    protobuf::libprotobuf
    nlohmann_json::nlohmann_json
)
# The generated snapshot.pb.h lands in the build tree.
target_include_directories(dfc_replay PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)

# dfc_replay_role: the dfc-replay role (ReplayProcess: the table served over a transport::Bus).
dfc_add_library(dfc_replay_role SOURCES replay_process.cc DEPS dfc_replay)
