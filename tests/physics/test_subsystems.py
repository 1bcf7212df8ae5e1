"""The partitioned subsystems reproduce the monolithic step when iterated."""
from dataclasses import replace

import numpy as np

from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import integrate_vbi
from vbi_cosim.core.newmark import NewmarkCoefficients
from vbi_cosim.core.presets import teesta
from vbi_cosim.core.subsystems import BridgeSubsystem, VehicleSubsystem


def test_iterated_partition_equals_monolithic_on_a_rough_deck():
    s = teesta()
    s = replace(s, road=replace(s.road, road_class="C", seed=3, approach=10.0),
                run=replace(s.run, time_step=4e-3))
    c = crossing(s)
    z, _, _ = integrate_vbi(c)
    co = NewmarkCoefficients(c.dt)
    veh, bri = VehicleSubsystem(c.vehicle, co), BridgeSubsystem(c.basis, co)
    bs = bri.initial_state(c.positions[0], c.vehicle.static_loads)
    vs = veh.initial_state(bri.deflection(bs, c.positions[0]) + c.road[0])
    err = 0.0
    for j in range(1, c.t.size):
        f = veh.contact_forces(vs, bri.deflection(bs, c.positions[j - 1]) + c.road[j - 1])
        for _ in range(100):
            bn = bri.step(bs, c.positions[j], f)
            yc = bri.deflection(bn, c.positions[j]) + c.road[j]
            vn = veh.step(vs, yc)
            f_new = veh.contact_forces(vn, yc)
            done = np.max(np.abs(f_new - f)) < 1e-8
            f = f_new
            if done:
                break
        bs, vs = bri.step(bs, c.positions[j], f), vn
        err = max(err, np.max(np.abs(bs.u - z[j, 4:])) / np.max(np.abs(z[:, 4:])))
    assert err < 1e-9
