"""The solver of the hypotheses: the coupled system assembled here, not in
``monolithic``, because several hypotheses change what the core keeps consistent (a
non-symmetric vehicle matrix, the roughness placed on the wrong rows, inertia
coupling with a time-varying mass matrix). For each step j,

    M_j z'' + C_j z' + K_j z = L_j [1, r_j],   z = [y_s, theta, y_t1, y_t2, q_1..q_N],

solved by Newmark (the run's beta, gamma) with all realisations as the columns of
one state matrix. With the ``correct`` hypothesis this is the equation set of
``monolithic.coupled_system_at`` and reproduces the study's numbers to round-off
(tests/study/test_hypotheses.py).

Forces on the deck are always those of the paper's eqs. 20-21,
F_i = W_i + k_ti (y_ci - y_ti) with y_ci = w(x_i) + r(x_i) (the paper computes them so).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...montecarlo.seeds import profiles_for_seeds
from ...core.coupled import OPERATOR_CHUNK
from ...core.crossing import crossing
from ...metrics import deflection_maxima
from ...core.modal import modal_basis
from ...core.monolithic import static_crossing
from ...core.newmark import NewmarkCoefficients, step_operators
from ...core.params import GRAVITY, Scenario
from .. import paper
from ...core.road import realisation_seeds
from .models import HYPOTHESES, Hypothesis, hypothesis_scenario, vehicle_matrices


def system_stacks(c, v: Hypothesis, steps, mv, cv, kv):
    """M_j, C_j, K_j (stacked over ``steps``) and the load split L_j (Q_j = L_j [1, r_j])."""
    car = c.scenario.vehicle
    veh, basis = c.vehicle, c.basis
    nv, nb, nw = mv.shape[0], basis.n_modes, veh.n_wheels
    n = nv + nb
    phi = c.shapes[steps]                                 # (nt, nw, N)
    nt = phi.shape[0]
    kt, d, w = veh.contact_stiffness, veh.contact_dof, veh.static_loads
    rrow = d if v.roughness_rows == "correct" else d - 1
    m = np.zeros((nt, n, n))
    m[:, :nv, :nv] = mv
    m[:, nv:, nv:] = np.eye(nb)
    cm = np.zeros((n, n))
    cm[:nv, :nv] = cv
    cm[nv:, nv:] = np.diag(2.0 * basis.damping_ratio * basis.omega)
    k = np.zeros((nt, n, n))
    k[:, :nv, :nv] = kv
    k[:, nv:, nv:] = np.diag(basis.omega**2)
    load = np.zeros((nt, n, 1 + nw))
    load[:, nv:, 0] = -np.einsum("tin,i->tn", phi, w)
    a1, a2 = car.front_axle_distance, car.rear_axle_distance
    a = a1 + a2
    ms, j = car.body_mass, car.pitch_inertia
    inertia = np.array([[a2 * ms / a, j / a, car.front_axle_mass, 0.0],
                        [a1 * ms / a, -j / a, 0.0, car.rear_axle_mass]])
    for i in range(nw):
        p = phi[:, i]                                     # (nt, N)
        k[:, d[i], nv:] -= kt[i] * p
        load[:, rrow[i], 1 + i] += kt[i]
        if v.coupling == "stiffness":
            k[:, nv:, d[i]] -= kt[i] * p
            k[:, nv:, nv:] += kt[i] * p[:, :, None] * p[:, None, :]
            if v.bridge_roughness:
                load[:, nv:, 1 + i] -= kt[i] * p
        elif v.coupling == "inertia":
            m[:, nv:, :nv] += p[:, :, None] * inertia[i][None, None, :]
        else:
            raise ValueError(f"coupling {v.coupling!r}: unknown")
    return m, cm, k, load


def march_maxima(c, v: Hypothesis, road: np.ndarray) -> dict:
    """Maxima (per realisation) of a variant's crossing; road (n_t, n_w, R)."""
    car = c.scenario.vehicle
    mv, cv, kv = vehicle_matrices(v, car)
    veh, basis = c.vehicle, c.basis
    nv, n, nw = mv.shape[0], mv.shape[0] + basis.n_modes, veh.n_wheels
    co = NewmarkCoefficients(c.dt, c.scenario.run.beta, c.scenario.run.gamma)
    r_count = road.shape[-1]
    m0, cm, k0, l0 = system_stacks(c, v, np.array([0]), mv, cv, kv)
    q0 = l0[0] @ np.concatenate([np.ones((1, r_count)), road[0]], axis=0)   # (n, R)
    z0 = np.zeros((n, r_count))
    if v.start == "equilibrium":
        z0 = np.linalg.solve(k0[0], q0)
    elif v.start == "unloaded":
        gm = GRAVITY * np.diag(mv).copy()
        gm[1] = 0.0
        z0[:nv] = np.linalg.solve(kv, gm)[:, None]
    elif v.start != "rest":
        raise ValueError(f"start {v.start!r}: unknown")
    a0 = np.linalg.solve(m0[0], q0 - k0[0] @ z0)
    x = np.zeros((3 * n + 1 + nw, r_count))
    x[:n], x[2 * n:3 * n], x[3 * n] = z0, a0, 1.0
    mid = basis.shapes(np.array([basis.span / 2]))[0]
    kt, d, w = veh.contact_stiffness, veh.contact_dof, veh.static_loads
    out = {"midspan": np.full(r_count, -np.inf), "lift_off": np.zeros(r_count, bool)}
    for name in veh.wheel_names:
        out[name] = np.full(r_count, -np.inf)
        out[f"force_{name}"] = np.full(r_count, -np.inf)

    def reduce(zs, js):
        q = zs[:, nv:]                                    # (nt, N, R)
        out["midspan"] = np.maximum(out["midspan"], np.max(-np.einsum("n,tnr->tr", mid, q), 0))
        deck = np.einsum("tin,tnr->tir", c.shapes[js], q)
        force = w[None, :, None] + kt[None, :, None] * (deck + road[js] - zs[:, d])
        for i, name in enumerate(veh.wheel_names):
            out[name] = np.maximum(out[name], np.max(-deck[:, i], 0))
            out[f"force_{name}"] = np.maximum(out[f"force_{name}"], np.max(force[:, i], 0))
        out["lift_off"] |= np.any(force < 0.0, axis=(0, 1))

    reduce(x[None, :n], np.array([0]))
    ns = 3 * n
    for a in range(1, c.t.size, OPERATOR_CHUNK):
        steps = np.arange(a, min(a + OPERATOR_CHUNK, c.t.size))
        t = step_operators(co, *system_stacks(c, v, steps, mv, cv, kv))
        zs = np.empty((steps.size, n, r_count))
        for idx, (j, tj) in enumerate(zip(steps, t)):
            x[ns + 1:] = road[j]
            x[:ns] = tj @ x
            zs[idx] = x[:n]
        reduce(zs, steps)
    return out


