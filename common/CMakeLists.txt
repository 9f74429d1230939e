# dfc_common: utilities every process uses and common/nn, the neural-network core.
# It links no DDS and no MuJoCo, so the learner's math builds and tests on its own.
dfc_add_library(dfc_common
  SOURCES
    nn/gemm.cc
    nn/gemm_reference.cc
  DEPS
    OpenMP::OpenMP_CXX
    Eigen3::Eigen
)
