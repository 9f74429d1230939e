#!/usr/bin/env python3
"""Interop with the reference writers, as a user meets them.

Files written by numpy (np.savez_compressed / np.savez, as OGBench writes its datasets) and by h5py
(as D4RL and Minari write theirs) must be read by `dfc dataset info` / `dfc dataset convert` with the
reference pipelines' semantics, recomputed here in numpy; and the files dfc writes must load in
numpy and h5py. Run by ctest with Debian's python3 (python3-numpy, python3-h5py from
deploy/install-deps.sh):  /usr/bin/python3 reference_writers_test.py path/to/dfc
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

DFC = sys.argv[1]
TMP = tempfile.mkdtemp(prefix="dfc_interop_")
failures = []
passed = 0


def check(name, condition, detail=""):
    global passed
    if condition:
        passed += 1
    else:
        failures.append(f"{name}: {detail}")
        print(f"FAIL {name}: {detail}", file=sys.stderr)


def dfc(*args):
    r = subprocess.run([DFC, *args], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def info(path, env=None):
    args = ["dataset", "info", path, "--json"] + (["--env", env] if env else [])
    code, out, err = dfc(*args)
    if code != 0:
        raise SystemExit(f"dfc {' '.join(args)} failed ({code}): {err}")
    return json.loads(out)


def convert_to_npz(path, env=None):
    out = os.path.join(TMP, os.path.basename(path) + ".converted.npz")
    args = ["dataset", "convert", path, "--to", out] + (["--env", env] if env else [])
    code, _, err = dfc(*args)
    if code != 0:
        raise SystemExit(f"dfc {' '.join(args)} failed ({code}): {err}")
    return np.load(out)


def close(a, b):
    return a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-6)


# --- OGBench: np.savez_compressed, terminals only at each episode's last stored step ------------
rng = np.random.default_rng(0)
episodes, steps = 4, 7
obs = rng.uniform(16, 24, size=(episodes * steps, 2)).astype(np.float32)  # around goal (20, 20)
actions = rng.uniform(-1.2, 1.2, size=(episodes * steps, 2)).astype(np.float32)
terminals = np.zeros(episodes * steps, dtype=bool)
terminals[steps - 1 :: steps] = True
qvel = np.zeros_like(obs)
path = os.path.join(TMP, "pointmaze-medium-navigate-v0.npz")
np.savez_compressed(path, observations=obs, actions=actions, terminals=terminals, qpos=obs, qvel=qvel)

# ogbench.utils.load_dataset (regular mode) + relabel_dataset for the maze, in numpy.
keep = np.nonzero(terminals == 0)[0]
ref_obs, ref_next = obs[keep], obs[keep + 1]
success = (np.linalg.norm(obs[keep] - np.array([20.0, 20.0]), axis=1) <= 1.0).astype(np.float32)
ref_rewards, ref_masks = success - 1.0, 1.0 - success
j = info(path)
check("ogbench format", j["format"] == "ogbench_npz", j["format"])
check("ogbench transitions", j["transitions"] == episodes * (steps - 1), j["transitions"])
check("ogbench episodes", j["episodes"] == episodes, j["episodes"])
check("ogbench dims", (j["obs_dim"], j["action_dim"], j["qpos_dim"]) == (2, 2, 2), str(j))
check("ogbench mask mean", abs(j["mask_mean"] - ref_masks.mean()) < 1e-6, f"{j['mask_mean']} vs {ref_masks.mean()}")
check("ogbench reward mean", abs(j["reward"]["mean"] - ref_rewards.mean()) < 1e-6, str(j["reward"]))
got = convert_to_npz(path)
check("ogbench next_observations", close(got["next_observations"], ref_next))
check("ogbench observations", close(got["observations"], ref_obs))
check("ogbench rewards", close(got["rewards"], ref_rewards))
check("ogbench masks", close(got["masks"], ref_masks))
ref_terminals = np.zeros(len(keep), dtype=np.float32)
ref_terminals[steps - 2 :: steps - 1] = 1.0
check("ogbench terminals", close(got["terminals"], ref_terminals))
check("ogbench actions clipped", close(got["actions"], np.clip(actions[keep], -1 + 1e-5, 1 - 1e-5)))
check("dfc npz is float32", got["observations"].dtype == np.float32, str(got["observations"].dtype))

# --- OGBench manipulation: button_states int64 beside qpos, relabel_dataset's subtask rule -----------
# Goals of the tasks used (OGBench's cube_env / scene_env / puzzle_env tables): cube-double task1,
# scene task2 (its default, from the file name), puzzle-3x3 task4 (its default).
manip = [
    ("cube-double-play-singletask-task1-v0", "cube-double-play-v0", 37, 28, 26, 0,
     np.array([[0.425, 0.0, 0.02], [0.425, 0.1, 0.02]]), None, None),
    (None, "scene-play-v0", 40, 25, 24, 2, np.array([[0.35, -0.05, 0.02]]), np.array([0, 0]),
     (0.0, 0.0)),
    ("puzzle-3x3-noisy-singletask-v0", "puzzle-3x3-noisy-v0", 55, 23, 23, 9,
     np.zeros((0, 3)), np.ones(9, dtype=np.int64), None),
]
for env, file_env, obs_dim, nq, nv, nb, cube_goal, button_goal, slides_goal in manip:
    tag = env or file_env
    n_ep, n_st = 3, 9
    rows = n_ep * n_st
    m_obs = rng.normal(size=(rows, obs_dim)).astype(np.float32)
    m_act = rng.uniform(-1.1, 1.1, size=(rows, 5)).astype(np.float32)
    m_term = np.zeros(rows, dtype=bool)
    m_term[n_st - 1 :: n_st] = True
    qpos = rng.normal(scale=0.1, size=(rows, nq)).astype(np.float32)
    for i, g in enumerate(cube_goal):  # each cube at its goal with probability 1/2, else 0.03..0.1 off
        near = rng.uniform(size=rows) < 0.5
        off = rng.uniform(0.03, 0.1, size=(rows, 3)) * rng.choice([-1, 1], size=(rows, 3))
        qpos[:, 14 + 7 * i : 17 + 7 * i] = (g + np.where(near[:, None], off * 0.2, off)).astype(np.float32)
    arrays = dict(observations=m_obs, actions=m_act, terminals=m_term, qpos=qpos,
                  qvel=np.zeros((rows, nv), dtype=np.float32))
    if nb:
        p_on = 0.9 if button_goal.sum() == nb else 0.1
        arrays["button_states"] = (rng.uniform(size=(rows, nb)) < p_on).astype(np.int64)
    if slides_goal is not None:
        d_idx = 14 + 7 * len(cube_goal) + nb
        qpos[:, d_idx] = rng.uniform(-0.05, 0.0, size=rows)
        qpos[:, d_idx + 1] = rng.uniform(0.0, 0.05, size=rows)
    path = os.path.join(TMP, file_env + ".npz")
    np.savez_compressed(path, **arrays)
    # ogbench.utils.load_dataset (regular mode) + relabel_utils.relabel_dataset, in numpy.
    succ = []
    if len(cube_goal):
        cubes = np.stack([qpos[:, 14 + 7 * i : 17 + 7 * i] for i in range(len(cube_goal))], axis=1)
        succ.append(np.linalg.norm(cube_goal - cubes, axis=-1) <= 0.04)
    if nb:
        succ.append(arrays["button_states"] == button_goal)
    if slides_goal is not None:
        succ.append(np.abs(qpos[:, d_idx] - slides_goal[0])[:, None] <= 0.04)
        succ.append(np.abs(qpos[:, d_idx + 1] - slides_goal[1])[:, None] <= 0.04)
    succ = np.concatenate(succ, axis=-1)
    keep = np.nonzero(m_term == 0)[0]
    ref_rewards = (succ.sum(axis=-1) - succ.shape[-1]).astype(np.float32)[keep]
    ref_masks = (1.0 - np.all(succ, axis=-1)).astype(np.float32)[keep]
    check(f"{tag} has both labels", ref_masks.min() == 0 and ref_masks.max() == 1, str(ref_masks))
    j = info(path, env)
    check(f"{tag} dims", (j["obs_dim"], j["action_dim"], j["qpos_dim"], j["qvel_dim"], j["buttons"])
          == (obs_dim, 5, nq, nv, nb), str(j))
    got = convert_to_npz(path, env)
    check(f"{tag} rewards", close(got["rewards"], ref_rewards), f"{got['rewards']} vs {ref_rewards}")
    check(f"{tag} masks", close(got["masks"], ref_masks), f"{got['masks']} vs {ref_masks}")
    check(f"{tag} next_observations", close(got["next_observations"], m_obs[keep + 1]))
    if nb:  # without button_states the file is refused, naming the key
        del arrays["button_states"]
        np.savez_compressed(path, **arrays)
        code, _, err = dfc("dataset", "info", path)
        check(f"{tag} needs button_states", code == 1 and "button_states" in err, f"{code}: {err}")

# --- D4RL antmaze: h5py, float64 rewards, bool terminals and timeouts, infos/, metadata strings ---
n = 40
d_obs = rng.normal(size=(n, 29)).astype(np.float32)
d_act = rng.uniform(-1, 1, size=(n, 8)).astype(np.float32)
d_rew = (rng.uniform(size=n) < 0.2).astype(np.float64)
d_term = d_rew > 0
d_timeouts = np.zeros(n, dtype=bool)
d_timeouts[[9, 24]] = True
path = os.path.join(TMP, "antmaze-umaze-v2.hdf5")
with h5py.File(path, "w") as f:
    f["observations"] = d_obs
    f["actions"] = d_act
    f["rewards"] = d_rew
    f["terminals"] = d_term
    f["timeouts"] = d_timeouts
    f["infos/qpos"] = d_obs[:, :15]
    f["infos/qvel"] = d_obs[:, 15:]
    f["infos/goal"] = np.zeros((n, 2), dtype=np.float32)
    f["metadata/algorithm"] = "scripted navigator"
# d4rl.qlearning_dataset, then FQL's antmaze convention.
rows = [i for i in range(n - 1) if not d_timeouts[i]]
j = info(path, "antmaze-umaze-v2")
check("d4rl format", j["format"] == "d4rl_hdf5", j["format"])
check("d4rl transitions", j["transitions"] == len(rows), f"{j['transitions']} vs {len(rows)}")
got = convert_to_npz(path, "antmaze-umaze-v2")
check("d4rl next_observations", close(got["next_observations"], d_obs[[i + 1 for i in rows]]))
check("d4rl rewards r - 1", close(got["rewards"], (d_rew[rows] - 1).astype(np.float32)))
check("d4rl masks", close(got["masks"], 1.0 - d_term[rows].astype(np.float32)))
check("d4rl qpos from infos", close(got["qpos"], d_obs[rows, :15]))

# --- Minari: data/main_data.hdf5 episode groups with T+1 observations, metadata.json -------------
root = os.path.join(TMP, "minari-pointmaze-v0")
os.makedirs(os.path.join(root, "data"))
lengths = [5, 3, 6]
with h5py.File(os.path.join(root, "data", "main_data.hdf5"), "w") as f:
    for k, t in enumerate(lengths):
        g = f.create_group(f"episode_{k}")
        g.attrs["id"] = k
        g.attrs["total_steps"] = t
        g["observations"] = rng.normal(size=(t + 1, 4)).astype(np.float32)
        g["actions"] = rng.uniform(-1, 1, size=(t, 2)).astype(np.float32)
        g["rewards"] = np.arange(t, dtype=np.float64)
        g["terminations"] = np.arange(t) == t - 1
        g["truncations"] = np.zeros(t, dtype=bool)
with open(os.path.join(root, "data", "metadata.json"), "w") as f:
    json.dump({"dataset_id": "pointmaze/test-v0", "total_episodes": 3, "total_steps": sum(lengths),
               "data_format": "hdf5",
               "observation_space": {"type": "Box", "dtype": "float32", "shape": [4]},
               "action_space": {"type": "Box", "dtype": "float32", "shape": [2]}}, f)
j = info(root)
check("minari format", j["format"] == "minari", j["format"])
check("minari transitions", j["transitions"] == sum(lengths), j["transitions"])
check("minari episodes", j["episodes"] == 3, j["episodes"])
check("minari return mean", abs(j["return"]["mean"] - np.mean([sum(range(t)) for t in lengths])) < 1e-6,
      str(j["return"]))

# --- Generic dict, np.savez (stored, not deflated), float64 columns --------------------------------
path = os.path.join(TMP, "generic.npz")
m = 12
g_obs = rng.normal(size=(m, 3))
np.savez(path, observations=g_obs, actions=rng.uniform(-1, 1, (m, 1)), rewards=rng.normal(size=m),
         next_observations=g_obs + 1, terminals=(np.arange(m) % 4 == 3).astype(np.float64),
         masks=np.ones(m))
j = info(path)
check("generic format", j["format"] == "npz", j["format"])
check("generic episodes", j["episodes"] == 3, j["episodes"])

# --- dfc's own HDF5 output opens in h5py -------------------------------------------------------------
out = os.path.join(TMP, "generic.hdf5")
code, _, err = dfc("dataset", "convert", path, "--to", out)
check("convert to hdf5", code == 0, err)
with h5py.File(out, "r") as f:
    check("h5py reads dfc hdf5", close(f["next_observations"][:], (g_obs + 1).astype(np.float32)))

# --- a corrupt file written by numpy: NaN in rewards ------------------------------------------------
path = os.path.join(TMP, "nan.npz")
bad = rng.normal(size=m)
bad[5] = np.nan
np.savez_compressed(path, observations=g_obs, actions=rng.uniform(-1, 1, (m, 1)), rewards=bad,
                    next_observations=g_obs, terminals=np.zeros(m), masks=np.ones(m))
code, out, err = dfc("dataset", "info", path)
check("nan refused", code == 1 and path in err and "rewards" in err, f"{code}: {err}")

print(f"{passed} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
