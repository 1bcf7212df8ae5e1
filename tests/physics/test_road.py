"""ISO 8608 road profiles against their PSD and the paper's law."""
import numpy as np
import pytest

from vbi_cosim.core.params import Road
from vbi_cosim.core.road import (N0, gd_n0, harmonics, paper_amplitude, psd, random_profile)


def test_class_values_of_iso_8608():
    assert gd_n0("A") == pytest.approx(16e-6) and gd_n0("H") == pytest.approx(262144e-6)
    assert gd_n0("B-C") == pytest.approx(128e-6)            # lower limit of C
    assert psd(N0, "C") == pytest.approx(256e-6)
    assert psd(2 * N0, "C") == pytest.approx(64e-6)         # (n/n0)^-2


@pytest.mark.parametrize("k,cls", [(3, "A-B"), (4, "B-C"), (5, "C-D"), (6, "D-E")])
def test_paper_2k_law_equals_the_boundary_class(k, cls):
    n = np.linspace(0.01, 3.0, 50)
    dn = 0.01
    np.testing.assert_allclose(paper_amplitude(n, dn, k), np.sqrt(2 * psd(n, cls) * dn),
                               rtol=1e-12)
    assert gd_n0(cls) == pytest.approx(2.0 ** (2 * k - 1) * 1e-6)


def test_periodogram_of_one_period_equals_gd_at_every_harmonic():
    road = Road("C", seed=7, wavenumber_min=0.02, wavenumber_max=2.0, sample_spacing=0.05)
    p = random_profile(road)
    r = p.elevation_samples
    n_samples = r.size
    spectrum = np.fft.rfft(r)
    one_sided = 2 * np.abs(spectrum) ** 2 / n_samples**2 / road.wavenumber_min
    n = harmonics(road)
    idx = np.rint(n / road.wavenumber_min).astype(int)
    np.testing.assert_allclose(one_sided[idx], psd(n, "C"), rtol=1e-9)
    outside = np.setdiff1d(np.arange(one_sided.size), idx)
    assert np.max(one_sided[outside]) < 1e-12 * psd(n[-1], "C")


def test_welch_psd_of_a_long_profile_within_statistical_scatter():
    """A long profile (2 km period) analysed in 100 m Welch segments."""
    from scipy.signal import welch
    road = Road("B", seed=3, wavenumber_min=5e-4, wavenumber_max=2.0, sample_spacing=0.1)
    p = random_profile(road)
    f, g = welch(p.elevation_samples, fs=1 / (p.x[1] - p.x[0]), nperseg=1000)
    band = (f >= 0.05) & (f <= 1.5)
    ratio = g[band] / psd(f[band], "B")
    # ~39 averaged segments: each estimate scatters ~ 1/sqrt(39) = 16 %
    assert abs(np.mean(ratio) - 1) < 0.1
    assert np.all((ratio > 0.4) & (ratio < 1.8))


def test_variance_over_realisations_matches_the_integral_of_gd():
    road = Road("A", wavenumber_min=0.01, wavenumber_max=3.0)
    n = harmonics(road)
    variance = np.sum(psd(n, "A") * road.wavenumber_min)   # sum A_i^2 / 2
    values = np.array([random_profile(Road("A", seed=s)).elevation(np.array([12.34]))[0]
                       for s in range(400)])
    se = variance * np.sqrt(2 / values.size)
    assert abs(np.mean(values**2) - variance) < 4 * se


def test_profile_is_reproducible_and_seed_dependent():
    a = random_profile(Road("A-B", seed=1)).elevation(np.linspace(-60, 60, 9))
    b = random_profile(Road("A-B", seed=1)).elevation(np.linspace(-60, 60, 9))
    c = random_profile(Road("A-B", seed=2)).elevation(np.linspace(-60, 60, 9))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_smooth_road_is_zero():
    p = random_profile(Road("none"))
    assert np.all(p.elevation(np.linspace(-100, 100, 11)) == 0)


