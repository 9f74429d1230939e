# Tests mirror the source tree: tests/common/nn/mlp_test.cc tests common/nn/mlp.{h,cc}.
# A new test costs one line: dfc_test(path/to/x_test.cc [DEPS libs] [LABELS slow]).
# `slow`: the binaries that train agents to a result or run whole multi-process jobs, whose time
# grows with the host's load (ctest -j1 here, 2026-12-17: learning_test 29 s, launch_test 26 s,
# offline_pointmaze_test 15 s, multihost_test 5 s of the suite's 114 s). `ctest -LE slow` is the
# fast loop; plain `ctest` still runs everything.
include(GoogleTest)

# Linked into every test: the counting allocator (replaces malloc/new, counts only when asked)
# and the finite-difference helpers.
add_library(dfc_test_support OBJECT support/alloc_counter.cc)
target_include_directories(dfc_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dfc_test_support PUBLIC dfc_common GTest::gtest)
dfc_target_defaults(dfc_test_support)

dfc_test(support/alloc_counter_test.cc)
dfc_test(common/nn/isa_test.cc)
dfc_test(common/nn/tanh_gaussian_test.cc)
dfc_test(common/nn/gemm_test.cc)
dfc_test(common/nn/gemm_bf16_test.cc)
dfc_test(common/nn/gelu_tail_test.cc)
dfc_test(common/nn/layers_test.cc)
dfc_test(common/nn/mlp_test.cc)
dfc_test(common/nn/mlp_bf16_test.cc)
dfc_test(common/nn/strassen_test.cc)
dfc_test(common/nn/optim_test.cc)
dfc_test(common/nn/kernel_check_test.cc)

