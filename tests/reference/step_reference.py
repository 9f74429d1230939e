#!/usr/bin/python3
"""An independent PyTorch reference for one gradient step of dfc's agents.

    /usr/bin/python3 tests/reference/step_reference.py TRACE.npz --config RUN_CONFIG.txt \
        --proto-dir BUILD/tests/reference/proto [--verbose]

TRACE.npz is written by `dfc trace --config RUN_CONFIG.txt` (format: tests/reference/README.md).
The step's hyperparameters come from RUN_CONFIG.txt, the RunConfig text the trace was made from,
read here with protobuf's own text parser; Adam's and LayerNorm's constants are optax's and
Flax's defaults. The trace's meta_json (what dfc's agent says it used) is only checked against
them, so a setting lost between the config and the agent fails here. This script rebuilds every
network from `before/`, recomputes the step with autograd from the batch and the recorded draws
(it draws no random numbers of its own), applies Adam and the EMA of the targets itself, and
compares every `loss/`, `grad/` and `after/` member of the trace with its own result.

It is written from the equations, not from dfc's C++:
  * FQL: Park et al., "Flow Q-Learning" (2025), and its official code (seohongpark/fql,
    agents/fql.py) as published, cited as the facts F1-F5 of docs/readings.md, "FQL as
    published": [F1] networks, [F2] critic loss and target, [F3] actor loss (BC flow,
    distillation, Q term), [F4] one update, [F5] the Euler ODE and acting.
  * DFC: the DFC paper ("Distributional Flow Critic"), Section 3 (the Bellman samples, L_Flow,
    L_critic with the quantile Huber loss, the actor objective) and Algorithm 1 (cited as
    [Alg.1 line "..."]); the readings A1-A17 of docs/readings.md ([A1] ...) and its "One DFC
    gradient step".
  * FC / DC: docs/readings.md, "One DFC gradient step" (the paper names them only: Section 4,
    Table "overall").

The reference is computed in float64 whatever the trace's dtype (float32 inputs are cast up, which
is exact); it is then compared at the tolerances of the trace's dtype (below).

Exit status: 0 when every comparison is within tolerance, 1 with the list of failures otherwise,
2 when the trace is malformed (a missing key, a wrong shape, an unknown agent).
"""

import argparse
import json
import math
import os
import sys

import numpy as np
import torch
import torch.utils.checkpoint

# ------------------------------------------------------------------------------------------------
# Tolerances. Every comparison prints its largest error and its tolerance.
#
# Losses, per scalar:      |trace - ref| <= LOSS_ATOL + LOSS_RTOL * scale, where scale is |ref|
#   for the means of squares and, for the means of signed terms (bellman_mean, q_mean,
#   q_pi_mean, main_critic_mean, actor_loss), the mean of the terms' absolute values: a mean near
#   zero is no more precise than its terms.
# Gradients, per tensor:   max |trace - ref| <= GRAD_ATOL + GRAD_RTOL * scale (+ slack, below),
#   scale = max(max |ref|, GRAD_NET_FLOOR * the largest max |ref| among the network's tensors).
#   The floor is for tensors whose gradient is a sum that nearly cancels (the last layer's biases
#   under the quantile loss: ~1e-3 of the network's scale at tiny sizes), whose rounding error is
#   set by the size of the summands, not of the sum.
# Parameters after the step, per element:
#   |trace - ref| <= PARAM_ATOL + PARAM_RTOL * (|p'| + |update|) + |d(update)/dg| * gtol,
#   gtol being the gradient tolerance of the tensor (a gradient within its tolerance cannot fail
#   the parameter check) and d(update)/dg the derivative of Adam's step in the gradient, per
#   element from m, v and t: Adam amplifies a gradient error by up to
#   lr * (1 - b1) / bias_corr1 / (sqrt(v_hat) + eps), large where v_hat is small. PARAM_RTOL is a
#   few ulp (float32: 5). Targets: the same with the EMA's operands, tau times the gradient term.
#   Because that gradient term is loose where v_hat is small, Adam and the EMA are also checked
#   on their own: the trace's `after` against this reference's Adam and EMA applied to the
#   *trace's* gradient, with the rounding terms only ("adam(trace grad)/...").
# Ambiguity slack: two things in a step are discontinuous in their inputs, the order of the noise
#   main critic's M outputs (the sort) and the clip's gradient gate at |mu| = 1. Where the float64
#   reference finds two sorted outputs closer than TIE_RTOL * max|z|, or |mu| within CLIP_ATOL of
#   1, a float32 trace may have taken the other branch; the gradient tolerance of the main critic
#   (one-step policy) then also includes, per element, the change of the gradient when those
#   pairs are swapped (gates flipped), and a note says so. It is rare and small at the paper's
#   size (B*M^2 terms share the effect) and matters at tiny sizes.
#
# Chosen from what real traces give (dfc trace, every agent and option: the paper's size at
# obs 5 / act 2 and obs 29 / act 8, cpu-small, the ctest size and a tiny one, several seeds;
# float32 unless said): largest errors seen, as a fraction of these tolerances, losses 0.03,
# gradients 0.23 (2.3e-5 of scale), parameters after 0.25, adam(trace grad) 0.44; float64 traces
# 2e-4, 2e-4, 2e-3, 2e-3. The nearest wrong reading we know of still lands far outside: the
# actor's Q through the critic *before* its update instead of after it moves the one-step
# policy's gradient by 28x..7000x its float32 tolerance (1e8..1e10x in float64); a 1% error
# of a learning rate, a discount of 0.995 for 0.99 or alpha 10.01 for 10 fail many tensors.
# ------------------------------------------------------------------------------------------------
TOLERANCES = {
    "float32": {
        "loss_atol": 1e-6, "loss_rtol": 1e-5,
        "grad_atol": 1e-9, "grad_rtol": 1e-4, "grad_net_floor": 1e-2,
        "param_atol": 1e-10, "param_rtol": 6e-7,
        "tie_rtol": 4e-6, "clip_atol": 4e-6,
    },
    "float64": {
        "loss_atol": 1e-12, "loss_rtol": 1e-11,
        "grad_atol": 1e-15, "grad_rtol": 1e-10, "grad_net_floor": 1e-2,
        "param_atol": 1e-16, "param_rtol": 1e-13,
        "tie_rtol": 1e-13, "clip_atol": 1e-13,
    },
}

REF = torch.float64  # the reference's precision, whatever the trace's

# What FQL's optimiser and networks use, asserted here, never read from the trace: optax.adam's
# defaults (FQL passes only the learning rate) and flax.linen.LayerNorm's epsilon.
OPTAX_ADAM = {"adam_b1": 0.9, "adam_b2": 0.999, "adam_eps": 1e-8}
FLAX_LAYER_NORM_EPS = 1e-6


class TraceError(Exception):
    """The trace is malformed (exit 2)."""


