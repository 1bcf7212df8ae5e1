"""Physical sanity: wheel lift-off is reported, energy balances in an undamped crossing.

Energy balance (derivation). The coupled unknowns z = [vehicle DOFs, q] are measured
from static equilibrium on a rigid road, so gravity enters only through the static
axle loads W_i acting on the deck. On a smooth road, with no damping anywhere
(suspension, tyre, bridge), the monolithic system is M z'' + K(t) z = Q(t) with
M = blockdiag(M_v, I), Q = [0; -sum_i phi_i W_i] and the symmetric

    K(t) = blockdiag(K_v - sum k_i e_i e_i^T, Omega^2) + sum_i k_i (e_i - phi_i)(e_i - phi_i)^T,

phi_i = phi(x_i(t)) the mode shapes under wheel i and e_i the axle DOF: the tyre
energy is (k_i / 2)(u_i - w_i)^2 with w_i = phi_i^T q the deck under the wheel. With
E = z'^T M z' / 2 + z^T K(t) z / 2 (kinetic + strain energy of vehicle, tyres and
beam), dE/dt = z'^T Q + z^T K'(t) z / 2, that is

    dE/dt = sum_i [ -W_i w_t(x_i) + F_i^dyn v w_x(x_i) ],   F_i^dyn = k_i (w_i - u_i):

the static axle loads do work on the deck velocity under them (the moving-load work)
and the tyre forces work as their feet slide along the deflected deck (the
time-varying stiffness). Two checks:

1. Newmark average acceleration satisfies exactly (to round-off) the discrete identity
   E_{n+1} - E_n = (z_{n+1} - z_n)^T (Q_n + Q_{n+1}) / 2 + z_n^T (K_{n+1} - K_n) z_{n+1} / 2
   (from v_{n+1} + v_n = 2 (z_{n+1} - z_n) / dt, v_{n+1} - v_n = dt (a_n + a_{n+1}) / 2 and
   M a_n = Q_n - K_n z_n, K symmetric). Tolerance 1e-10 of max E: only round-off.
2. The physical balance, the power above integrated by the trapezoidal rule: the
   time-varying K makes the discrete work differ from the continuous one by O(dt^2)
   (measured: 5.5e-6 of max E at dt = 2 ms, 1.5e-6 at 1 ms). Tolerance 2e-5 of max E
   at dt = 2 ms, and the error must fall at least 3x when dt halves (second order).
"""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core.crossing import crossing
from vbi_cosim.metrics import summary, wheel_lift_off
from vbi_cosim.core.monolithic import simulate, static_crossing
from vbi_cosim.core.presets import teesta
from vbi_cosim.core.results import Result

from .conftest import run_entry_point


# ---------------------------------------------------------------- lift-off

def test_wheel_lift_off_metric_on_a_synthetic_result():
    t = np.arange(5) * 0.1
    arrays = {"front_force": np.array([5.0, 1.0, -2.0, 3.0, 4.0]),
              "rear_force": np.ones(5)}
    r = Result(t, arrays, {"front_force": "N", "rear_force": "N"},
               info={"wheel_names": ["front", "rear"]})
    assert wheel_lift_off(r) == {"front": pytest.approx(0.2), "rear": None}


def test_rough_road_high_speed_lift_off_in_summary_and_console(tmp_path):
    rc, out, err = run_entry_point(["simulate", "--road", "H", "--speed", "120", "--modes",
                                    "4", "--dt", "0.002", "--contact", "linear", "--out",
                                    "out"], cwd=tmp_path)
    assert rc == 0, err
    summary_ = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary_["wheel_lift_off"] is True
    assert any(v is not None for v in summary_["wheel_lift_off_time_s"].values())
    assert "WARNING: wheel lift-off" in out
    data = np.genfromtxt(tmp_path / "out" / "timeseries.csv", delimiter=",", names=True)
    on_span = (data["front_position_m"] >= 0) & (data["front_position_m"] <= 50)
    assert data["front_force_N"][on_span].min() < 0.0      # real lift-off on the span too
    # the default unilateral tyre lets the wheels fly instead: no force below zero
    rc, out, err = run_entry_point(["simulate", "--road", "H", "--speed", "120", "--modes",
                                    "4", "--dt", "0.002", "--out", "uni"], cwd=tmp_path)
    assert rc == 0, err
    uni = json.loads((tmp_path / "uni" / "summary.json").read_text())
    assert uni["contact"] == "unilateral" and uni["lift_offs"] > 0 and "lift-offs" in out
    data = np.genfromtxt(tmp_path / "uni" / "timeseries.csv", delimiter=",", names=True)
    assert data["front_force_N"].min() >= 0.0 and data["rear_force_N"].min() >= 0.0


