# dfc_actor: MuJoCo environments, scripted experts and rollouts. Links dfc_common and MuJoCo.
# Sources arrive with the environments issue.
add_library(dfc_actor INTERFACE)
target_link_libraries(dfc_actor INTERFACE dfc_common)
