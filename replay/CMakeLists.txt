# dfc_replay: the transition table, rate limiter, snapshots and dataset loaders (D4RL, OGBench,
# Minari). Links dfc_common; never DDS. Sources arrive with the datasets-and-replay issue.
add_library(dfc_replay INTERFACE)
target_link_libraries(dfc_replay INTERFACE dfc_common)