dfc_test(common/cpu_cores_test.cc)
dfc_test(common/status_test.cc)
# Atomic writes: complete, aborted, and a writer SIGKILLed between its write and its rename.
dfc_test(common/atomic_file_test.cc)
dfc_test(common/text_test.cc)
# The main DFC_CHECKs abort, naming the broken precondition.
dfc_test(common/check_death_test.cc DEPS dfc_agents dfc_replay)
dfc_test(common/tasks/task_registry_test.cc)
dfc_test(common/tasks/goal_conditioned_test.cc)
dfc_test(common/tasks/lights_out_test.cc)
# OGBench's manipulation layouts, task tables and singletask success rule.
dfc_test(common/tasks/manip_tasks_test.cc)
# The registry's cube / scene / puzzle rows: dims, steps, default tasks, datasets, refusals.
dfc_test(common/tasks/manip_registry_test.cc)
# docs/tasks.md's table is `dfc tasks --markdown`, byte for byte.
dfc_test(common/tasks/task_table_test.cc)
target_compile_definitions(task_table_test PRIVATE DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dfc_test(common/log/metrics_log_test.cc)
dfc_test(common/log/progress_test.cc)
dfc_test(common/log/csv_table_test.cc)
dfc_test(common/checkpoint/checkpoint_io_test.cc)
dfc_test(common/transport/in_process_test.cc)
# Real Cyclone DDS on loopback: the Bus contract, tags, a 3.2 MB policy, the shipped configs.
dfc_test(common/dds/dds_bus_test.cc DEPS dfc_dds)
target_compile_definitions(dds_bus_test PRIVATE DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# What a user's Cyclone config lets one host start (ParticipantCap).
dfc_test(common/dds/dds_config_test.cc DEPS dfc_dds)
# The one column list (common/columns.h) through MakeBatch, Seal / Validate and the IDL structs.
dfc_test(common/dds/columns_round_trip_test.cc DEPS dfc_dds dfc_idl)
# Each topic's QoS from its traits, against a table of what went on the wire before.
dfc_test(common/dds/topic_qos_test.cc DEPS dfc_dds dfc_idl)
dfc_test(common/plot/plot_test.cc DEPS dfc_plot)
dfc_test(common/plot/render_test.cc DEPS dfc_plot)
dfc_test(common/plot/cdf_test.cc DEPS dfc_plot)
dfc_test(common/plot/tile_test.cc DEPS dfc_plot)

dfc_test(replay/dataset_test.cc DEPS dfc_replay)
# --- replay/datasets: npy / npz / OGBench ---
dfc_test(replay/datasets/npy_test.cc DEPS dfc_replay)
dfc_test(replay/datasets/npz_test.cc DEPS dfc_replay)
dfc_test(replay/datasets/npz_dataset_test.cc DEPS dfc_replay)
# OGBench's manipulation relabel (qpos and button_states) and button_states storage.
dfc_test(replay/datasets/manip_relabel_test.cc DEPS dfc_replay)
# --- replay/datasets: HDF5 / D4RL / Minari ---
dfc_test(replay/datasets/hdf5_file_test.cc DEPS dfc_replay)
dfc_test(replay/datasets/hdf5_dataset_test.cc DEPS dfc_replay)
# --- replay: table, rate limiter, snapshot ---
dfc_test(replay/rate_limiter_test.cc DEPS dfc_replay)
dfc_test(replay/table_test.cc DEPS dfc_replay)
dfc_test(replay/snapshot_test.cc DEPS dfc_replay)
# Each replay file writer killed between its write and its rename leaves the old file.
dfc_test(replay/interrupted_write_test.cc DEPS dfc_replay)
# The write-ahead log: round trips, torn tails, mid-file damage and random damage, group fsync,
# segments; and its TransitionBatch payload.
dfc_test(replay/wal_test.cc DEPS dfc_replay)
dfc_test(replay/wal_codec_test.cc DEPS dfc_replay)
dfc_test(replay/replay_process_test.cc DEPS dfc_replay_role)
# Issue 28: the per-(actor, incarnation) sequence sets the snapshot and the acks carry.
dfc_test(replay/sequence_streams_test.cc DEPS dfc_replay)
# ... and the replay's write-ahead log: kill (no final snapshot) and restore, acks, damage.
dfc_test(replay/replay_wal_test.cc DEPS dfc_replay_role)
# ... its ack over real DDS: late joiners, a restart on the same log (integration/, seconds).
dfc_test(integration/replay_ack_dds_test.cc DEPS dfc_dds dfc_replay_role)
dfc_test(replay/dataset_stats_test.cc DEPS dfc_replay)
dfc_test(replay/datasets/load_test.cc DEPS dfc_replay)

# --- learner: configuration and presets ---
dfc_test(learner/config_test.cc DEPS dfc_learner)
dfc_test(learner/presets_test.cc DEPS dfc_learner)
dfc_test(learner/o2o_test.cc DEPS dfc_learner)
# --- learner/trainer: the training loop and its seams ---
dfc_test(learner/trainer/trainer_test.cc DEPS dfc_learner)
dfc_test(learner/trainer/eval_aggregator_test.cc DEPS dfc_learner)
dfc_test(learner/trainer/credited_batch_source_test.cc DEPS dfc_learner_role)
# The run setup both roles share, and `dfc train`'s in-process evaluation in real MuJoCo.
dfc_test(learner/trainer/training_run_test.cc DEPS dfc_train_eval)
# deploy/cli/config_flags.cc is part of the dfc binary, not a library: compiled into its test.
dfc_test(deploy/config_flags_test.cc DEPS dfc_learner CLI11::CLI11)
target_sources(config_flags_test PRIVATE ${PROJECT_SOURCE_DIR}/deploy/cli/config_flags.cc)
# deploy/cli/command.h's DFC_ASSIGN_OR_FAIL (header only).
dfc_test(deploy/command_test.cc DEPS dfc_common CLI11::CLI11)
# What `dfc report` concludes from a run's files (deploy/cli/report_model.cc, part of the binary).
dfc_test(deploy/report_model_test.cc DEPS dfc_learner nlohmann_json::nlohmann_json)
target_sources(report_model_test PRIVATE ${PROJECT_SOURCE_DIR}/deploy/cli/report_model.cc)
# The figures `dfc report`, `dfc inspect --plot` and `dfc plot curves` draw (part of the binary).
dfc_test(deploy/figures_test.cc DEPS dfc_plot)
target_sources(figures_test PRIVATE ${PROJECT_SOURCE_DIR}/deploy/cli/return_figure.cc
                                    ${PROJECT_SOURCE_DIR}/deploy/cli/curve_figures.cc)
# --- deploy/launcher: the supervisor and the status board ---
dfc_test(deploy/launcher/supervisor_test.cc DEPS dfc_launcher)
dfc_test(deploy/launcher/status_board_test.cc DEPS dfc_launcher)
dfc_test(deploy/launcher/monitor_view_test.cc DEPS dfc_launcher nlohmann_json::nlohmann_json)
dfc_test(deploy/launcher/run_index_test.cc DEPS dfc_launcher nlohmann_json::nlohmann_json)
# What `dfc launch` starts (deploy/cli/launch_plan.cc, part of the binary), without starting it.
dfc_test(deploy/launch_plan_test.cc DEPS dfc_learner dfc_dds CLI11::CLI11)
target_sources(launch_plan_test PRIVATE ${PROJECT_SOURCE_DIR}/deploy/cli/launch_plan.cc
                                        ${PROJECT_SOURCE_DIR}/deploy/cli/dds_flags.cc
                                        ${PROJECT_SOURCE_DIR}/deploy/cli/config_flags.cc)
# --dds-multicast: the config fragment, the refusal without a config, the flag through launch.
dfc_test(deploy/multicast_flag_test.cc DEPS dfc_learner dfc_dds CLI11::CLI11)
target_sources(multicast_flag_test PRIVATE ${PROJECT_SOURCE_DIR}/deploy/cli/launch_plan.cc
                                           ${PROJECT_SOURCE_DIR}/deploy/cli/dds_flags.cc
                                           ${PROJECT_SOURCE_DIR}/deploy/cli/config_flags.cc)

dfc_test(learner/agents/losses_test.cc DEPS dfc_agents)
dfc_test(learner/agents/sac_test.cc DEPS dfc_agents)
dfc_test(learner/agents/agents_grad_test.cc DEPS dfc_agents)
dfc_test(learner/agents/agents_test.cc DEPS dfc_agents)
# The one agent list: MakeAgent, Validate and dfc trace (WriteStepTrace) made from it.
dfc_test(learner/agents/agent_registry_test.cc DEPS dfc_learner)
dfc_test(learner/agents/learning_test.cc DEPS dfc_learner LABELS slow)
dfc_test(learner/agents/ablations_test.cc DEPS dfc_agents)
dfc_test(learner/agents/failed_step_test.cc DEPS dfc_agents)
# agent.matmul_precision: which workspaces take it, and DFC's Bellman samples in bf16 vs fp32.
dfc_test(learner/agents/matmul_precision_test.cc DEPS dfc_agents)

# --- actor: environments, experts, policy, rollouts ---
dfc_test(actor/envs/point_maze_env_test.cc DEPS dfc_actor)
dfc_test(actor/envs/ant_env_test.cc DEPS dfc_actor)
dfc_test(actor/envs/manip_robot_test.cc DEPS dfc_actor)
dfc_test(actor/envs/cube_env_test.cc DEPS dfc_actor)
# Buttons, drawer, window and their mechanics in a world without the robot.
dfc_test(actor/envs/manip_objects_test.cc DEPS dfc_actor)
# The scene and puzzle envs with the robot.
dfc_test(actor/envs/scene_puzzle_env_test.cc DEPS dfc_actor)
dfc_test(actor/gaussian_policy_test.cc DEPS dfc_actor)
dfc_test(actor/policy_file_test.cc DEPS dfc_actor)
dfc_test(actor/experts/maze_collector_test.cc DEPS dfc_actor dfc_replay)
dfc_test(actor/experts/ant_maze_collector_test.cc DEPS dfc_actor dfc_replay)
dfc_test(actor/experts/walker_test.cc DEPS dfc_actor)
dfc_test(actor/experts/d4rl_ant_collector_test.cc DEPS dfc_actor dfc_replay)
dfc_test(actor/experts/d4rl_waypoints_test.cc DEPS dfc_actor)
# The manipulation oracles on synthetic privileged states (no MuJoCo).
dfc_test(actor/experts/manip_plan_test.cc DEPS dfc_actor)
dfc_test(actor/experts/manip_markov_oracle_test.cc DEPS dfc_actor)
# The collector on the real arm: walls, moved / lifted cubes, clip, noise, the stale-info quirk,
# threads.
dfc_test(actor/experts/manip_collector_test.cc DEPS dfc_actor)
# Every task1..5 goal reached by a scripted solver of oracle pieces, in task mode (minutes).
dfc_test(actor/experts/manip_solver_test.cc DEPS dfc_actor LABELS slow)
dfc_test(actor/maze_figure_test.cc DEPS dfc_actor)
dfc_test(actor/rollout_test.cc DEPS dfc_actor dfc_learner)
dfc_test(actor/return_truth_test.cc DEPS dfc_actor)
dfc_test(actor/reset_rollouts_test.cc DEPS dfc_actor)
dfc_test(actor/offline_pointmaze_test.cc DEPS dfc_actor dfc_learner LABELS slow)
dfc_test(actor/actor_seeds_test.cc)
dfc_test(actor/actor_process_test.cc DEPS dfc_actor_role)
dfc_test(actor/actor_resend_test.cc DEPS dfc_actor_role)
dfc_test(actor/resend_buffer_test.cc DEPS dfc_actor_role)
dfc_test(actor/actor_replay_restart_test.cc DEPS dfc_actor_role dfc_replay_role)
dfc_test(learner/learner_process_test.cc DEPS dfc_actor_role dfc_learner_role dfc_replay_role)

dfc_test(deploy/dfc_cli_test.cc DEPS dfc_replay dfc_plot nlohmann_json::nlohmann_json)
target_compile_definitions(dfc_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(dfc_cli_test dfc)
dfc_test(deploy/actor_cli_test.cc DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(actor_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(actor_cli_test dfc)
# `dfc dataset generate` for cube / scene / puzzle: train + -val, threads, `dataset info`.
dfc_test(deploy/manip_cli_test.cc DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(manip_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(manip_cli_test dfc)
# `dfc inspect --start-seed --action policy --rollouts` on a tiny cube-single DFC checkpoint.
dfc_test(deploy/inspect_rollouts_cli_test.cc DEPS dfc_common nlohmann_json::nlohmann_json)
target_compile_definitions(inspect_rollouts_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(inspect_rollouts_cli_test dfc)
# `dfc monitor` against statuses this test publishes over loopback DDS.
dfc_test(deploy/monitor_cli_test.cc DEPS dfc_dds nlohmann_json::nlohmann_json)
target_compile_definitions(monitor_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(monitor_cli_test dfc)
# DDS Security: dfc security init/check, secured buses over loopback (roles, outsiders, access
# control, a raw capture of lo when root), and bad files named.
dfc_test(deploy/security_test.cc DEPS dfc_dds)
target_compile_definitions(security_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(security_test dfc)
# The ant through dataset info, train, eval (OGBench and D4RL semantics) and launch.
dfc_test(deploy/ant_cli_test.cc DEPS dfc_actor dfc_replay nlohmann_json::nlohmann_json)
# Every task registry row's claims (load a fixture, step the env, generate a tiny dataset).
dfc_test(deploy/task_registry_walk_test.cc DEPS dfc_actor dfc_replay)
target_compile_definitions(task_registry_walk_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(task_registry_walk_test dfc)
target_compile_definitions(ant_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(ant_cli_test dfc)
# SAC online from scratch through `dfc launch`, `dfc export-policy` and `dfc eval --policy`.
dfc_test(deploy/sac_cli_test.cc DEPS nlohmann_json::nlohmann_json LABELS slow)
target_compile_definitions(sac_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(sac_cli_test dfc)
# `dfc bench dds` at tiny sizes: a replay process and actor processes over loopback DDS.
dfc_test(deploy/bench_dds_cli_test.cc DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(bench_dds_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(bench_dds_cli_test dfc)
# The policy writer never waits on a stopped reader: 8 `dfc bench dds-reader` processes, one
# stopped, over loopback DDS (deploy/bench/fanout.cc is part of the binary: compiled in).
dfc_test(deploy/fanout_stalled_reader_test.cc DEPS dfc_dds dfc_launcher)
target_sources(fanout_stalled_reader_test PRIVATE ${PROJECT_SOURCE_DIR}/deploy/bench/fanout.cc)
target_compile_definitions(fanout_stalled_reader_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(fanout_stalled_reader_test dfc)
# `dfc bench dds --cases fanout` at 1 and 3 readers, and launch refusing --dds-multicast alone.
dfc_test(deploy/bench_fanout_cli_test.cc DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(bench_fanout_cli_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(bench_fanout_cli_test dfc)

# Multi-process runs over Cyclone DDS on loopback (each test its own domain and tag).
dfc_test(integration/launch_test.cc LABELS slow)
target_compile_definitions(launch_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(launch_test dfc)
# FQL at cpu-small on generated cube-single data, offline then online with 2 arm actors.
# Nothing lost on kill -9: the replay SIGKILLed 5 times online (one just after a group fsync), an
# actor SIGKILLed mid-episode; the replay's final snapshot against the actors' sent logs.
dfc_test(integration/nothing_lost_test.cc DEPS dfc_dds dfc_replay LABELS slow)
target_compile_definitions(nothing_lost_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(nothing_lost_test dfc)
dfc_test(integration/manip_launch_test.cc LABELS slow)
target_compile_definitions(manip_launch_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(manip_launch_test dfc)
# A secured run (dfc launch --security) trains; dfc monitor sees it with the certificates and not
# without; an intruder's transitions change nothing (and are rejected by the unsecured control).
dfc_test(integration/secure_launch_test.cc DEPS dfc_dds nlohmann_json::nlohmann_json LABELS slow)
target_compile_definitions(secure_launch_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(secure_launch_test dfc)
# The same over two network namespaces joined by a veth pair, with the cluster config (needs root
# and iproute2; skips otherwise).
dfc_test(integration/multihost_test.cc LABELS slow)
target_compile_definitions(multihost_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>"
                                                  DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(multihost_test dfc)
# The multicast option: a policy writer and 3 readers in 4 namespaces on a bridge; the writer's
# tx_bytes show one copy per update with --dds-multicast, one per reader without (root + iproute2;
# skips otherwise).
dfc_test(integration/fanout_multicast_test.cc DEPS nlohmann_json::nlohmann_json LABELS slow)
target_compile_definitions(fanout_multicast_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>"
                                                         DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(fanout_multicast_test dfc)
dfc_test(integration/dds_roles_test.cc DEPS dfc_dds dfc_actor_role dfc_replay_role)
# Issue 28: the per-host participant limit refused, and actors failing alike given up (fast).
dfc_test(integration/launch_limits_test.cc)
target_compile_definitions(launch_limits_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>"
                                                      DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(launch_limits_test dfc)
# 64 actors on one host: all join and insert, the launcher reports 64/64 (minutes on 2 cores).
dfc_test(integration/many_actors_test.cc DEPS dfc_dds LABELS slow)
target_compile_definitions(many_actors_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>")
add_dependencies(many_actors_test dfc)
# 4 network namespaces x 16 actors and a fifth with replay and learner, over a bridge (needs root
# and iproute2; skips otherwise).
dfc_test(integration/namespaces_scale_test.cc DEPS dfc_replay LABELS slow)
target_compile_definitions(namespaces_scale_test PRIVATE DFC_BINARY="$<TARGET_FILE:dfc>"
                                                         DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(namespaces_scale_test dfc)

# Interop with the reference writers (numpy, h5py). Debian's python3 on purpose: install-deps.sh
# installs python3-numpy / python3-h5py for it, whatever other python3 comes first on PATH.
add_test(NAME Interop.ReferenceWriters
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/reference_writers_test.py
                 $<TARGET_FILE:dfc>)
set_tests_properties(Interop.ReferenceWriters PROPERTIES TIMEOUT 300)

add_subdirectory(bench)

# clang's -Wthread-safety over the lock-annotated classes (common/thread_annotations.h), with a
# control that must be refused.
add_test(NAME ThreadSafety.AnnotatedClassesPassClangsAnalysis
         COMMAND ${PROJECT_SOURCE_DIR}/tests/common/thread_safety_check.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR})

# The test-only column (DFC_TEST_EXTRA_COLUMN, common/columns.h): a build of its own, beside this
# one (BUILD-extra-column, at the same depth so that ccache, CMakeLists.txt, serves every object
# that does not see the column list), of the transport and replay libraries and their round-trip
# tests with the column added by its one line and IDL member, then those tests. Labelled slow, so
# `ctest -LE slow` leaves it out and CI runs it.
if(NOT DFC_TEST_EXTRA_COLUMN)
  add_test(NAME ExtraColumn.TransportAndReplayRoundTripATestOnlyColumn
           COMMAND ${PROJECT_SOURCE_DIR}/tests/common/extra_column_check.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}-extra-column)
  set_tests_properties(ExtraColumn.TransportAndReplayRoundTripATestOnlyColumn
                       PROPERTIES LABELS slow TIMEOUT 3600)
endif()

# The default (portable) build holds AVX / AVX-512 code only inside the dispatched kernel sets
# (common/nn/isa.h): the binary runs on any x86-64 host. The probe, an -mavx2 function with a
# baseline name, must be refused, so the check can fail.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  add_test(NAME IsaCheck.DfcHasNoAvxOutsideTheKernelSets
           COMMAND ${PROJECT_SOURCE_DIR}/tests/deploy/isa_check.sh $<TARGET_FILE:dfc>)
  add_executable(isa_check_probe deploy/isa_check_probe.cc)
  target_compile_options(isa_check_probe PRIVATE -O3 -mavx2)
  add_test(NAME IsaCheck.RefusesAnAvx2FunctionWithABaselineName
           COMMAND ${PROJECT_SOURCE_DIR}/tests/deploy/isa_check.sh $<TARGET_FILE:isa_check_probe>)
  set_tests_properties(IsaCheck.RefusesAnAvx2FunctionWithABaselineName PROPERTIES
                       PASS_REGULAR_EXPRESSION "AVX code in ScaleRow")
  # The same binary run under qemu-user's emulated CPUs, whatever this host has: Haswell (AVX2 only)
  # picks avx2, qemu64 (neither AVX2 nor FMA) picks portable, and both pass `dfc selftest kernels`
  # and refuse a set they lack. The probe (AVX2 + FMA code) is the control: SIGILL under qemu64.
  # qemu-x86_64 comes from deploy/install-deps.sh (Debian's qemu-user); without it the test fails.
  add_executable(avx2_fma_probe deploy/avx2_fma_probe.cc)
  target_compile_options(avx2_fma_probe PRIVATE -mavx2 -mfma)
  add_test(NAME IsaQemu.DfcPicksAvx2OnHaswellAndPortableOnQemu64
           COMMAND ${PROJECT_SOURCE_DIR}/tests/deploy/qemu_kernels_test.sh $<TARGET_FILE:dfc>
                   $<TARGET_FILE:avx2_fma_probe>)
  set_tests_properties(IsaQemu.DfcPicksAvx2OnHaswellAndPortableOnQemu64 PROPERTIES TIMEOUT 120)
endif()

# --- the independent PyTorch reference (tests/reference/README.md): one traced step of each agent
# recomputed with autograd. Each case writes its RunConfig text, `dfc trace --config` traces it,
# and the reference reads the step's hyperparameters from that same text (protobuf's parser and
# the RunConfig module protoc makes below), never from what dfc says it used: a setting lost on
# its way from the config to a network fails here. Every case sets discount, target_tau,
# huber_kappa, alpha, flow_steps (K), num_return_samples (M) and the three learning rates to
# non-default values that differ from each other within the case and from every other case's, so
# that neither a constant left at its default nor a value reaching the wrong network passes.
# Small networks, so the fast tier keeps them. ---
set(DFC_REFERENCE_PROTO_DIR ${CMAKE_CURRENT_BINARY_DIR}/reference/proto)
add_custom_command(
  OUTPUT ${DFC_REFERENCE_PROTO_DIR}/learner/config_pb2.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DFC_REFERENCE_PROTO_DIR}
  COMMAND protobuf::protoc --python_out=${DFC_REFERENCE_PROTO_DIR} -I ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/learner/config.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/learner/config.proto
  COMMENT "RunConfig's Python module for the step reference")
add_custom_target(step_reference_config_py ALL
                  DEPENDS ${DFC_REFERENCE_PROTO_DIR}/learner/config_pb2.py)

# dfc_step_reference(NAME TRACE_FLAGS FIELDS discount tau kappa alpha K M actor_lr critic_lr
#                    flow_critic_lr): FIELDS are the case's other AgentConfig fields (text format).
function(dfc_step_reference name trace_flags fields discount tau kappa alpha k m actor_lr critic_lr
         flow_critic_lr)
  set(config "agent { ${fields} hidden_dims: 32 hidden_dims: 32 batch_size: 16 discount: ${discount}\
 target_tau: ${tau} huber_kappa: ${kappa} alpha: ${alpha} flow_steps: ${k}\
 num_return_samples: ${m} actor_lr: ${actor_lr} critic_lr: ${critic_lr}\
 flow_critic_lr: ${flow_critic_lr} }")
  add_test(NAME StepReference.${name}
           COMMAND ${PROJECT_SOURCE_DIR}/tests/reference/run_step_reference.sh $<TARGET_FILE:dfc>
                   ${DFC_REFERENCE_PROTO_DIR} ${CMAKE_CURRENT_BINARY_DIR}/reference ${name}
                   ${config} --obs-dim 5 --action-dim 2 ${trace_flags})
endfunction()
#                  name                   flags    other fields                          gamma tau  kappa alpha K M  actor   critic  flow
dfc_step_reference(fql                    ""       "agent: 'fql'"                        0.950 0.011 0.35 1.5  2 17 4.0e-4 1.5e-4 6.0e-5)
dfc_step_reference(fql_min_normalized     ""       "agent: 'fql' q_agg: 'min' normalize_q_loss: true"
                                                                                         0.953 0.014 0.45 1.9  3 16 4.1e-4 1.6e-4 6.3e-5)
dfc_step_reference(fql_double             --double "agent: 'fql'"                        0.956 0.017 0.55 2.3  4 15 4.2e-4 1.7e-4 6.6e-5)
dfc_step_reference(dfc_noise              ""       "agent: 'dfc'"                        0.959 0.020 0.65 2.7  5 14 4.3e-4 1.8e-4 6.9e-5)
dfc_step_reference(dfc_quantile_head      ""       "agent: 'dfc' main_critic: 'quantile_head'"
                                                                                         0.962 0.023 0.75 3.1  6 13 4.4e-4 1.9e-4 7.2e-5)
dfc_step_reference(dfc_normalized_one_tau ""       "agent: 'dfc' normalize_q_loss: true tau_per_sample: false"
                                                                                         0.965 0.026 0.85 3.5  7 12 4.5e-4 2.0e-4 7.5e-5)
dfc_step_reference(dfc_double             --double "agent: 'dfc'"                        0.968 0.029 0.95 3.9  8 11 4.6e-4 2.1e-4 7.8e-5)
dfc_step_reference(fc                     ""       "agent: 'fc'"                         0.971 0.032 1.05 4.3  9 10 4.7e-4 2.2e-4 8.1e-5)
dfc_step_reference(fc_normalized          ""       "agent: 'fc' normalize_q_loss: true"  0.974 0.035 1.15 4.7 11  9 4.8e-4 2.3e-4 8.4e-5)
dfc_step_reference(fc_double              --double "agent: 'fc'"                         0.977 0.038 1.25 5.1 12  8 4.9e-4 2.4e-4 8.7e-5)
dfc_step_reference(dc_noise               ""       "agent: 'dc'"                         0.980 0.041 1.35 5.5 13  7 5.0e-4 2.5e-4 9.0e-5)
dfc_step_reference(dc_quantile_head       ""       "agent: 'dc' main_critic: 'quantile_head'"
                                                                                         0.983 0.044 1.45 5.9 14  6 5.1e-4 2.6e-4 9.3e-5)
dfc_step_reference(dc_double              --double "agent: 'dc'"                         0.986 0.047 1.55 6.3 15  5 5.2e-4 2.7e-4 9.6e-5)