# ------------------------------------------------------------------------------------------------
# Trace loading
# ------------------------------------------------------------------------------------------------
class Trace:
    def __init__(self, path):
        try:
            self.npz = np.load(path, allow_pickle=False)
        except Exception as e:  # noqa: BLE001 - any unreadable file is a malformed trace
            raise TraceError(f"{path}: cannot read as .npz: {e}")
        self.path = path
        self.keys = set(self.npz.files)
        if "meta_json" not in self.keys:
            raise TraceError(f"{path}: no member 'meta_json'")
        raw = self.npz["meta_json"]
        try:
            self.meta = json.loads(bytes(np.asarray(raw, dtype=np.uint8).tobytes()).decode("utf-8"))
        except Exception as e:  # noqa: BLE001
            raise TraceError(f"{path}: meta_json is not UTF-8 JSON: {e}")
        self.used = {"meta_json"}
        self.float_dtype = None  # the meta's dtype, once read: every float member must have it

    def m(self, key):
        if key not in self.meta:
            raise TraceError(f"{self.path}: meta_json has no '{key}'")
        return self.meta[key]

    def has(self, key):
        return key in self.keys

    def raw(self, key):
        if key not in self.keys:
            raise TraceError(f"{self.path}: missing member '{key}'")
        self.used.add(key)
        return self.npz[key]

    def t(self, key, shape=None):
        """A member as a float64 torch tensor (exact cast of float32), shape-checked."""
        a = self.raw(key)
        if shape is not None and tuple(a.shape) != tuple(shape):
            raise TraceError(f"{self.path}: '{key}' has shape {tuple(a.shape)}, expected {tuple(shape)}")
        if self.float_dtype is not None and key.split("/")[0] != "loss" and a.dtype != self.float_dtype:
            raise TraceError(f"{self.path}: '{key}' is {a.dtype}, meta_json says {self.float_dtype}")
        if not np.all(np.isfinite(a)):
            raise TraceError(f"{self.path}: '{key}' has non-finite values")
        return torch.from_numpy(np.array(a, dtype=np.float64))


# ------------------------------------------------------------------------------------------------
# Networks: MLP = [Dense -> GELU(tanh) -> LayerNorm?] x len(hidden) -> Dense   [F1]
# ------------------------------------------------------------------------------------------------
def gelu_tanh_formula(x):
    # jax.nn.gelu(approximate=True): 0.5 x (1 + tanh(sqrt(2/pi) (x + 0.044715 x^3)))
    return 0.5 * x * (1.0 + torch.tanh(math.sqrt(2.0 / math.pi) * (x + 0.044715 * x * x * x)))


def layer_norm_formula(x, scale, bias, eps):
    mean = x.mean(dim=-1, keepdim=True)
    var = ((x - mean) ** 2).mean(dim=-1, keepdim=True)  # biased variance (Flax)
    return (x - mean) / torch.sqrt(var + eps) * scale + bias


# The networks use torch's fused kernels for the two formulas above (several times faster and a
# fraction of the autograd memory at B*M rows); check_fused_kernels() asserts at start-up that
# they compute exactly these formulas, values and gradients, in float64.
def gelu_tanh(x):
    return torch.nn.functional.gelu(x, approximate="tanh")


def layer_norm(x, scale, bias, eps):
    return torch.nn.functional.layer_norm(x, (x.shape[-1],), scale, bias, eps)


def check_fused_kernels():
    g = torch.Generator().manual_seed(0)
    x = (3.0 * torch.randn(64, 33, generator=g, dtype=REF)).requires_grad_(True)
    sc = (1.0 + 0.3 * torch.randn(33, generator=g, dtype=REF)).requires_grad_(True)
    bi = (0.3 * torch.randn(33, generator=g, dtype=REF)).requires_grad_(True)
    w = torch.randn(64, 33, generator=g, dtype=REF)
    for name, fused, formula in [
            ("gelu", lambda: gelu_tanh(x), lambda: gelu_tanh_formula(x)),
            ("layer_norm", lambda: layer_norm(x, sc, bi, 1e-6),
             lambda: layer_norm_formula(x, sc, bi, 1e-6))]:
        a, b = fused(), formula()
        ga = torch.autograd.grad((a * w).sum(), [x, sc, bi], allow_unused=True)
        gb = torch.autograd.grad((b * w).sum(), [x, sc, bi], allow_unused=True)
        err = float((a - b).abs().max())
        for u, v in zip(ga, gb):
            if u is not None or v is not None:
                err = max(err, float((u - v).abs().max()))
        if err > 1e-12:
            raise RuntimeError(f"torch's fused {name} differs from its formula by {err:.3e}")


class Mlp:
    """Parameters in a dict keyed as the trace keys them: h<i>/kernel, ..., out/bias."""

    def __init__(self, name, params, n_hidden, use_ln, ln_eps):
        self.name, self.params, self.n_hidden, self.use_ln, self.ln_eps = (
            name, params, n_hidden, use_ln, ln_eps)

    def param_names(self):
        names = []
        for i in range(self.n_hidden):
            names += [f"h{i}/kernel", f"h{i}/bias"]
            if self.use_ln:
                names += [f"h{i}/ln_scale", f"h{i}/ln_bias"]
        return names + ["out/kernel", "out/bias"]

    def __call__(self, x, params=None):
        p = self.params if params is None else params
        for i in range(self.n_hidden):
            x = gelu_tanh(x @ p[f"h{i}/kernel"] + p[f"h{i}/bias"])
            if self.use_ln:
                x = layer_norm(x, p[f"h{i}/ln_scale"], p[f"h{i}/ln_bias"], self.ln_eps)
        return x @ p["out/kernel"] + p["out/bias"]

    def with_params(self, params):
        return Mlp(self.name, params, self.n_hidden, self.use_ln, self.ln_eps)

    def detached(self):
        return self.with_params({k: v.detach() for k, v in self.params.items()})


def load_mlp(tr, cfg, prefix, name, in_dim, out_dim, use_ln, grad):
    hidden = list(cfg["hidden"])
    net = Mlp(name, {}, len(hidden), use_ln, FLAX_LAYER_NORM_EPS)
    dims = [in_dim] + hidden
    shapes = {}
    for i, w in enumerate(hidden):
        shapes[f"h{i}/kernel"] = (dims[i], w)
        shapes[f"h{i}/bias"] = (w,)
        if use_ln:
            shapes[f"h{i}/ln_scale"] = (w,)
            shapes[f"h{i}/ln_bias"] = (w,)
    shapes["out/kernel"] = (dims[-1], out_dim)
    shapes["out/bias"] = (out_dim,)
    for pn in net.param_names():
        t = tr.t(f"{prefix}/{name}/{pn}", shapes[pn])
        net.params[pn] = t.requires_grad_(grad)
    extra = [k for k in tr.keys if k.startswith(f"{prefix}/{name}/")
             and k[len(prefix) + len(name) + 2:] not in shapes]
    if extra:
        raise TraceError(f"{tr.path}: unexpected members {sorted(extra)} (layer norm "
                         f"{'on' if use_ln else 'off'} for '{name}' by meta_json)")
    return net


# ------------------------------------------------------------------------------------------------
# Building blocks shared by the agents
# ------------------------------------------------------------------------------------------------
def rows(*parts):
    """Concatenate input-row parts along the last axis. Parts are B x D or B x M x D; a B x D part
    next to B x M x D parts is repeated over the M axis (one transition, M samples)."""
    lead = max((p.shape[:-1] for p in parts), key=len)
    out = []
    for p in parts:
        if p.dim() < len(lead) + 1:
            p = p.unsqueeze(-2)
        out.append(p.expand(*lead, p.shape[-1]))
    return torch.cat(out, dim=-1)