def test_nyquist_limit_is_enforced():
    with pytest.raises(ValueError, match="wavenumber_max"):
        Road("A", wavenumber_max=5.0, sample_spacing=0.2)


def test_elevation_is_numpy_interp_bit_for_bit_periodic_and_measured():
    from vbi_cosim.core.road import RoadProfile
    rng = np.random.default_rng(3)
    p = random_profile(Road(road_class="E", seed=5))
    x = np.concatenate([rng.uniform(-250.0, 400.0, 5000), [-1e-20, 0.0, p.period, 2 * p.period]])
    assert np.array_equal(p.elevation(x), np.interp(x, p.x, p.elevation_samples,
                                                    period=p.period))
    xm = np.sort(rng.uniform(-40.0, 80.0, 300))
    m = RoadProfile(x=xm, elevation_samples=rng.standard_normal(300), period=None)
    x = np.concatenate([rng.uniform(-50.0, 90.0, 5000), xm, [xm[0], xm[-1]]])
    assert np.array_equal(m.elevation(x), np.interp(x, xm, m.elevation_samples))


def test_elevation_of_a_periodic_profile_not_starting_at_zero_is_interpolate():
    """The lookup (np.interp of the wrapped points) is ``interpolate`` bit for
    bit, and np.interp with its own period handling (which reduces the samples'
    x modulo the period: other round-off) to 1e-12."""
    from vbi_cosim.core.road import RoadProfile, interpolate
    rng = np.random.default_rng(4)
    xs = 2.0 + np.sort(rng.uniform(0.0, 9.0, 40))
    p = RoadProfile(x=xs, elevation_samples=rng.standard_normal(40), period=10.0)
    x = np.concatenate([rng.uniform(-30.0, 40.0, 3000), xs, xs + 10.0, [2.0 - 1e-15, 12.0]])
    np.testing.assert_allclose(p.elevation(x), np.interp(x, xs, p.elevation_samples,
                                                         period=10.0), rtol=0, atol=1e-12)
    grid = p.grid
    assert np.array_equal(p.elevation(x),
                          interpolate(grid.extend(p.elevation_samples), grid.locate(x))[0])


def test_slope_is_that_of_the_interval_right_of_x():
    from vbi_cosim.core.road import RoadProfile
    xs = np.array([0.0, 1.0, 3.0, 4.0])
    rs = np.array([0.0, 2.0, 1.0, 5.0])
    m = RoadProfile(x=xs, elevation_samples=rs, period=None)
    x = np.array([-1.0, 0.0, 0.5, 1.0, 2.9, 3.5, 4.0, 6.0])
    np.testing.assert_array_equal(m.slope(x), [2.0, 2.0, 2.0, -0.5, -0.5, 4.0, 0.0, 0.0])
    periodic = RoadProfile(x=xs, elevation_samples=rs, period=5.0)   # 4 -> 5 back to r = 0
    np.testing.assert_array_equal(periodic.slope(x + 5.0), [-5.0, 2.0, 2.0, -0.5, -0.5, 4.0,
                                                            -5.0, -0.5])
    np.testing.assert_array_equal(periodic.elevation([4.5, 9.5, -0.5]), [2.5, 2.5, 2.5])


def test_interpolate_of_stacked_samples_is_each_profile_alone():
    from vbi_cosim.core.road import interpolate, random_profiles
    profiles = random_profiles(Road(road_class="C", seed=0), [1, 2, 3])
    x = np.random.default_rng(0).uniform(-60.0, 120.0, (400, 2))
    grid = profiles[0].grid
    samples = grid.extend(np.stack([p.elevation_samples for p in profiles], axis=-1))
    value, slope = interpolate(samples, grid.locate(x))
    for i, p in enumerate(profiles):
        assert np.array_equal(value[..., i], p.elevation(x))
        assert np.array_equal(slope[..., i], p.slope(x))
