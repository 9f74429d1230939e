# dfc_common: utilities every process uses and common/nn, the neural-network core.
# It links no DDS and no MuJoCo, so the learner's math builds and tests on its own.

# APPEND_PATH off: protoc runs with -I common/, so checkpoint.pb.{h,cc} land in
# <build>/common/checkpoint/ and include each other as "checkpoint/checkpoint.pb.h".
set(PROTOBUF_GENERATE_CPP_APPEND_PATH FALSE)
protobuf_generate_cpp(DFC_COMMON_PROTO_SRCS DFC_COMMON_PROTO_HDRS checkpoint/checkpoint.proto)

dfc_add_library(dfc_common
  SOURCES
    atomic_file.cc
    checkpoint/checkpoint_io.cc
    episodes.cc
    log/csv_table.cc
    log/metrics_log.cc
    log/progress.cc
    nn/adam.cc
    nn/elementwise.cc
    nn/elementwise_portable.cc
    nn/gemm.cc
    nn/gemm_bf16.cc
    nn/gemm_bf16_emulated.cc
    nn/gemm_portable.cc
    nn/gemm_reference.cc
    nn/gelu_tail.cc
    nn/gelu_tail_portable.cc
    nn/isa.cc
    nn/kernel_check.cc
    nn/matmul_precision.cc
    nn/precision_notice.cc
    nn/mlp.cc
    nn/mlp_bf16.cc
    nn/mlp_euler.cc
    nn/mlp_euler_bf16.cc
    nn/mlp_euler_strassen.cc
    nn/strassen.cc
    perf/bf16_peak.cc
    perf/fma_peak.cc
    tasks/goal_conditioned.cc
    tasks/lights_out.cc
    tasks/manip_tasks.cc
    tasks/maze_maps.cc
    tasks/task_registry.cc
    tasks/task_table.cc
    text.cc
    transport/in_process.cc
    transport/messages.cc
    ${DFC_COMMON_PROTO_SRCS}
  DEPS
    OpenMP::OpenMP_CXX
    Eigen3::Eigen
    ZLIB::ZLIB
    protobuf::libprotobuf
    nlohmann_json::nlohmann_json
)
# Users include "common/checkpoint/checkpoint.pb.h" (the build tree's root); the generated .pb.cc
# includes "checkpoint/checkpoint.pb.h" (the build tree's common/).
target_include_directories(dfc_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..
                                      PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# The kernel sets' files (common/nn/isa.h): each is compiled for its ISA whatever the build's own
# flags, and nothing calls into one before the CPU has been checked. Only these files may hold
# AVX2 / AVX-512 code in the default (portable) build: tests/deploy/isa_check.sh checks the binary.
# On other processors (ARM) they are left out and the portable set is the only one.
dfc_isa_sources(dfc_common avx512 nn/elementwise_avx512.cc nn/gemm_avx512.cc
                nn/gelu_tail_avx512.cc)
dfc_isa_sources(dfc_common avx512_bf16 nn/gemm_bf16_avx512.cc)
dfc_isa_sources(dfc_common avx2 nn/elementwise_avx2.cc nn/gemm_avx2.cc nn/gelu_tail_avx2.cc)

# dfc_plot: the figures (common/plot), drawn with cairo. A library of its own, with cairo linked
# privately, so cairo's include flags reach only these files: nothing else recompiles for them.
dfc_add_library(dfc_plot
  SOURCES
    plot/canvas.cc
    plot/cdf.cc
    plot/color.cc
    plot/figure.cc
    plot/image.cc
    plot/render.cc
    plot/text.cc
    plot/tile.cc
    plot/ticks.cc
  DEPS
    dfc_common
)
target_link_libraries(dfc_plot PRIVATE PkgConfig::CAIRO)