def col(x):
    return x.unsqueeze(-1)


def euler_ode(velocity, x0, K, checkpoint=False):
    """x <- x0; for k = 0..K-1: x <- x + v(x, k/K) / K   (README "Draws"; [F5]).
    checkpoint: recompute each step's forward in the backward pass instead of keeping it (the FC
    actor differentiates through K steps over B*M rows: ~1.6 GB per step in float64 at paper
    size otherwise); the gradient is the same."""
    x = x0
    for k in range(K):
        if checkpoint and torch.is_grad_enabled():
            v = torch.utils.checkpoint.checkpoint(lambda x_, t_=k / K: velocity(x_, t_), x,
                                                  use_reentrant=False)
        else:
            v = velocity(x, k / K)
        x = x + v / K
    return x


def one_step_mu(one_step, s, eps):
    return one_step(rows(s, eps))  # input row [s, eps]


def bc_ode(bc_flow, s, x0, K):
    """The BC flow's K-step Euler ODE from x0, clipped to [-1, 1] at the end [F5]."""
    v = lambda x, t: bc_flow(rows(s, x, torch.full_like(x[..., :1], t)))
    return torch.clamp(euler_ode(v, x0, K), -1.0, 1.0)


def quantile_huber(pred, target, kappa):
    """Paper eq. L_critic: mean_b (1/M^2) sum_i sum_j |tau_i - 1{u<0}| H_kappa(u),
    u = target_bj - pred_b(i), tau_i = (2i - 1) / (2M)."""
    M = pred.shape[-1]
    tau_hat = (2.0 * torch.arange(1, M + 1, dtype=REF) - 1.0) / (2.0 * M)
    u = target.unsqueeze(-2) - pred.unsqueeze(-1)  # [b, i, j]
    absu = u.abs()
    huber = torch.where(absu <= kappa, 0.5 * u * u, kappa * (absu - 0.5 * kappa))
    weight = (tau_hat.view(1, M, 1) - (u < 0).to(REF)).abs()
    return (weight * huber).sum(dim=(-2, -1)).mean() / (M * M)


def actor_losses(nets, batch, draws, cfg, q_of, distill_net=None, flip_gates_within=None):
    """FQL's actor [F3], shared by every agent; q_of(a_pi) -> per-row Q (B,).

    bc_flow_loss = mean_{b,d} (v(s, x_t, t) - (a - x0))^2, x_t = (1 - t) x0 + t a
    distill_loss = mean_{b,d} (mu(s, eps) - clip(ODE_bc(s, eps)))^2 (the ODE target without gradient)
    actor_loss   = bc_flow_loss + alpha * distill_loss - q_scale * mean_b Q(s, clip(mu(s, eps)))
    with q_scale = stop_grad(1 / mean_b |Q|) under normalize_q_loss, else 1.
    The distillation target uses the BC flow before the step unless distill_net says otherwise
    (an alternative reading evaluated only as a diagnostic). flip_gates_within: the clip's
    gradient gate is flipped where ||mu| - 1| is below it (ambiguity_slack).
    """
    s, a = batch["s"], batch["a"]
    x0, t = draws["bc_x0"], col(draws["bc_t"])
    x_t = (1.0 - t) * x0 + t * a
    v = nets["bc_flow"](rows(s, x_t, t))
    bc_flow_loss = ((v - (a - x0)) ** 2).mean()

    eps = draws["distill_eps"]
    with torch.no_grad():
        target = bc_ode((distill_net or nets["bc_flow"]).detached(), s, eps, cfg["K"])
    mu = one_step_mu(nets["one_step"], s, eps)
    distill_loss = ((mu - target) ** 2).mean()

    # a_pi = clip(mu, -1, 1) with the same eps as the distillation term; the gradient passes
    # where mu is strictly inside (-1, 1) and is zero where the clip is active.
    gate = mu.detach().abs() < 1.0
    if flip_gates_within is not None:
        gate = gate ^ ((mu.detach().abs() - 1.0).abs() < flip_gates_within)
    a_pi = torch.where(gate, mu, mu.detach().clamp(-1.0, 1.0))
    q = q_of(a_pi)
    q_pi_mean = q.mean()
    q_scale = 1.0 / q.detach().abs().mean() if cfg["normalize_q_loss"] else 1.0
    actor_loss = bc_flow_loss + cfg["alpha"] * distill_loss - q_scale * q_pi_mean
    # the scale of each statistic for its tolerance: the mean of |terms| (loss_scale)
    scales = {"q_pi_mean": q.detach().abs().mean(),
              "actor_loss": bc_flow_loss.detach() + cfg["alpha"] * distill_loss.detach()
              + q_scale * q.detach().abs().mean()}
    return actor_loss, {"bc_flow_loss": bc_flow_loss, "distill_loss": distill_loss,
                        "q_pi_mean": q_pi_mean, "actor_loss": actor_loss, "_scales": scales}


def clip_slack(nets, batch, draws, cfg, q_of, grads, ctx):
    """The clip's gradient gate where |mu| is within clip_atol of 1 (ambiguity_slack): the change
    of the actor's gradients when those gates flip, into ctx["slack"]."""
    with torch.no_grad():
        mu = one_step_mu(nets["one_step"].detached(), batch["s"], draws["distill_eps"])
    n = int(((mu.abs() - 1.0).abs() < ctx["clip_atol"]).sum())
    if n == 0:
        return
    l_alt, _ = actor_losses(nets, batch, draws, cfg, q_of, flip_gates_within=ctx["clip_atol"])
    g_alt = grads_of(l_alt, nets, ["one_step"])["one_step"]
    ctx["slack"]["one_step"] = {pn: (g_alt[pn] - g).abs() for pn, g in grads["one_step"].items()}
    print(f"note: {n} entries of mu are within {ctx['clip_atol']:.1e} of the clip at +-1: whether "
          f"their gradient passes is ambiguous at the trace's precision, so the one-step policy's "
          f"gradient tolerance includes the change of flipping them")


def next_action(nets, batch, draws):
    """a' = clip(mu(s', eps'), -1, 1), one per transition, no gradient [F2], [A10]."""
    with torch.no_grad():
        return torch.clamp(one_step_mu(nets["one_step"].detached(), batch["s2"], draws["next_eps"]),
                           -1.0, 1.0)


def bellman(batch, cfg, z_next):
    """z~ = r + gamma * mask * z'   [paper eq. z~_j; A11 for the mask]; z_next is B x M or B."""
    r, m = batch["r"], batch["mask"]
    if z_next.dim() == 2:
        r, m = col(r), col(m)
    return r + cfg["gamma"] * m * z_next


def flow_critic_ode(flow, s, a, z0, K, checkpoint=False):
    """Z(s, a, z0): the K-step Euler ODE of the return velocity v(s, a, z, tau), z0 B x M."""
    v = lambda z, t: flow(rows(s, a, col(z), torch.full_like(col(z), t))).squeeze(-1)
    return euler_ode(v, z0, K, checkpoint)


