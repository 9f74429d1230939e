# dfc_learner: what turns the agents (agents/, their own target dfc_agents) into runs — the
# config schema and presets, agent options and checkpoints, the training loop (Trainer) and the
# learner role. Links dfc_agents, dfc_common and dfc_replay, never DDS (checked at configure time
# by dfc_check_no_dds).
add_subdirectory(agents)

protobuf_generate_cpp(DFC_LEARNER_PROTO_SRCS DFC_LEARNER_PROTO_HDRS config.proto)

dfc_add_library(dfc_learner
  SOURCES
    # --- configuration: schema, text files, --set overrides, presets ---
    config.cc
    field_override.cc
    presets.cc
    ${DFC_LEARNER_PROTO_SRCS}
    # --- agents: options from the config, checkpoints ---
    agent_checkpoint.cc
    checkpoint_numerics.cc
    agent_options.cc
    o2o.cc
    policy_export.cc
    step_trace.cc
    # --- the training loop: Trainer, its batch sources, evaluation bookkeeping ---
    trainer/eval_aggregator.cc
    trainer/trainer.cc
    trainer/training_run.cc
  DEPS
    dfc_agents
    dfc_common
    dfc_replay
    protobuf::libprotobuf
)
# The generated config.pb.h lands in the build tree ("learner/config.pb.h").
target_include_directories(dfc_learner PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)

# dfc_train_eval: where the learner meets the simulator — an agent's acting policy
# (trainer/acting_policy: the network the actors build from its weights) and `dfc train`'s
# in-process evaluation (trainer/train_eval). Its own target, so dfc_learner links no MuJoCo.
dfc_add_library(dfc_train_eval SOURCES trainer/acting_policy.cc trainer/train_eval.cc
                DEPS dfc_learner dfc_actor)

# dfc_learner_role: the dfc-learner role (LearnerProcess: the Trainer fed over a Bus by the
# credit protocol).
dfc_add_library(dfc_learner_role SOURCES learner_process.cc trainer/credited_batch_source.cc
                DEPS dfc_learner)
