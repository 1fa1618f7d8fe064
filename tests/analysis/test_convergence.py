"""Grid Convergence Index of Celik et al. (2008) (analysis/convergence.py).

Truths: series f(h) = f0 + C h^p with known order p and limit f0 (uniform and non-uniform refinement
ratios), for which the GCI procedure must return p, f0 and the band 1.25 |f0 - f_k| exactly; and
series that oscillate or diverge by construction, whose band must cover every level.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.convergence import (SAFETY_THREE, SAFETY_TWO, UNOBSERVED, combine, combined_extrapolation,
                                  estimate, solve_order, trajectory_band, worst)

F0, C = 20.0, -35.0


def series(hs, p, f0=F0, c=C):
    return [f0 + c * h ** p for h in hs]


@pytest.mark.parametrize("p", [1.0, 2.0])
@pytest.mark.parametrize("hs", [[0.0125, 0.025, 0.05],          # uniform r = 2 (dlm's d/h = 16, 8, 4)
                                [0.1, 0.14, 0.2, 0.3],          # cfddem's four meshes, r = 1.4, 1.43, 1.5
                                [0.01, 0.012, 0.024]])          # r21 = 1.2, r32 = 2
def test_monotone_series_recovers_order_limit_and_band(p, hs):
    vals = series(hs, p)
    e = estimate(hs[::-1], vals[::-1], assumed_order=1.0)      # level order does not matter
    assert e.convergence == "monotone" and e.order_source == "observed"
    assert e.observed_order == pytest.approx(p, rel=1e-8)
    assert e.extrapolated == pytest.approx(F0, rel=1e-10)
    assert e.safety == SAFETY_THREE
    # exact error of the finest of the (finest three) levels, times Fs = 1.25
    assert e.band == pytest.approx(1.25 * abs(C) * hs[0] ** p, rel=1e-7)
    # the production run may be a coarser level: its band is 1.25 |f0 - f_k| (Roache's GCI_coarse)
    for h in hs:
        assert e.band_at(h) == pytest.approx(1.25 * abs(C) * h ** p, rel=1e-7)
    assert e.band_at(0.777) != e.band_at(0.777)             # not a level: nan


def test_non_uniform_ratios_need_the_fixed_point_iteration():
    # r21 = 1.2, r32 = 2, p = 1.5: the explicit uniform-ratio formula ln(eps32/eps21)/ln r21 is far off
    hs, p = [0.01, 0.012, 0.024], 1.5
    f1, f2, f3 = series(hs, p)
    naive = math.log((f3 - f2) / (f2 - f1)) / math.log(hs[1] / hs[0])
    assert abs(naive - p) > 1.0
    assert solve_order(f2 - f1, f3 - f2, 1.2, 2.0) == pytest.approx(p, rel=1e-9)


def test_shrinking_changes_can_still_be_divergent_with_non_uniform_ratios():
    # eps32/eps21 = 2 looks convergent, but after a small step (r21 = 1.2) following a large one
    # (r32 = 2) an error C h^p with p > 0 needs eps32/eps21 > ln 2 / ln 1.2 = 3.8
    hs = [0.01, 0.012, 0.024]
    vals = [10.0, 10.1, 10.3]
    e = estimate(hs, vals, assumed_order=1.0)
    assert e.convergence == "divergent"
    assert e.band >= 0.3 - 1e-12                                 # the range of the levels


def test_oscillatory_series_gets_the_spread_of_its_levels():
    hs = [0.025, 0.05, 0.1]
    vals = [19.0, 20.0, 18.5]                                    # eps21 = +1, eps32 = -1.5
    e = estimate(hs, vals, assumed_order=2.0)
    assert e.convergence == "oscillatory" and math.isnan(e.observed_order)
    assert e.band == pytest.approx(1.5)                          # range of the levels
    # the medium level: at least the two-level band of the finest pair with the assumed order,
    # 3 |f_ext - f2| with f_ext = 19 + (19 - 20)/(2^2 - 1)
    assert e.band_at(0.05) == pytest.approx(3 * abs(19 - 1 / 3 - 20))


@pytest.mark.parametrize("p_assumed", [1.0, 2.0])
def test_divergent_series_never_gets_a_narrow_band(p_assumed):
    hs = [0.025, 0.05, 0.1]
    vals = [1.3, 1.1, 1.0]                                       # changes grow under refinement
    e = estimate(hs, vals, assumed_order=p_assumed)
    assert e.convergence == "divergent"
    # Celik's eq. (3a) with its outer |.| would report p = |ln 0.5| / ln 2 = 1 and a GCI of
    # 1.25 * 0.2 / (2 - 1) = 0.25 -- narrower than the levels' own spread of 0.3
    celik_abs = 1.25 * 0.2 / (2 ** 1 - 1)
    assert e.band > celik_abs
    assert e.band >= 0.3 - 1e-12
    two = estimate(hs[:2], vals[:2], assumed_order=p_assumed)
    assert e.band >= two.band - 1e-12


def test_random_non_monotone_series_cover_every_level():
    rng = np.random.default_rng(7)
    hs = [0.0125, 0.025, 0.05]
    n_checked = 0
    for _ in range(2000):
        vals = list(rng.normal(10.0, 1.0, 3))
        e = estimate(hs, vals, assumed_order=2.0)
        if e.convergence == "monotone":
            continue
        n_checked += 1
        for h, v in zip(hs, vals):                      # the band of any level reaches every other level
            assert abs(v - vals[0]) <= e.band_at(hs[0]) + 1e-12
            assert e.band_at(h) >= max(vals) - min(vals) - 1e-12
        assert e.band >= estimate(hs[:2], vals[:2], assumed_order=2.0).band - 1e-12
    assert n_checked > 500


def test_two_levels_use_the_assumed_order_and_safety_three():
    hs = [0.025, 0.05]
    vals = series(hs, 2.0)
    e = estimate(hs, vals, assumed_order=2.0)
    assert e.convergence == UNOBSERVED and e.order_source == "assumed" and e.safety == SAFETY_TWO
    assert math.isnan(e.observed_order)
    assert e.extrapolated == pytest.approx(F0, rel=1e-12)        # the assumed order is right here
    assert e.band == pytest.approx(3.0 * abs(C) * 0.025 ** 2, rel=1e-10)
    assert e.band_at(0.05) == pytest.approx(3.0 * abs(C) * 0.05 ** 2, rel=1e-10)
    with pytest.raises(ValueError, match="assumed order"):
        estimate(hs, vals)


def test_degenerate_equal_values():
    e = estimate([0.1, 0.2, 0.4], [5.0, 5.0, 5.0], assumed_order=1.0)
    assert e.convergence == "monotone" and e.band == 0.0 and e.extrapolated == 5.0
    e = estimate([0.1, 0.2, 0.4], [5.0, 5.0 + 1e-15, 5.0], assumed_order=1.0)    # round-off
    assert e.band == 0.0
    e = estimate([0.1, 0.2], [5.0, 5.0], assumed_order=1.0)
    assert e.band == 0.0
    # an exactly repeated fine pair under a different coarse level: not a converged value
    e = estimate([0.1, 0.2, 0.4], [5.0, 5.0, 6.0], assumed_order=1.0)
    assert e.convergence == "oscillatory" and e.band == pytest.approx(1.0)
    e = estimate([0.1, 0.2, 0.4], [4.0, 5.0, 5.0], assumed_order=1.0)
    assert e.convergence == "divergent" and e.band >= 1.0


def test_single_level_and_missing_values_give_no_band():
    assert math.isnan(estimate([0.1], [3.0], assumed_order=1.0).band)
    e = estimate([0.1, 0.2, 0.4], [float("nan"), 5.0, 6.0], assumed_order=1.0)
    assert e.levels == 2 and math.isnan(e.band_at(0.1)) and e.band_at(0.2) > 0


def test_order_above_the_formal_order_is_capped_and_widens_the_band():
    hs = [0.025, 0.05, 0.1]
    vals = series(hs, 3.0)
    free = estimate(hs, vals, assumed_order=2.0)
    capped = estimate(hs, vals, assumed_order=2.0, order_max=2.0)
    assert free.observed_order == pytest.approx(3.0) and capped.observed_order == pytest.approx(3.0)
    assert capped.order == 2.0 and capped.order_source == "capped"
    assert capped.band > free.band


def test_bad_levels_are_refused():
    with pytest.raises(ValueError, match="same spacing"):
        estimate([0.1, 0.1, 0.2], [1, 2, 3], assumed_order=1.0)
    with pytest.raises(ValueError, match="positive"):
        estimate([0.0, 0.1], [1, 2], assumed_order=1.0)
    with pytest.raises(ValueError, match="assumed order"):
        estimate([0.1, 0.2], [1, 2], assumed_order=-1.0)


def test_axes_combine_in_quadrature_and_add_their_corrections():
    assert combine([3.0, 4.0]) == pytest.approx(5.0)
    assert math.isnan(combine([3.0, float("nan")]))
    # f(h, dt) = f0 + a h^2 + b dt: the space study at dt0 and the time study at h0 correct the
    # production value f(h0, dt0) by a h0^2 and b dt0 each
    f0, a, b, h0, dt0 = 10.0, 50.0, -300.0, 0.025, 1e-3
    f = lambda h, dt: f0 + a * h ** 2 + b * dt
    sp = estimate([h0 / 2, h0, 2 * h0], [f(h0 / 2, dt0), f(h0, dt0), f(2 * h0, dt0)], 2.0)
    tm = estimate([dt0 / 4, dt0 / 2, dt0], [f(h0, dt0 / 4), f(h0, dt0 / 2), f(h0, dt0)], 1.0)
    prod = f(h0, dt0)
    assert sp.extrapolated == pytest.approx(f0 + b * dt0, rel=1e-9)
    assert tm.extrapolated == pytest.approx(f0 + a * h0 ** 2, rel=1e-9)
    assert combined_extrapolation(prod, [sp.extrapolated, tm.extrapolated]) == pytest.approx(f0, rel=1e-9)
    assert worst(["monotone", "divergent", "oscillatory"]) == "divergent"
    assert worst(["monotone", UNOBSERVED]) == UNOBSERVED


def test_trajectory_band_is_the_pointwise_estimate():
    # y(t; h) = sin(t) + (1 + t) h^2 on three grids with different output times
    hs = [0.025, 0.05, 0.1]
    grids = [np.linspace(0, 1, 201), np.linspace(0, 1, 101), np.linspace(0, 1.2, 61)]
    series_ = [(t, np.sin(t) + (1 + t) * h ** 2) for t, h in zip(grids, hs)]
    t, prod, band, kinds = trajectory_band(hs, series_, 0.05, assumed_order=2.0)
    assert t[0] == 0 and t[-1] == pytest.approx(1.0) and np.diff(t) == pytest.approx(np.full(len(t) - 1, 0.02))
    # the common grid (the coarsest interval, 0.02 s) falls on samples of every level: exact values
    assert set(kinds) == {"monotone"}
    assert prod == pytest.approx(np.sin(t) + (1 + t) * 0.05 ** 2, rel=1e-12)
    assert band == pytest.approx(1.25 * (1 + t) * 0.05 ** 2, rel=1e-6)
