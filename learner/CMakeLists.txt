# dfc_learner: the agents (FQL, DFC, the ablations FC and DC), config and presets, and the learner
# process. Links dfc_common and dfc_replay, never DDS (checked at configure time by
# dfc_check_no_dds).
protobuf_generate_cpp(DFC_LEARNER_PROTO_SRCS DFC_LEARNER_PROTO_HDRS config.proto)

dfc_add_library(dfc_learner
  SOURCES
    # --- configuration: schema, text files, --set overrides, presets ---
    config.cc
    presets.cc
    ${DFC_LEARNER_PROTO_SRCS}
    # --- agents ---
    agent_checkpoint.cc
    agent_options.cc
    agents/dc.cc
    agents/dfc.cc
    agents/fc.cc
    agents/flow_actor.cc
    agents/flow_ode.cc
    agents/fql.cc
    agents/make_agent.cc
    losses.cc
    o2o.cc
    learner_process.cc
    policy_export.cc
    step_trace.cc
  DEPS
    dfc_common
    dfc_replay
    protobuf::libprotobuf
)
# The generated config.pb.h lands in the build tree ("learner/config.pb.h").
target_include_directories(dfc_learner PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
