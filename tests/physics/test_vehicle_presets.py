"""Vehicle presets: static axle loads by hand, against the design codes, and the
indeterminate 5-axle truck against a Lagrange-multiplier solution of its pin."""
import numpy as np
import pytest
import scipy.linalg

from vbi_cosim.core.params import GRAVITY, HalfCar, PlanarVehicle
from vbi_cosim.core.presets import VEHICLE_PRESETS, eu_5_axle, hl93_truck, hs20_44, vehicle_preset
from vbi_cosim.core.vehicle import planar_matrices, static_axle_loads, vehicle_model


def determinate_loads_by_hand(v: PlanarVehicle) -> np.ndarray:
    """Trailer on pin + one axle, tractor on two axles under its weight and the pin
    load: lever rule body by body [N]."""
    tractor, trailer = v.bodies
    (c,) = trailer.axles
    e, d = v.pin_trailer, c.position
    pin = trailer.mass * (0.0 - d) / (e - d)
    w3 = trailer.mass - pin + c.mass
    a, b = tractor.axles
    span = a.position - b.position
    w1 = (tractor.mass * (0.0 - b.position) + pin * (v.pin_tractor - b.position)) / span
    w2 = tractor.mass + pin - w1
    return GRAVITY * np.array([w1 + a.mass, w2 + b.mass, w3])


@pytest.mark.parametrize("make, code_loads, spacings", [
    (hs20_44, [35.6e3, 142.3e3, 142.3e3], [4.27, 4.27]),
    (hl93_truck, [35e3, 145e3, 145e3], [4.3, 4.3]),
])
def test_design_trucks_carry_the_code_axle_loads(make, code_loads, spacings):
    v = make()
    by_hand = determinate_loads_by_hand(v)
    np.testing.assert_allclose(by_hand, code_loads, rtol=1e-12)
    np.testing.assert_allclose(static_axle_loads(v), code_loads, rtol=1e-12)
    model = vehicle_model(v)
    np.testing.assert_allclose(np.diff(model.axle_offset), spacings, rtol=1e-12)
    assert model.wheel_names == ("axle1", "axle2", "axle3") and v.n_dof == 6
    # the centres of mass lie between the supports of each body
    tractor, trailer = v.bodies
    assert tractor.axles[1].position < 0 < tractor.axles[0].position
    assert trailer.axles[0].position < 0 < v.pin_trailer


def test_eu_5_axle_loads_balance_the_bodies_and_match_a_multiplier_solution():
    """Indeterminate (pin + tridem): solve the unconstrained system with the pin
    as a Lagrange multiplier, [K_f G^T; G 0] [z; lambda] = [f; 0], and compare
    the tyre forces; the multiplier is the pin force."""
    v = eu_5_axle()
    tractor, trailer = v.bodies
    assert sum(b.mass for b in v.bodies) + sum(a.mass for a in v.axles) == 40000.0
    axles = v.axles
    na = len(axles)
    n = 4 + na
    kf = np.zeros((n, n))
    i = 0
    for k, body in enumerate(v.bodies):
        for a in body.axles:
            e = np.zeros(n)
            e[2 * k], e[2 * k + 1], e[4 + i] = 1.0, a.position, -1.0
            kf += a.suspension_stiffness * np.outer(e, e)
            kf[4 + i, 4 + i] += a.tyre_stiffness
            i += 1
    g = np.zeros(n)                                  # y_1 + d_p th_1 - y_2 - e_p th_2 = 0
    g[:4] = [1.0, v.pin_tractor, -1.0, -v.pin_trailer]
    f = np.zeros(n)
    f[0], f[2] = -tractor.mass * GRAVITY, -trailer.mass * GRAVITY
    f[4:] = [-a.mass * GRAVITY for a in axles]
    sol = np.linalg.solve(np.block([[kf, g[:, None]], [g[None, :], np.zeros((1, 1))]]),
                          np.append(f, 0.0))
    tyres = np.array([a.tyre_stiffness for a in axles])
    expected = -tyres * sol[4:n]
    np.testing.assert_allclose(static_axle_loads(v), expected, rtol=1e-10)
    assert static_axle_loads(v).sum() == pytest.approx(40000.0 * GRAVITY, rel=1e-12)
    # the multiplier is the pin force: it balances the trailer with its axles
    pin = abs(sol[-1])
    sprung = expected[2:] - GRAVITY * np.array([a.mass for a in trailer.axles])
    assert pin + sprung.sum() == pytest.approx(trailer.mass * GRAVITY, rel=1e-10)


def test_presets_are_named_cited_and_positive_definite():
    assert list(VEHICLE_PRESETS) == ["h20-44", "hs20-44", "hl93-truck", "eu-5-axle"]
    assert isinstance(vehicle_preset("h20-44"), HalfCar)
    for name, p in VEHICLE_PRESETS.items():
        v = p.vehicle()
        assert len(p.citation) > 80 and p.description
        if isinstance(v, PlanarVehicle):
            assert v.name == name and v.citation == p.citation
            m, _, k = planar_matrices(v)
            lam = scipy.linalg.eigh(k, m, eigvals_only=True)
            f = np.sqrt(lam) / (2 * np.pi)
            assert 0.5 < f[0] < 3.0 and 5.0 < f[-1] < 20.0, (name, f)
    assert "Assumed" in VEHICLE_PRESETS["hs20-44"].citation
    assert "SoftwareX" in VEHICLE_PRESETS["eu-5-axle"].citation
    with pytest.raises(ValueError, match="allowed: h20-44"):
        vehicle_preset("hs20")
