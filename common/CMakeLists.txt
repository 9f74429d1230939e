# dfc_common: utilities every process uses and common/nn, the neural-network core.
# It links no DDS and no MuJoCo, so the learner's math builds and tests on its own.
dfc_add_library(dfc_common
  SOURCES
    nn/adam.cc
    nn/gemm.cc
    nn/gemm_avx512.cc
    nn/gemm_reference.cc
    nn/mlp.cc
    perf/fma_peak.cc
    tasks/maze_maps.cc
    tasks/task_registry.cc
  DEPS
    OpenMP::OpenMP_CXX
    Eigen3::Eigen
)
# The AVX-512 kernels build with AVX-512 flags even when DFC_NATIVE=OFF; gemm.cc only calls them
# after checking the CPU at run time.
set_source_files_properties(nn/gemm_avx512.cc PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mfma")