def flow_matching(nets, batch, draws, z_tilde):
    """L_Flow (paper eq. L_Flow; Alg.1 "Update phi~ ..."): the same xi~ as the Bellman sample is
    the interpolation base [A8]: z_tau = (1 - tau) xi~ + tau z~, target velocity z~ - xi~;
    mean over (b, j)."""
    xi_t, tau = draws["xi_tilde"], draws["fm_tau"]
    z_tau = (1.0 - tau) * xi_t + tau * z_tilde
    v = nets["flow_critic"](rows(batch["s"], batch["a"], col(z_tau), col(tau))).squeeze(-1)
    return ((v - (z_tilde - xi_t)) ** 2).mean()


def main_critic_outputs(net, cfg, s, a, xi, flip_ties_below=None):
    """The M return quantiles of the one-step critic at (s, a), B x M, in the order L_critic pairs
    them with tau_i [A1]: noise reading Z(s, a, xi_i) sorted ascending (the gathered values carry
    the gradient through the permutation); quantile_head reading the M outputs in order.
    Returns (outputs, n): with flip_ties_below, adjacent sorted outputs closer than it are
    swapped (n pairs), the order a less precise computation may have found (see ambiguity_slack)."""
    if cfg["main_critic"] != "noise":
        return net(rows(s, a)), 0
    z = net(rows(s, a, col(xi))).squeeze(-1)
    order = torch.argsort(z.detach(), dim=-1)
    n = 0
    if flip_ties_below is not None:
        zs = torch.gather(z.detach(), -1, order)
        close = ((zs[:, 1:] - zs[:, :-1]) < flip_ties_below).nonzero().tolist()
        order = order.clone()
        last = {}
        for b, i in close:  # non-overlapping pairs (i, i+1), in order
            if last.get(b, -2) == i - 1:
                continue
            order[b, i], order[b, i + 1] = order[b, i + 1].clone(), order[b, i].clone()
            last[b] = i
            n += 1
    return torch.gather(z, -1, order), n


def main_critic_q(net, cfg, s, a_pi, xi):
    """Q(s, a) = (1/M) sum_i Z(s, a, xi_i)   (paper, "Actor Update"); the head: mean of its M."""
    if cfg["main_critic"] == "noise":
        return net(rows(s, a_pi, col(xi))).squeeze(-1).mean(-1)
    return net(rows(s, a_pi)).mean(-1)


# ------------------------------------------------------------------------------------------------
# Adam (optax) and EMA
# ------------------------------------------------------------------------------------------------
def adam(p, g, m, v, t, lr, b1, b2, eps):
    """optax.adam: m' = b1 m + (1-b1) g, v' = b2 v + (1-b2) g^2, t' = t + 1,
    p' = p - lr * (m'/(1-b1^t')) / (sqrt(v'/(1-b2^t')) + eps).
    Returns p', |p' - p| and |d(p')/dg| per element (the last two for the tolerances)."""
    t1 = t + 1
    bc1, bc2 = 1.0 - b1 ** t1, 1.0 - b2 ** t1
    m1 = b1 * m + (1.0 - b1) * g
    v1 = b2 * v + (1.0 - b2) * g * g
    mh, vh = m1 / bc1, v1 / bc2
    sq = torch.sqrt(vh)
    den = sq + eps
    update = lr * mh / den
    # d sqrt(v_hat) / dg = (1 - b2) g / (bc2 sqrt(v_hat)), 0 where v_hat = 0 (then g = 0 too)
    safe = torch.where(sq > 0, sq, torch.ones_like(sq))
    dsq_dg = torch.where(sq > 0, (1.0 - b2) * g / (bc2 * safe), torch.zeros_like(sq))
    dupd_dg = lr * ((1.0 - b1) / bc1 / den - mh * dsq_dg / (den * den))
    return p - update, update.abs(), dupd_dg.abs()


# ------------------------------------------------------------------------------------------------
# The agents' steps. Each returns (losses {name: scalar}, grads {net: {param: tensor}},
# alternatives {reading: one_step grads}, filled with --verbose only)
# ------------------------------------------------------------------------------------------------
def grads_of(loss, nets, names):
    params, index = [], []
    for n in names:
        for pn in nets[n].param_names():
            params.append(nets[n].params[pn])
            index.append((n, pn))
    gs = torch.autograd.grad(loss, params, allow_unused=True)
    out = {n: {} for n in names}
    for (n, pn), g, p in zip(index, gs, params):
        out[n][pn] = torch.zeros_like(p) if g is None else g
    return out


def step_fql(nets, batch, draws, cfg, ctx):
    """FQL [F4]: every loss from the parameters before the step, one gradient of the sum.
    y = r + gamma * mask * agg_k Qtarget_k(s', a'), agg = q_agg (mean or min);
    critic_loss = mean_{k,b} (Q_k(s, a) - y)^2; the actor's Q = mean_k Q_k (critics frozen)."""
    s, a = batch["s"], batch["a"]
    nc = cfg["num_critics"]
    a2 = next_action(nets, batch, draws)
    with torch.no_grad():
        qn = torch.stack([nets[f"critic{k}_target"](rows(batch["s2"], a2)).squeeze(-1)
                          for k in range(nc)])
        agg = qn.mean(0) if cfg["q_agg"] == "mean" else qn.min(0).values
        y = bellman(batch, cfg, agg)
    q = torch.stack([nets[f"critic{k}"](rows(s, a)).squeeze(-1) for k in range(nc)])
    critic_loss = ((q - y) ** 2).mean()

    frozen = [nets[f"critic{k}"].detached() for k in range(nc)]
    q_of = lambda a_pi: torch.stack([c(rows(s, a_pi)).squeeze(-1) for c in frozen]).mean(0)
    actor_loss, losses = actor_losses(nets, batch, draws, cfg, q_of)
    losses.update({"critic_loss": critic_loss, "q_mean": q.mean()})
    losses["_scales"]["q_mean"] = q.detach().abs().mean()
    names = [f"critic{k}" for k in range(nc)] + ["bc_flow", "one_step"]
    grads = grads_of(critic_loss + actor_loss, nets, names)
    clip_slack(nets, batch, draws, cfg, q_of, grads, ctx)

    alternatives = {}
    if ctx["verbose"] and nc > 1:
        # An alternative reading, to show the tolerances tell it apart from FQL's mean.
        q_min = lambda a_pi: torch.stack([c(rows(s, a_pi)).squeeze(-1) for c in frozen]).min(0).values
        l_alt, _ = actor_losses(nets, batch, draws, cfg, q_min)
        alternatives["actor's Q as the ensemble's min instead of its mean"] = grads_of(
            l_alt, nets, ["one_step"])["one_step"]
    return losses, grads, alternatives


# DFC, FC and DC follow Algorithm 1's order (docs/readings.md A15): Bellman samples from a target
# critic; the flow critic's update; the main critic's update; then the actor (BC flow + one-step
# policy, one Adam over theta and omega: docs/readings.md A15, "Three Adams"; so the distillation target is
# the BC flow before the step, as in FQL). The phases below are shared by the three agents.
def flow_bellman_samples(nets, batch, draws, cfg):
    """[Alg.1 "Bellman Update"] a' = clip(mu(s', eps')) [A10]; z'_j = K-step Euler ODE of the
    *target* flow critic at (s', a') from xi~_j [A3]; z~_j = r + gamma * mask * z'_j [A11]."""
    a2 = next_action(nets, batch, draws)
    with torch.no_grad():
        z_next = flow_critic_ode(nets["flow_critic_target"].detached(), batch["s2"], a2,
                                 draws["xi_tilde"], cfg["K"])
        return bellman(batch, cfg, z_next)


