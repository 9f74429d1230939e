# dfc: Distributional Flow Critic, offline and offline-to-online RL as a DDS actor-learner system.
#
# One library target per top-level folder; the link graph is the architecture
# (docs/architecture.md, "Layers and library targets"):
#   dfc_common   (common/)        core utilities and common/nn, the neural-network core; no DDS, no MuJoCo
#   dfc_plot     (common/plot/)   figures (PNG, SVG, PDF) drawn with cairo; links dfc_common
#   dfc_replay   (replay/)        replay table and dataset loaders; links dfc_common
#   dfc_learner  (learner/)       agents and trainers; links dfc_common + dfc_replay, never DDS
#   dfc_actor    (actor/)         MuJoCo environments, collectors and rollouts; links dfc_common
#                                 and dfc_plot (the maze figure) only: no storage formats
#   dfc_idl      (idl/)           IDL-generated topic types; only common/dds may link it
#   dfc_dds      (common/dds/)    the Cyclone DDS transport::Bus; the only user of dfc_idl
#   dfc          (deploy/)        the user-facing binary
# dfc_check_no_dds() below fails the configure step if the learner's math ever links Cyclone DDS.
cmake_minimum_required(VERSION 3.25)
project(dfc VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release by default)" FORCE)
endif()

# No -march=native option: the build is for x86-64's baseline and the kernel sets (avx512, avx2,
# portable; common/nn/isa.h) are chosen at run time. A -march=native build measured the same as
# this one on the paper-size steps (within 1-3 %, this VM's noise), and its binary dies with
# SIGILL on an older CPU of a mixed cluster.
option(DFC_BUILD_TESTS "Build the GoogleTest suite and the Google Benchmark binaries" ON)
# A test-only transition column (common/columns.h, idl/dfc.idl): the proof that a new column is
# one line of the list plus its IDL member. Only for the separate build that
# tests/common/extra_column_check.sh makes (the transport and replay libraries and their
# round-trip tests); never for a build that runs or trains.
# The option reaches the code through a generated header (common/column_options.h, included by
# common/columns.h), not a compile flag: only the files that see the column list compile
# differently, so ccache serves the rest of that build from the main one.
option(DFC_TEST_EXTRA_COLUMN "Add the test-only column test_extra to every column list" OFF)
configure_file(common/column_options.h.in ${PROJECT_BINARY_DIR}/common/column_options.h @ONLY)

# ccache when installed (deploy/install-deps.sh installs it), with paths made relative to the
# source tree: two build directories side by side (build/ and the extra-column check's
# build-extra-column/) then share every object whose sources are the same.
if(NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(DFC_CCACHE ccache)
  if(DFC_CCACHE)
    set(dfc_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
                     ${DFC_CCACHE})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${dfc_launcher})
    set(CMAKE_C_COMPILER_LAUNCHER ${dfc_launcher})
  endif()
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(DfcHelpers)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
# libzip through pkg-config: Debian's libzip CMake config also demands its command-line tools.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# cairo draws the figures (common/plot/render.h): anti-aliased PNG, SVG and PDF from one code path.
pkg_check_modules(CAIRO IMPORTED_TARGET cairo>=1.16)
if(NOT CAIRO_FOUND)
  message(FATAL_ERROR "cairo >= 1.16 not found through pkg-config: dfc draws its figures with it. "
                      "Install it with deploy/install-deps.sh (Debian: libcairo2-dev, and "
                      "fonts-dejavu-core for the figures' font), then configure again.")
endif()
find_package(ZLIB REQUIRED)
find_package(Protobuf REQUIRED)
find_package(mujoco 2.2 REQUIRED)
find_package(CycloneDDS REQUIRED)  # CycloneDDS::ddsc and idlc_generate (keyword form)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # DDS Security: checking certificates and signed documents

add_subdirectory(common)
add_subdirectory(idl)
add_subdirectory(common/dds)  # dfc_dds: its own target, so dfc_common never links DDS
add_subdirectory(replay)
add_subdirectory(learner)
add_subdirectory(actor)
add_subdirectory(deploy)

if(DFC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()

dfc_check_no_dds(dfc_learner)
dfc_check_no_dds(dfc_common)
dfc_check_no_dds(dfc_plot)
dfc_check_no_dds(dfc_replay)
dfc_check_no_dds(dfc_actor)
dfc_check_no_dds(dfc_replay_role)
dfc_check_no_dds(dfc_learner_role)
dfc_check_no_dds(dfc_train_eval)
dfc_check_no_dds(dfc_actor_role)
dfc_check_links_only(dfc_agents dfc_common)
# Environments know no storage: the collectors return episodes, deploy/ writes the files.
dfc_check_links_only(dfc_actor dfc_common dfc_plot)
