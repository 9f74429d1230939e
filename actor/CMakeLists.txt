# dfc_actor: MuJoCo environments (envs/), scripted data collectors (experts/), the acting policy
# and the episode loop. Links dfc_common and MuJoCo only: collectors and rollouts return episodes
# in memory (common/episodes.h) and deploy/ writes them with replay's writers, so no storage format
# reaches the environments (checked by dfc_check_links_only in the top CMakeLists.txt); never DDS
# (the actor process adds that in common/dds).
dfc_add_library(dfc_actor
  SOURCES
    envs/ant_maze_env.cc
    envs/ant_mjcf.cc
    envs/ant_physics.cc
    envs/ant_xy_env.cc
    envs/arm_controller.cc
    envs/button_block.cc
    envs/button_mechanics.cc
    envs/cube_env.cc
    envs/manip_env.cc
    envs/manip_mjcf.cc
    envs/manip_objects_mjcf.cc
    envs/manip_robot_mjcf.cc
    envs/maze_grid.cc
    envs/maze_mjcf.cc
    envs/maze_specs.cc
    envs/mujoco_model.cc
    envs/point_maze_env.cc
    envs/puzzle_env.cc
    envs/registry.cc
    envs/scene_env.cc
    envs/scene_locks.cc
    envs/ur5e_ik.cc
    experts/ant_maze_collector.cc
    experts/d4rl_ant_collector.cc
    experts/d4rl_waypoints.cc
    experts/maze_collector.cc
    experts/walker.cc
    experts/maze_oracle.cc
    experts/manip_collector.cc
    experts/manip_keyframes.cc
    experts/manip_markov_oracle.cc
    experts/manip_plan.cc
    experts/manip_plan_oracle.cc
    maze_figure.cc
    gaussian_policy.cc
    learned_policy.cc
    one_step_policy.cc
    policy_file.cc
    policy_weights.cc
    reset_rollouts.cc
    return_truth.cc
    rollout.cc
  DEPS
    dfc_common
    dfc_plot
    mujoco::mujoco
    OpenMP::OpenMP_CXX
)

# dfc_actor_role: the dfc-actor role (ActorProcess: rollouts with the latest policy over a Bus).
dfc_add_library(dfc_actor_role SOURCES actor_process.cc resend_buffer.cc sent_log.cc DEPS dfc_actor)
# Where the shipped walker lives (actor/experts/walker.h): this source tree.
set_source_files_properties(experts/walker.cc PROPERTIES
                            COMPILE_DEFINITIONS DFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
