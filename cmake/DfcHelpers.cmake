# Helpers shared by every folder's CMakeLists.txt.

# Warnings and flags every dfc target gets.
function(dfc_target_defaults target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  # -Wno-(maybe-)uninitialized: GCC 12 reports false positives inside Eigen's AVX-512 packet code
  # (pmin/pmax in the vectorised tanh) once it is inlined into our loops.
  # -Wno-missing-field-initializers: options structs are built with designated initializers
  # that name only what differs from the defaults; GCC 12 warns for every field left out.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wno-maybe-uninitialized -Wno-uninitialized
                                           -Wno-missing-field-initializers)
  # -fno-math-errno: dfc never reads errno after a math call, and with it GCC keeps sqrt inside
  # vectorised loops (Adam's update was scalar vsqrtss without it: ~10 % of an FQL step).
  target_compile_options(${target} PRIVATE -fno-math-errno)
endfunction()

# dfc_isa_sources(target avx512_bf16|avx512|avx2 file...): adds a kernel set's files to target,
# compiled with its ISA's flags (common/nn/isa.h), on x86 processors only (elsewhere
# DFC_X86_KERNELS is 0 and the portable set is the only one). avx512_bf16 is avx512 plus
# AVX512_BF16, and no FMA contraction: its epilogues must round like the portable emulation's.
function(dfc_isa_sources target isa)
  if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
    return()
  endif()
  target_compile_definitions(${target} PRIVATE DFC_X86_KERNELS=1)
  if(isa STREQUAL "avx512_bf16")
    set(flags "-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mavx512bf16;-mavx2;-mfma;-ffp-contract=off")
  elseif(isa STREQUAL "avx512")
    set(flags "-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mavx2;-mfma")
  elseif(isa STREQUAL "avx2")
    set(flags "-mavx2;-mfma")
  else()
    message(FATAL_ERROR "dfc_isa_sources: unknown ISA ${isa}")
  endif()
  target_sources(${target} PRIVATE ${ARGN})
  set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "${flags}")
endfunction()

# dfc_add_library(name SOURCES a.cc b.cc DEPS lib1 lib2)
function(dfc_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  dfc_target_defaults(${name})
endfunction()

# One line per test: dfc_test(common/nn/mlp_test.cc [DEPS extra libs] [LABELS slow]).
# The test binary is named after the file (mlp_test) and registered with CTest through
# gtest_discover_tests, so every TEST shows up by name in ctest's output. LABELS go on every test
# the binary holds (`ctest -LE slow` leaves out the slow ones).
function(dfc_test source)
  cmake_parse_arguments(ARG "" "" "DEPS;LABELS" ${ARGN})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE dfc_test_support ${ARG_DEPS} GTest::gtest_main GTest::gmock)
  dfc_target_defaults(${name})
  set(labels "")
  if(ARG_LABELS)
    set(labels LABELS "${ARG_LABELS}")
  endif()
  # Every test, and each dfc it starts, keeps its run index (deploy/launcher/run_index.h) in the
  # build tree, never in the user's ~/.local/state.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${labels}
                       ENVIRONMENT "XDG_STATE_HOME=${CMAKE_BINARY_DIR}/test-xdg-state")
endfunction()

# Every target `target` reaches through its link graph (itself included), into `out`.
function(dfc_link_closure target out)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(deps ${t} INTERFACE_LINK_LIBRARIES)
    if(deps)
      list(APPEND queue ${deps})
    endif()
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(pdeps ${t} LINK_LIBRARIES)
      if(pdeps)
        list(APPEND queue ${pdeps})
      endif()
    endif()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# Fails the configure step if `target` reaches Cyclone DDS through its link graph: the learner's
# math and the nn core must stay testable and benchmarkable without a DDS stack.
function(dfc_check_no_dds target)
  dfc_link_closure(${target} reached)
  foreach(t IN LISTS reached)
    if(t MATCHES "^CycloneDDS::|^dfc_idl$|^dfc_dds$")
      message(FATAL_ERROR "${target} links ${t}: the learner and common/nn must never link DDS "
                          "(docs/architecture.md, \"Layers and library targets\"). Move the DDS "
                          "code behind an interface in common/dds.")
    endif()
  endforeach()
endfunction()

# Fails the configure step if `target` reaches a dfc_* library other than `allowed...` through
# its link graph: a layer may only depend on the layers below it (dfc_agents on dfc_common only,
# so the algorithm builds and tests without replay's HDF5 / libzip or any transport).
function(dfc_check_links_only target)
  dfc_link_closure(${target} reached)
  foreach(t IN LISTS reached)
    if(NOT t STREQUAL target AND t MATCHES "^dfc_" AND NOT t IN_LIST ARGN)
      message(FATAL_ERROR "${target} links ${t}, but may link only ${ARGN} among dfc's libraries. "
                          "Move what it needs from ${t} down a layer, or the code up one.")
    endif()
  endforeach()
endfunction()