def dc_bellman_samples(nets, batch, draws, cfg):
    """DC (docs/readings.md, the ablations): the main critic's own EMA target gives z' at (s', a'):
    noise reading Z_target(s', a', xi~_j), head reading its M outputs; z~ = r + gamma mask z'."""
    a2 = next_action(nets, batch, draws)
    with torch.no_grad():
        tgt = nets["main_critic_target"].detached()
        if cfg["main_critic"] == "noise":
            z_next = tgt(rows(batch["s2"], a2, col(draws["xi_tilde"]))).squeeze(-1)
        else:
            z_next = tgt(rows(batch["s2"], a2))
        return bellman(batch, cfg, z_next)


def bellman_stats(z_tilde):
    """The step's (losses, their scales, grads) dicts, started with bellman_mean = mean z~."""
    return {"bellman_mean": z_tilde.mean()}, {"bellman_mean": z_tilde.abs().mean()}, {}


def flow_critic_phase(nets, batch, draws, z_tilde, ctx, losses, grads):
    """[Alg.1 "Update phi~"] L_Flow on the online flow critic; returns its parameters after Adam."""
    fl = flow_matching(nets, batch, draws, z_tilde)
    losses["flow_critic_loss"] = fl
    grads.update(grads_of(fl, nets, ["flow_critic"]))
    return ctx["adam_net"]("flow_critic", grads["flow_critic"])


def main_critic_phase(nets, batch, draws, cfg, z_tilde, ctx, losses, scales, grads):
    """[Alg.1 "Update phi"] L_critic: the quantile Huber loss of the main critic's M outputs
    against the same Bellman samples z~ [A2(B)]; returns its parameters after Adam."""
    s, a, xi = batch["s"], batch["a"], draws.get("xi")
    pred, _ = main_critic_outputs(nets["main_critic"], cfg, s, a, xi)
    ml = quantile_huber(pred, z_tilde, cfg["kappa"])
    losses["main_critic_loss"] = ml
    losses["main_critic_mean"] = pred.mean()
    scales["main_critic_mean"] = pred.detach().abs().mean()
    grads.update(grads_of(ml, nets, ["main_critic"]))
    if cfg["main_critic"] == "noise":  # near-ties of the sort (ambiguity_slack)
        thr = ctx["tie_rtol"] * float(pred.detach().abs().max())
        alt, n = main_critic_outputs(nets["main_critic"], cfg, s, a, xi, flip_ties_below=thr)
        if n:
            g_alt = grads_of(quantile_huber(alt, z_tilde, cfg["kappa"]), nets, ["main_critic"])
            ctx["slack"]["main_critic"] = {pn: (g_alt["main_critic"][pn] - g).abs()
                                           for pn, g in grads["main_critic"].items()}
            print(f"note: {n} pairs of the main critic's sorted outputs are closer than "
                  f"{thr:.2e}: their order is ambiguous at the trace's precision, so the main "
                  f"critic's gradient tolerance includes the change of swapping them")
    return ctx["adam_net"]("main_critic", grads["main_critic"])


def actor_phase(nets, batch, draws, cfg, ctx, q_after, q_before, critic, losses, scales, grads):
    """The actor's losses and gradients with q_after (this reference's reading); with --verbose
    also the one-step policy's gradients under alternative readings (q_before: the critic before
    its update; the distillation target from the BC flow after its update)."""
    actor_loss, al = actor_losses(nets, batch, draws, cfg, q_after)
    scales.update(al.pop("_scales"))
    losses.update(al)
    losses["_scales"] = scales
    grads.update(grads_of(actor_loss, nets, ["bc_flow", "one_step"]))
    clip_slack(nets, batch, draws, cfg, q_after, grads, ctx)
    alternatives = {}
    if ctx["verbose"]:
        l_alt, _ = actor_losses(nets, batch, draws, cfg, q_before)
        alternatives[f"actor's Q through the {critic} *before* its update"] = grads_of(
            l_alt, nets, ["one_step"])["one_step"]
        bc_after = nets["bc_flow"].with_params(ctx["adam_net"]("bc_flow", grads["bc_flow"]))
        l_alt, _ = actor_losses(nets, batch, draws, cfg, q_after, distill_net=bc_after)
        alternatives["distillation target from the BC flow *after* its update"] = grads_of(
            l_alt, nets, ["one_step"])["one_step"]
    return losses, grads, alternatives


def main_critic_actor_q(nets, batch, draws, cfg, params=None):
    """The actor's Q for DFC and DC (paper, "Actor Update"; Alg.1 last line):
    (1/M) sum_i Z_phi(s, a_pi, xi_i), the critic with `params` (after its update: "The actor is
    then updated using the distilled critic Z_phi") and the *same* xi_i as the critic's loss
    (Algorithm 1 draws xi_i once, under "Train distributional critic", and its actor line reuses
    them). The critic is frozen: the gradient reaches the actor only through a_pi."""
    net = nets["main_critic"].with_params(params) if params else nets["main_critic"].detached()
    return lambda a_pi: main_critic_q(net, cfg, batch["s"], a_pi, draws.get("xi"))


def step_dfc(nets, batch, draws, cfg, ctx):
    """DFC (paper Section 3, Algorithm 1): flow critic, then main critic, then the actor through
    the updated main critic."""
    z_tilde = flow_bellman_samples(nets, batch, draws, cfg)
    losses, scales, grads = bellman_stats(z_tilde)
    flow_critic_phase(nets, batch, draws, z_tilde, ctx, losses, grads)
    main_after = main_critic_phase(nets, batch, draws, cfg, z_tilde, ctx, losses, scales, grads)
    return actor_phase(nets, batch, draws, cfg, ctx,
                       main_critic_actor_q(nets, batch, draws, cfg, main_after),
                       main_critic_actor_q(nets, batch, draws, cfg), "main critic",
                       losses, scales, grads)


def step_dc(nets, batch, draws, cfg, ctx):
    """DC: the main critic bootstrapped from its own EMA target, then the actor through the
    updated main critic (as DFC, without the flow critic)."""
    z_tilde = dc_bellman_samples(nets, batch, draws, cfg)
    losses, scales, grads = bellman_stats(z_tilde)
    main_after = main_critic_phase(nets, batch, draws, cfg, z_tilde, ctx, losses, scales, grads)
    return actor_phase(nets, batch, draws, cfg, ctx,
                       main_critic_actor_q(nets, batch, draws, cfg, main_after),
                       main_critic_actor_q(nets, batch, draws, cfg), "main critic",
                       losses, scales, grads)


def step_fc(nets, batch, draws, cfg, ctx):
    """FC (docs/readings.md, the ablations): no main critic; the actor's Q is the mean over M of the
    K-step ODE of the flow critic at (s, a_pi) from actor_x0, differentiated through the ODE. The
    flow critic is the *updated online* one: the step order of A15 (critic, then actor) with the
    flow critic in the main critic's place."""
    z_tilde = flow_bellman_samples(nets, batch, draws, cfg)
    losses, scales, grads = bellman_stats(z_tilde)
    flow_after = flow_critic_phase(nets, batch, draws, z_tilde, ctx, losses, grads)

    def ode_q(params):
        net = nets["flow_critic"].with_params(params) if params else nets["flow_critic"].detached()
        return lambda a_pi: flow_critic_ode(net, batch["s"], a_pi, draws["actor_x0"], cfg["K"],
                                            checkpoint=True).mean(-1)
    return actor_phase(nets, batch, draws, cfg, ctx, ode_q(flow_after), ode_q(None),
                       "flow critic", losses, scales, grads)