def test_smooth_road_no_lift_off():
    s = teesta()
    s = replace(s, bridge=replace(s.bridge, modes=4), run=replace(s.run, time_step=0.002))
    c = crossing(s)
    info = summary(simulate(s, c), static_crossing(c))
    assert info["wheel_lift_off"] is False
    assert all(v is None for v in info["wheel_lift_off_time_s"].values())


def test_rough_road_starts_without_a_contact_force_jump():
    s = teesta()
    s = replace(s, bridge=replace(s.bridge, modes=4), road=replace(s.road, road_class="C",
                                                                   seed=1))
    r = simulate(s)
    w = np.asarray(r.info["static_axle_loads"])
    f0 = np.array([r["front_force"][0], r["rear_force"][0]])
    np.testing.assert_allclose(f0, w, rtol=0.01)


# ---------------------------------------------------------------- energy

def undamped_crossing(dt: float, modes: int = 6, speed: float = 25.0):
    s = teesta()
    vehicle = replace(s.vehicle, front_suspension_damping=0.0, rear_suspension_damping=0.0)
    s = replace(s, vehicle=vehicle, bridge=replace(s.bridge, damping_ratio=0.0, modes=modes),
                road=replace(s.road, road_class="none", approach=0.0),
                run=replace(s.run, time_step=dt, speed=speed, extra_time=0.5))
    c = crossing(s)
    return s, c, simulate(s, c)


def energy_budget(dt: float):
    """(E_n, discrete work sum, physical work integral) of an undamped crossing,
    from the Result only (velocities rebuilt with the average-acceleration rule)."""
    s, c, r = undamped_crossing(dt)
    vm, nv, v_speed = c.vehicle, c.vehicle.n_dof, s.run.speed
    assert not np.any(vm.damping) and not np.any(vm.contact_damping)
    z = np.column_stack([r[name] for name in vm.dof_names] + [r["q"]])
    v = np.zeros_like(z)                                   # starts at rest
    for n in range(1, len(z)):
        v[n] = 2.0 * (z[n] - z[n - 1]) / dt - v[n - 1]
    mass = np.diag(np.r_[np.diag(vm.mass), np.ones(c.basis.n_modes)])
    assert np.allclose(vm.mass, np.diag(np.diag(vm.mass)))
    size = mass.shape[0]

    def stiffness(n):
        k = np.zeros((size, size))
        k[:nv, :nv] = vm.stiffness
        k[nv:, nv:] = np.diag(c.basis.omega**2)
        for i, d in enumerate(vm.contact_dof):
            e = np.zeros(size)
            e[d] = 1.0
            e[nv:] = -c.shapes[n, i]
            k += vm.contact_stiffness[i] * np.outer(e, e)
            k[d, d] -= vm.contact_stiffness[i]               # tyre already in K_v
        return k

    def load(n):
        out = np.zeros(size)
        out[nv:] = -c.shapes[n].T @ vm.static_loads
        return out

    ks = [stiffness(n) for n in range(len(z))]
    qs = [load(n) for n in range(len(z))]
    energy = np.array([0.5 * v[n] @ mass @ v[n] + 0.5 * z[n] @ ks[n] @ z[n]
                       for n in range(len(z))])
    discrete = np.cumsum([0.0] + [(z[n + 1] - z[n]) @ (qs[n] + qs[n + 1]) / 2
                                  + 0.5 * z[n] @ (ks[n + 1] - ks[n]) @ z[n + 1]
                                  for n in range(len(z) - 1)])
    q, qd = z[:, nv:], v[:, nv:]
    w = np.einsum("tin,tn->ti", c.shapes, q)
    w_t = np.einsum("tin,tn->ti", c.shapes, qd)
    w_x = np.einsum("tin,tn->ti", c.slopes, q)
    f_dyn = vm.contact_stiffness * (w - z[:, vm.contact_dof])
    power = (-vm.static_loads * w_t + f_dyn * v_speed * w_x).sum(axis=1)
    physical = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * dt)])
    return energy, discrete, physical


def test_undamped_crossing_discrete_energy_identity():
    energy, discrete, _ = energy_budget(2e-3)
    scale = np.max(np.abs(energy))
    assert scale > 100.0                                   # a real exchange of energy [J]
    assert np.max(np.abs(energy - energy[0] - discrete)) < 1e-10 * scale


def test_undamped_crossing_energy_balance_second_order():
    errors = []
    for dt in (2e-3, 1e-3):
        energy, _, physical = energy_budget(dt)
        scale = np.max(np.abs(energy))
        errors.append(np.max(np.abs(energy - energy[0] - physical)) / scale)
    assert errors[0] < 2e-5, errors
    assert errors[0] / errors[1] > 3.0, errors
