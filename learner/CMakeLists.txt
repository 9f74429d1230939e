# dfc_learner: the agents (FQL, DFC, ablations), presets and trainers. Links dfc_common and
# dfc_replay, never DDS (checked at configure time by dfc_check_no_dds). Sources arrive with the
# algorithm issue.
add_library(dfc_learner INTERFACE)
target_link_libraries(dfc_learner INTERFACE dfc_common dfc_replay)