EXPECTED_LOSSES = {
    "fql": ["critic_loss", "actor_loss", "bc_flow_loss", "distill_loss", "q_mean", "q_pi_mean"],
    "dfc": ["bellman_mean", "flow_critic_loss", "main_critic_loss", "main_critic_mean",
            "bc_flow_loss", "distill_loss", "q_pi_mean", "actor_loss"],
    "fc": ["bellman_mean", "flow_critic_loss", "bc_flow_loss", "distill_loss", "q_pi_mean",
           "actor_loss"],
    "dc": ["bellman_mean", "main_critic_loss", "main_critic_mean", "bc_flow_loss",
           "distill_loss", "q_pi_mean", "actor_loss"],
}


# ------------------------------------------------------------------------------------------------
# Comparison
# ------------------------------------------------------------------------------------------------
class Checker:
    """Records and prints each comparison; a tensor fails when any element is outside its
    tolerance."""

    def __init__(self, tol):
        self.tol = tol
        self.n = 0
        self.failures = []
        self.worst = {}  # kind -> (fraction of tolerance, name, error, tolerance)
        self.worst_rel = {}  # kind -> (max |trace - ref| / max |ref|, name)

    def _record(self, kind, name, max_err, err, tol, where, per_element=False, ref_max=None):
        """max_err: the largest error; err, tol: at the element nearest its tolerance (the
        same element and one tolerance unless per_element); ref_max: the largest |reference|,
        for the relative error reported per kind."""
        self.n += 1
        if ref_max is not None and ref_max > 0:
            rel = max_err / ref_max
            if kind not in self.worst_rel or rel > self.worst_rel[kind][0]:
                self.worst_rel[kind] = (rel, name)
        frac = err / tol if tol > 0 else (0.0 if err == 0 else float("inf"))
        ok = frac <= 1.0
        if kind not in self.worst or frac > self.worst[kind][0]:
            self.worst[kind] = (frac, name, err, tol)
        if per_element:
            detail = (f"max_err {max_err:.3e}  per-element tol: worst {frac:.3g} of it "
                      f"({err:.3e} vs {tol:.3e})")
        else:
            detail = f"max_err {max_err:.3e}  tol {tol:.3e}  {frac:.3g} of tol"
        print(f"  {'ok  ' if ok else 'FAIL'} {name:44s} {detail}{'  at ' + where if not ok else ''}")
        if not ok:
            self.failures.append((name, err, tol, where))

    def scalar(self, name, got, ref, scale=None):
        """|got - ref| <= LOSS_ATOL + LOSS_RTOL * scale, scale = |ref| unless given."""
        got, ref = float(got), float(ref)
        err = abs(got - ref)
        tol = self.tol["loss_atol"] + self.tol["loss_rtol"] * (abs(ref) if scale is None else float(scale))
        self._record("loss", name, err, err, tol, f"trace {got:.9g}, reference {ref:.9g}",
                     ref_max=abs(ref))

    def tensor(self, kind, name, got, ref, tol_elem=None, slack=None, floor=0.0):
        """tol_elem None: |got - ref| <= GRAD_ATOL + GRAD_RTOL * max(max|ref|, floor) (plus
        `slack` per element when given); else |got - ref| <= tol_elem per element. Returns the
        tolerance used (a float, or a tensor per element)."""
        got = torch.as_tensor(np.array(got, dtype=np.float64))
        ref = ref.detach()
        if tuple(got.shape) != tuple(ref.shape):
            raise TraceError(f"'{name}' has shape {tuple(got.shape)}, expected {tuple(ref.shape)}")
        if not bool(torch.isfinite(got).all()):
            self._record(kind, name, float("inf"), float("inf"), 0.0, "non-finite values in the trace")
            return 0.0
        diff = (got - ref).abs()
        ret = None
        if tol_elem is None:
            ret = self.tol["grad_atol"] + self.tol["grad_rtol"] * max(float(ref.abs().max()), floor)
            if slack is not None:
                ret = ret + slack
                tol_elem = ret
            else:
                tol_elem = torch.full_like(ref, ret)
        i = int((diff / tol_elem).argmax())
        idx = tuple(int(x) for x in np.unravel_index(i, tuple(ref.shape)))
        self._record(kind, name, float(diff.max()), float(diff.flatten()[i]),
                     float(tol_elem.flatten()[i]),
                     f"index {idx}: trace {float(got.flatten()[i]):.9g}, "
                     f"reference {float(ref.flatten()[i]):.9g}",
                     per_element=not isinstance(ret, float), ref_max=float(ref.abs().max()))
        return ret if ret is not None else tol_elem


# ------------------------------------------------------------------------------------------------
# Main
# ------------------------------------------------------------------------------------------------
class ConfigError(Exception):
    """The run config cannot be read (exit 2)."""


def load_run_config(path, proto_dir):
    """The RunConfig text the run was given, parsed with the RunConfig module that
    `protoc --python_out` made from learner/config.proto at build time (under proto_dir)."""
    sys.path.insert(0, proto_dir)
    try:
        from google.protobuf import text_format
        from learner import config_pb2
    except ImportError as e:
        raise ConfigError(f"cannot import the RunConfig module from {proto_dir} ({e}); build the "
                          "tests (it is generated there) and install Debian's python3-protobuf "
                          "(deploy/install-deps.sh does)")
    rc = config_pb2.RunConfig()
    try:
        with open(path, encoding="utf-8") as f:
            text_format.Parse(f.read(), rc)
    except (OSError, text_format.ParseError) as e:
        raise ConfigError(f"{path}: {e}")
    return rc


def read_config(tr, rc):
    """The step's hyperparameters from the run config `rc` (proto2: an unset field reads as its
    schema default), the sizes and precision from the trace. What dfc says its agent used
    (meta_json) is only compared with these: every disagreement is a failure."""
    a = rc.agent
    agent = a.agent
    if agent not in EXPECTED_LOSSES:
        raise TraceError(f"{tr.path}: unknown agent '{agent}' (expected fql, dfc, fc, dc)")
    dtype = tr.m("dtype")
    if dtype not in TOLERANCES:
        raise TraceError(f"{tr.path}: dtype '{dtype}' (expected float32 or float64)")
    cfg = {
        "agent": agent, "dtype": dtype,
        "S": int(tr.m("obs_dim")), "A": int(tr.m("action_dim")), "B": a.batch_size,
        # learner/config.proto: an empty hidden_dims is the paper's [512] x 4
        "hidden": list(a.hidden_dims) or [512, 512, 512, 512],
        "K": a.flow_steps, "gamma": a.discount, "alpha": a.alpha, "tau_target": a.target_tau,
        "normalize_q_loss": a.normalize_q_loss, "tau_per_sample": a.tau_per_sample,
        "b1": OPTAX_ADAM["adam_b1"], "b2": OPTAX_ADAM["adam_b2"],
        "adam_eps": OPTAX_ADAM["adam_eps"],
        "actor_ln": a.actor_layer_norm, "critic_ln": a.critic_layer_norm,
        "lr": {"actor": a.actor_lr, "critic": a.critic_lr},
    }
    if agent == "fql":
        cfg["num_critics"] = a.num_critics
        cfg["q_agg"] = a.q_agg
        if cfg["q_agg"] not in ("mean", "min"):
            raise TraceError(f"{tr.path}: q_agg '{cfg['q_agg']}' (expected mean or min)")
        cfg["main_critic"] = "-"
    else:
        cfg["M"] = a.num_return_samples
        cfg["kappa"] = a.huber_kappa
        cfg["main_critic"] = a.main_critic if agent in ("dfc", "dc") else "-"
        if cfg["main_critic"] not in ("noise", "quantile_head", "-"):
            raise TraceError(f"{tr.path}: main_critic '{cfg['main_critic']}'")
        if agent in ("dfc", "fc"):
            cfg["lr"]["flow"] = a.flow_critic_lr
    return cfg