def _static(scenario: Scenario, basis) -> dict:
    """Static maxima (midspan, front, rear) [m] of the variant's static reference on
    a fine grid (1 ms), whatever the variant's time step."""
    fine = replace(scenario, road=replace(scenario.road, road_class="none"),
                   run=replace(scenario.run, time_step=min(scenario.run.time_step, 1e-3)))
    return deflection_maxima(static_crossing(crossing(fine, basis=basis)))


def run_hypothesis(base: Scenario, v: Hypothesis, seeds, speeds=paper.SPEEDS_KMH) -> dict:
    """speed -> {"im_front", "im_rear", "force_front", "force_rear": arrays (R,) in
    fractions, "lift_off": count, "static": {...}}."""
    res = {}
    for speed in speeds:
        s = hypothesis_scenario(base, v, speed)
        basis = modal_basis(s.bridge)
        profiles = profiles_for_seeds(s, seeds)
        c = crossing(s, profile=profiles[0], basis=basis)
        road = np.stack([p.elevation(c.positions) for p in profiles], axis=-1)
        mx = march_maxima(c, v, road)
        sta = _static(s, basis)
        w = c.vehicle.static_loads
        row = {"static": sta, "lift_off": int(np.sum(mx["lift_off"]))}
        for i, name in enumerate(c.vehicle.wheel_names):
            ref = paper.PAPER_STATIC_DEFLECTION if v.reference == "6.1mm" else sta[name]
            row[f"im_{name}"] = mx[name] / ref - 1.0
            row[f"force_{name}"] = mx[f"force_{name}"] / w[i] - 1.0
            row[f"deflection_{name}"] = mx[name]
        row["im_midspan"] = mx["midspan"] / (paper.PAPER_STATIC_DEFLECTION
                                             if v.reference == "6.1mm" else sta["midspan"]) - 1
        res[speed] = row
    return res


def run_hypotheses(base: Scenario, realisations: int = 20, seed: int = 2021,
                   hypotheses=HYPOTHESES, speeds=paper.SPEEDS_KMH,
                   progress: bool = False) -> dict:
    """Every hypothesis over the same seeds (common random numbers): name ->
    run_hypothesis; ``progress``: a progress bar by hypothesis."""
    from tqdm import tqdm

    seeds = realisation_seeds(seed, realisations)
    bar = tqdm(hypotheses, desc="hypotheses", unit="hypothesis", disable=not progress,
               dynamic_ncols=True)
    return {v.name: run_hypothesis(base, v, seeds, speeds) for v in bar}
