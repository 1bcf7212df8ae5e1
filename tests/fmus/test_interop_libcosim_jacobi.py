"""The exported SSP in libcosim (a third-party master) against OUR master
in its non-iterative Jacobi mode at the same communication step.

Why the two must agree to round-off, not just to 0.1 %: libcosim's
``fixed_step_algorithm`` (all slaves share one step) transfers, before every
``doStep(t_n, h)``, the outputs each slave had after the previous step (its
t_n values) to the connected inputs, then steps every slave from t_n. That is
Jacobi coupling with constant (zero-order-hold) extrapolation and the inputs set
before doStep -- exactly ``master.Execution(coupling="jacobi",
extrapolation="constant")`` (``Jacobi.step``: ``extrapolator.predict()`` of
order 0 = the t_n outputs, ``set_inputs``, ``do_step``). In initialisation both
propagate the connected values before ``fmi2ExitInitializationMode`` (libcosim
does one set/get pass per slave, like ``Execution._initialize``), so the t0
inputs (the road elevation under the wheels at x = -approach) are the same too.
The only remaining difference is libcosim's integer-nanosecond clock (t_n =
n * 10 000 000 ns / 1e9 s instead of our t0 + n h), which moves the axle
positions by ~1e-15 m: measured 4e-14 of the peak on the midspan deflection and
1e-14 on the contact forces (10 ms, 4 modes, class C road, 5 m approach).

The sensitivity check at the end shows the comparison can fail: with linear
extrapolation (not libcosim's configuration) our Jacobi run moves by 4.7 % of
the peak on the midspan deflection and ~40 % on the contact forces at this
coarse step, and Gauss-Seidel by 1.5 % / 24 %.
"""
import dataclasses

import numpy as np
import pytest

pytest.importorskip("libcosimpy")

H = 0.01
SIGNALS = (("midspan_deflection", "midspan_displacement", "bridge.midspan_deflection"),
           ("axle1_contact_force", "front_force", "vehicle.axle1_contact_force"),
           ("axle2_contact_force", "rear_force", "vehicle.axle2_contact_force"))


def _scenario():
    """Teesta + H20-44 made cheap and not trivial: 10 elements, 4 modes, a class C
    road (the RoadProfile FMU matters and the contact forces vary by ~40 %),
    5 m approach, 10 ms (272 steps)."""
    from vbi_cosim.core.presets import teesta
    s = teesta()
    return dataclasses.replace(
        s, bridge=dataclasses.replace(s.bridge, modes=4, elements=10),
        road=dataclasses.replace(s.road, road_class="C", seed=3, approach=5.0),
        run=dataclasses.replace(s.run, time_step=H))


@pytest.fixture(scope="module")
def runs(built, tmp_path_factory):
    from libcosim_run import run_ssp
    from vbi_cosim.fmus.ssp_export import write_ssp
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from vbi_cosim.master import Execution, ProgressBar, load_ssp
    from vbi_cosim.master.vbi import crossing_steps

    log_output_level(CosimLogLevel.WARNING)
    scenario = _scenario()
    ssp = write_ssp(tmp_path_factory.mktemp("interop-ssp") / "system.ssp", scenario)
    n = crossing_steps(scenario, H)
    third_party = run_ssp(ssp, H, n * H)
    # the SAME archive through our SSP loader and master, libcosim's configuration
    ours = Execution(load_ssp(ssp), step=H, stop_time=n * H, coupling="jacobi",
                     extrapolation="constant", observers=[ProgressBar(enabled=False)]).run()
    return scenario, n, third_party, ours


def test_same_time_grid(runs):
    _, n, lc, ours = runs
    assert ours.success, ours.message
    assert len(lc["t"]) == n == len(ours.t) - 1
    # libcosim does not record t = 0; its samples are our rows 1..N
    np.testing.assert_allclose(lc["t"], ours.t[1:], rtol=0, atol=1e-12)


@pytest.mark.parametrize("lc_name, _unused, port", SIGNALS)
def test_libcosim_equals_our_jacobi_within_0_1_percent_of_the_peak(runs, lc_name, _unused,
                                                                   port):
    _, _, lc, ours = runs
    a = np.asarray(lc[lc_name])
    b = np.asarray(ours[port])[1:]
    peak = np.abs(b).max()
    assert peak > 0 and np.all(np.isfinite(a))
    err = np.abs(a - b).max() / peak
    assert err < 1e-3, (port, err)                  # the criterion
    assert err < 1e-9, (port, err)                  # same algorithm: round-off only
    assert abs(np.abs(a).max() / peak - 1) < 1e-9   # the peaks themselves


def test_the_packaged_cosim_solver_in_jacobi_mode_is_the_same_run(runs, built):
    """``master.vbi.simulate(coupling="jacobi")`` (the ``cosim`` solver) with the
    road from the RoadProfile FMU builds the same system as the SSP."""
    from vbi_cosim.master.vbi import simulate
    scenario, _, lc, _ = runs
    r = simulate(scenario, coupling="jacobi", step=H, extrapolation="constant",
                 roughness_from="fmu")
    assert r.success, r.message
    for lc_name, name, _ in SIGNALS:
        b = np.asarray(r[name])[1:]
        assert np.abs(np.asarray(lc[lc_name]) - b).max() < 1e-9 * np.abs(b).max(), name


@pytest.mark.parametrize("options", [dict(coupling="jacobi", extrapolation="linear"),
                                     dict(coupling="gauss-seidel")])
def test_a_different_configuration_is_detected(runs, built, options):
    """The comparison is sharp: any other coupling configuration misses the 0.1 %."""
    from vbi_cosim.master.vbi import simulate
    scenario, _, lc, _ = runs
    r = simulate(scenario, step=H, roughness_from="fmu",
                 fmu_dir=next(iter(built.values())).parent, **options)
    worst = max(np.abs(np.asarray(lc[lc_name]) - np.asarray(r[name])[1:]).max()
                / np.abs(np.asarray(r[name])).max() for lc_name, name, _ in SIGNALS)
    assert worst > 1e-2, (options, worst)