def meta_disagreements(tr, rc):
    """(key, trace value, expected) for every setting where dfc's meta_json differs from the run
    config, or from optax's Adam and Flax's LayerNorm constants."""
    a = rc.agent
    expected = {"agent": a.agent, "hidden": list(a.hidden_dims) or [512, 512, 512, 512],
                "batch_size": a.batch_size}
    for key in ("actor_layer_norm", "critic_layer_norm", "discount", "target_tau", "alpha",
                "flow_steps", "q_agg", "num_critics", "normalize_q_loss", "actor_lr", "critic_lr",
                "flow_critic_lr", "num_return_samples", "main_critic", "huber_kappa",
                "tau_per_sample"):
        expected[key] = getattr(a, key)
    expected.update(OPTAX_ADAM)
    expected["layer_norm_eps"] = FLAX_LAYER_NORM_EPS
    out = []
    for key, want in expected.items():
        got = tr.m(key)
        if isinstance(want, float):
            same = float(got) == want
        elif isinstance(want, list):
            same = list(got) == want
        else:
            same = got == want
        if not same:
            out.append((key, got, want))
    return out


def net_specs(cfg):
    """(name, input width, output width, layer norm, lr key, online?) per README "Networks"."""
    S, A = cfg["S"], cfg["A"]
    specs = [("bc_flow", S + A + 1, A, cfg["actor_ln"], "actor"),
             ("one_step", S + A, A, cfg["actor_ln"], "actor")]
    agent = cfg["agent"]
    if agent == "fql":
        for k in range(cfg["num_critics"]):
            specs.append((f"critic{k}", S + A, 1, cfg["critic_ln"], "critic"))
    if agent in ("dfc", "fc"):
        specs.append(("flow_critic", S + A + 2, 1, cfg["critic_ln"], "flow"))
    if agent in ("dfc", "dc"):
        if cfg["main_critic"] == "noise":
            specs.append(("main_critic", S + A + 1, 1, cfg["critic_ln"], "critic"))
        else:
            specs.append(("main_critic", S + A, cfg["M"], cfg["critic_ln"], "critic"))
    targets = {"fql": [f"critic{k}" for k in range(cfg.get("num_critics", 0))],
               "dfc": ["flow_critic"], "fc": ["flow_critic"], "dc": ["main_critic"]}[agent]
    return specs, targets


