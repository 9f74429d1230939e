# deploy/: what a user runs.
#   launcher/  dfc_launcher: the supervisor of child processes, the stop signal, the status board
#              and the monitor's view of it (used by `dfc launch` and `dfc monitor`)
#   bench/     the `dfc bench` cases (nn, step, env, replay, dds)
#   cli/       the commands, one file each (cli/dfc_main.cc lists them), and cli/command.h
# and the scripts (main-job.sh, quickstart.sh, install-deps.sh, experiments/) and DDS configs.
dfc_add_library(dfc_launcher
  SOURCES
    launcher/monitor_view.cc
    launcher/run_index.cc
    launcher/status_board.cc
    launcher/stop_signal.cc
    launcher/supervisor.cc
  DEPS
    dfc_common
    dfc_dds
)

add_executable(dfc
  cli/dfc_main.cc
  bench/bench_dds.cc
  bench/dds_actors.cc
  bench/dds_batches.cc
  bench/dds_fanout.cc
  bench/dds_latency.cc
  bench/dds_learner.cc
  bench/dds_print.cc
  bench/dds_scaffold.cc
  bench/fanout.cc
  bench/fanout_cmd.cc
  bench/bench_env.cc
  bench/bench_nn.cc
  bench/bench_replay.cc
  bench/replay_wal_cases.cc
  bench/bench_step.cc
  cli/config_flags.cc
  cli/curve_figures.cc
  cli/dataset_cmd.cc
  cli/dds_env_cmd.cc
  cli/dds_flags.cc
  cli/eval_cmd.cc
  cli/export_policy_cmd.cc
  cli/generate_cmd.cc
  cli/inspect_cmd.cc
  cli/launch_cmd.cc
  cli/launch_plan.cc
  cli/manip_generate.cc
  cli/monitor_cmd.cc
  cli/plot_cmd.cc
  cli/report_cmd.cc
  cli/report_model.cc
  cli/return_figure.cc
  cli/role_cmds.cc
  cli/security_cmd.cc
  cli/selftest_cmd.cc
  cli/tasks_cmd.cc
  cli/trace_cmd.cc
  cli/train_cmd.cc
)
target_link_libraries(dfc PRIVATE dfc_common dfc_plot dfc_dds dfc_launcher dfc_replay_role
                                  dfc_learner_role dfc_train_eval dfc_actor_role CLI11::CLI11
                                  nlohmann_json::nlohmann_json)
dfc_target_defaults(dfc)
