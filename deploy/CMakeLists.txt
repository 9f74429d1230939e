# The user-facing binary: `dfc <command> ...` (deploy/dfc_main.cc lists the commands).
add_executable(dfc
  dfc_main.cc
  bench_dds.cc
  bench_env.cc
  bench_nn.cc
  bench_replay.cc
  bench_step.cc
  curve_figures.cc
  config_flags.cc
  dataset_cmd.cc
  dds_flags.cc
  eval_cmd.cc
  generate_cmd.cc
  inspect_cmd.cc
  launch_cmd.cc
  monitor_cmd.cc
  monitor_view.cc
  plot_cmd.cc
  report_cmd.cc
  role_cmds.cc
  status_board.cc
  stop_signal.cc
  supervisor.cc
  train_cmd.cc
)
target_link_libraries(dfc PRIVATE dfc_common dfc_dds dfc_replay dfc_learner dfc_actor CLI11::CLI11 nlohmann_json::nlohmann_json)
dfc_target_defaults(dfc)