def run(path, config_path, proto_dir, verbose):
    tr = Trace(path)
    rc = load_run_config(config_path, proto_dir)
    cfg = read_config(tr, rc)
    tr.float_dtype = np.dtype(cfg["dtype"])
    tol = TOLERANCES[cfg["dtype"]]
    B, S, A, K = cfg["B"], cfg["S"], cfg["A"], cfg["K"]
    print(f"step_reference: {path}: agent {cfg['agent']}, main_critic {cfg['main_critic']}, "
          f"dtype {cfg['dtype']}, B {B}, S {S}, A {A}, K {K}"
          + (f", M {cfg['M']}" if "M" in cfg else "") + f", hidden {cfg['hidden']}")

    # Networks
    specs, targets = net_specs(cfg)
    nets, lr_of = {}, {}
    for name, din, dout, ln, lr in specs:
        nets[name] = load_mlp(tr, cfg, "before", name, din, dout, ln, grad=True)
        lr_of[name] = cfg["lr"][lr]
        if name in targets:
            nets[name + "_target"] = load_mlp(tr, cfg, "before", name + "_target", din, dout, ln, grad=False)
    known = set(nets)
    for k in tr.keys:
        if k.startswith("before/") and k.split("/")[1] not in known:
            raise TraceError(f"{path}: unexpected network '{k.split('/')[1]}' for agent {cfg['agent']}")

    # Batch and draws
    batch = {"s": tr.t("batch/observations", (B, S)), "s2": tr.t("batch/next_observations", (B, S)),
             "a": tr.t("batch/actions", (B, A)), "r": tr.t("batch/rewards", (B,)),
             "mask": tr.t("batch/masks", (B,))}
    draw_shapes = {"next_eps": (B, A), "bc_x0": (B, A), "bc_t": (B,), "distill_eps": (B, A)}
    if cfg["agent"] != "fql":
        M = cfg["M"]
        draw_shapes["xi_tilde"] = (B, M)
        if cfg["agent"] in ("dfc", "fc"):
            draw_shapes["fm_tau"] = None  # B x M, or B with tau_per_sample off (checked below)
        if cfg["agent"] in ("dfc", "dc") and cfg["main_critic"] == "noise":
            draw_shapes["xi"] = (B, M)
        if cfg["agent"] == "fc":
            draw_shapes["actor_x0"] = (B, M)
    draws = {n: tr.t(f"draw/{n}", shp) for n, shp in draw_shapes.items()}
    draw_failures = []
    if "fm_tau" in draws:
        ft = draws["fm_tau"]
        if tuple(ft.shape) == (B,):
            draws["fm_tau"] = col(ft).expand(B, cfg["M"])
        elif tuple(ft.shape) != (B, cfg["M"]):
            raise TraceError(f"{path}: 'draw/fm_tau' has shape {tuple(ft.shape)}, expected "
                             f"{(B, cfg['M'])} (or {(B,)} with one tau per transition)")
        if not cfg["tau_per_sample"]:
            # [A9] tau_per_sample off: one tau per transition (Algorithm 1 read literally)
            spread = float((draws["fm_tau"] - draws["fm_tau"][:, :1]).abs().max())
            if spread != 0.0:
                draw_failures.append(("draw/fm_tau", spread, 0.0,
                                      "tau_per_sample is false but tau varies within a transition"))
    if cfg["agent"] in ("dfc", "dc") and cfg["main_critic"] == "quantile_head" and tr.has("draw/xi"):
        tr.raw("draw/xi")  # drawn but unused by the head (README "Draws")

    # Adam state
    adam_state = {}
    for name in lr_of:
        m = {pn: tr.t(f"adam_m/{name}/{pn}", nets[name].params[pn].shape) for pn in nets[name].param_names()}
        v = {pn: tr.t(f"adam_v/{name}/{pn}", nets[name].params[pn].shape) for pn in nets[name].param_names()}
        step = tr.raw(f"adam_step/{name}")
        if step.shape != () or not np.issubdtype(step.dtype, np.integer):
            raise TraceError(f"{path}: 'adam_step/{name}' must be an integer scalar")
        adam_state[name] = (m, v, int(step))

    def adam_net(name, grads, full=False):
        """Adam on network `name` with gradients `grads`: its new parameters, and with full also
        |update| and |d(update)/dg| per parameter."""
        m, v, t = adam_state[name]
        out, upd, jac = {}, {}, {}
        for pn in nets[name].param_names():
            out[pn], upd[pn], jac[pn] = adam(
                nets[name].params[pn].detach(), torch.as_tensor(grads[pn]).detach(), m[pn], v[pn],
                t, lr_of[name], cfg["b1"], cfg["b2"], cfg["adam_eps"])
        return (out, upd, jac) if full else out

    ctx = {"adam_net": adam_net, "verbose": verbose, "slack": {},
           "tie_rtol": tol["tie_rtol"], "clip_atol": tol["clip_atol"]}
    step = {"fql": step_fql, "dfc": step_dfc, "fc": step_fc, "dc": step_dc}[cfg["agent"]]
    losses, grads, alternatives = step(nets, batch, draws, cfg, ctx)

    chk = Checker(tol)
    print(f"settings: from {config_path}; Adam and LayerNorm constants from optax and Flax")
    for key, got, want in meta_disagreements(tr, rc):
        print(f"  FAIL meta/{key}: dfc's agent says {got!r}, the run config (or optax / Flax) "
              f"says {want!r}")
        chk.failures.append((f"meta/{key}", float("nan"), float("nan"),
                             f"trace {got!r}, expected {want!r}"))
    for f in draw_failures:
        print(f"  FAIL {f[0]}: {f[3]} (max spread {f[1]:.3e})")
        chk.failures.append(f)
    print("losses:")
    for name in EXPECTED_LOSSES[cfg["agent"]]:
        got = tr.raw(f"loss/{name}")
        chk.scalar(f"loss/{name}", got, losses[name].detach(), losses["_scales"].get(name))
    print("gradients (before Adam):")
    gtol = {}
    for name in lr_of:
        net_scale = max(float(g.abs().max()) for g in grads[name].values())
        for pn in nets[name].param_names():
            gtol[(name, pn)] = chk.tensor("grad", f"grad/{name}/{pn}", tr.raw(f"grad/{name}/{pn}"),
                                          grads[name][pn],
                                          slack=ctx["slack"].get(name, {}).get(pn),
                                          floor=tol["grad_net_floor"] * net_scale)
    print("parameters after the step (Adam; targets: EMA with target_tau):")
    tau = cfg["tau_target"]
    rt, at = tol["param_rtol"], tol["param_atol"]
    for name in lr_of:
        p1, upd, jac = adam_net(name, grads[name], full=True)
        for pn in nets[name].param_names():
            chk.tensor("after", f"after/{name}/{pn}", tr.raw(f"after/{name}/{pn}"), p1[pn],
                       at + rt * (p1[pn].abs() + upd[pn]) + jac[pn] * gtol[(name, pn)])
        if name in targets:
            tn = name + "_target"
            for pn in nets[name].param_names():
                before_t = nets[tn].params[pn].detach()
                ref = tau * p1[pn] + (1.0 - tau) * before_t
                chk.tensor("after", f"after/{tn}/{pn}", tr.raw(f"after/{tn}/{pn}"), ref,
                           at + rt * (ref.abs() + before_t.abs() + tau * (p1[pn].abs() + upd[pn]))
                           + tau * jac[pn] * gtol[(name, pn)])
    print("Adam and EMA on their own: the trace's `after` against this reference's Adam applied to "
          "the trace's own gradient:")
    for name in lr_of:
        g_trace = {pn: torch.from_numpy(np.array(tr.raw(f"grad/{name}/{pn}"), dtype=np.float64))
                   for pn in nets[name].param_names()}
        p1, upd, _ = adam_net(name, g_trace, full=True)
        for pn in nets[name].param_names():
            chk.tensor("adam", f"adam(trace grad)/{name}/{pn}", tr.raw(f"after/{name}/{pn}"),
                       p1[pn], at + rt * (p1[pn].abs() + upd[pn]))
        if name in targets:
            tn = name + "_target"
            for pn in nets[name].param_names():
                before_t = nets[tn].params[pn].detach()
                ref = tau * p1[pn] + (1.0 - tau) * before_t
                chk.tensor("adam", f"adam(trace grad)/{tn}/{pn}", tr.raw(f"after/{tn}/{pn}"), ref,
                           at + rt * (ref.abs() + before_t.abs() + tau * (p1[pn].abs() + upd[pn])))

    if verbose and alternatives:
        print("alternative readings (diagnostic, not checked): how far the trace's one_step "
              "gradient is from each, in units of its tolerance")
        for what, g_alt in alternatives.items():
            worst = max(float((tr.t(f"grad/one_step/{pn}") - g).abs().max())
                        / (tol["grad_atol"] + tol["grad_rtol"] * float(grads["one_step"][pn].abs().max()))
                        for pn, g in g_alt.items())
            print(f"  {what}: {worst:.3g} x tol")

    unused = sorted(k for k in tr.keys - tr.used
                    if k.split("/")[0] in ("loss", "grad", "after", "draw", "batch", "adam_m",
                                           "adam_v", "adam_step", "before"))
    if unused:
        print(f"note: trace members not checked by this reference: {unused}")

    print("worst per kind: " + ", ".join(
        f"{k} {w[1]} {w[2]:.2e} ({w[0]:.3g} of tol)" for k, w in chk.worst.items()))
    print("worst relative error per kind (max |trace - ref| / max |ref| of a tensor): " + ", ".join(
        f"{k} {w[1]} {w[0]:.2e}" for k, w in chk.worst_rel.items()))
    head = f"step_reference: {cfg['agent']} {cfg['main_critic']} {cfg['dtype']}"  # '-': none
    if chk.failures:
        print(f"{head}: {len(chk.failures)} of {chk.n} tensors outside tolerance:")
        for name, err, t, where in chk.failures:
            print(f"  {name}: max error {err:.3e} > tolerance {t:.3e} ({where})")
        return 1
    print(f"{head}: {chk.n} tensors checked, all within tolerance")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trace", help="a step trace written by `dfc trace` (.npz)")
    ap.add_argument("--config", required=True,
                    help="the RunConfig text file the trace was made from (`dfc trace --config`): "
                         "the step's hyperparameters are read from it, not from the trace")
    ap.add_argument("--proto-dir", required=True,
                    help="the folder holding learner/config_pb2.py (`protoc --python_out`; the "
                         "build makes it under BUILD/tests/reference/proto)")
    ap.add_argument("--verbose", action="store_true",
                    help="also evaluate alternative readings of the algorithm (diagnostic)")
    args = ap.parse_args()
    torch.set_default_dtype(REF)
    torch.set_num_threads(max(1, len(os.sched_getaffinity(0))))
    check_fused_kernels()
    try:
        rc = run(args.trace, args.config, args.proto_dir, args.verbose)
    except TraceError as e:
        print(f"step_reference: malformed trace: {e}", file=sys.stderr)
        return 2
    except ConfigError as e:
        print(f"step_reference: cannot read the run config: {e}", file=sys.stderr)
        return 2
    return rc


if __name__ == "__main__":
    sys.exit(main())
