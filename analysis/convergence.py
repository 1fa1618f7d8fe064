"""Discretisation bands from a refinement study: the Grid Convergence Index (GCI) of Celik, Ghia,
Roache, Freitas, Coleman & Raad (2008), "Procedure for estimation and reporting of uncertainty due to
discretization in CFD applications", J. Fluids Eng. 130(7):078001 (the "Celik procedure" below).

One *axis* of refinement at a time (grid spacing, time step, coupling interval): levels i = 1 (finest),
2, 3 with step sizes h1 < h2 < h3 and values phi_i.  Celik's steps, with his equation numbers:

  r21 = h2/h1, r32 = h3/h2                                        (refinement ratios, may differ)
  eps21 = phi2 - phi1, eps32 = phi3 - phi2,  s = sign(eps32/eps21)                          (3c)
  p = [ ln|eps32/eps21| + q(p) ] / ln r21,  q(p) = ln[(r21^p - s) / (r32^p - s)]        (3a, 3b)
      solved by fixed-point iteration from q = 0 (for r21 = r32, q = 0 and p is explicit)
  phi_ext = (r21^p phi1 - phi2) / (r21^p - 1)                                                (4)
  GCI_fine = Fs |phi1 - phi2| / (r21^p - 1) = Fs |phi_ext - phi1|, Fs = 1.25              (5a-5c)
  (Celik divides by |phi1| to give a relative GCI; here the band is kept in the quantity's unit,
  band_rel = band / |phi| is reported beside it.)

Classification (the sign and size of the ratio of successive differences, eps32/eps21):
  * oscillatory: s < 0 (the fine change reverses the coarse one);
  * monotone: s > 0 and the error model phi = phi0 + C h^p has a root p > 0.  Celik's eq. (3a) carries
    an outer |.| that always returns p > 0; we solve it without, so a series whose changes grow under
    refinement is not mistaken for a converging one.  The model ratio eps32/eps21 =
    r21^p (r32^p - 1)/(r21^p - 1) rises from ln r32 / ln r21 (p -> 0) to infinity, so a root exists iff
    eps32/eps21 > ln r32 / ln r21 (for r21 = r32: |eps21| < |eps32|, i.e. Stern et al. 2001's
    convergence ratio R = eps21/eps32 in (0, 1));
  * divergent: s > 0 and no such root.
Non-monotone series get no Richardson band.  Their band is the *spread*: the largest distance of any
level from the level asked about (at least the range of the levels), and never less than the two-level
band of the finest pair with the assumed order and Fs = 3.  So a divergent or oscillatory quantity can
never come out with a narrower band than its own levels show.

Two levels: the order cannot be observed; the *assumed* order (config formal_order) is used with
Roache's safety factor Fs = 3 and the result is labelled 'assumed' (convergence 'unobserved').
Observed orders above ``order_max`` (the formal order, where given) are capped at it (Roache 1998: use
the smaller of the observed and formal orders), which only ever widens the band.
With more than three levels the finest three are used (the coarser ones are listed, not estimated).
Levels that differ by less than round-off are treated as equal (a converged quantity: band 0 if all
are equal; an exactly repeated fine pair under a changed coarse level gets the spread band).

Bands of other levels: the error estimate of level k is |phi_ext - phi_k| (Roache's GCI_coarse for
k = 2), times Fs; the pipeline's production run is often the middle level.

Combining axes: a run's space and time errors are estimated by separate studies with one parameter
varied each; treated as independent error sources, their bands (each meant as a ~95 % bound) combine
in quadrature, band = sqrt(sum band_axis^2), as for the numerical uncertainty of ASME V&V 20-2009 and
Stern et al. (2001, J. Fluids Eng. 123:793, U_SN^2 = U_G^2 + U_T^2).  The linear sum would be the
bound when all errors have the same sign; it is at most sqrt(n) times the RSS.  The extrapolated value
adds the axes' corrections (error model phi = phi0 + a h^p + b dt^q).

Trajectory bands: the same estimate at each output time of series interpolated on a common grid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

SAFETY_THREE = 1.25        # Celik (5c): three or more levels, observed order
SAFETY_TWO = 3.0           # Roache: two levels, assumed order
CONVERGENCE = ("monotone", "oscillatory", "divergent")
UNOBSERVED = "unobserved"  # two levels: the kind of convergence cannot be told
SINGLE = "single level"
MIN_RATIO = 1.3            # Celik step 2: refinement ratios above 1.3 are desirable (noted, not refused)
REL_TOL = 1e-12            # differences below REL_TOL x max |phi| count as zero
_WORST = {"monotone": 0, UNOBSERVED: 1, "oscillatory": 2, "divergent": 3, SINGLE: 4}


@dataclass
class Estimate:
    """One axis of one quantity.  spacings/values ordered finest first."""
    spacings: list
    values: list
    convergence: str
    observed_order: float = math.nan       # solved order (monotone only; nan otherwise)
    order: float = math.nan                # order used for the band (observed, capped or assumed)
    order_source: str = "none"             # observed | capped | assumed | spread | none
    safety: float = math.nan
    extrapolated: float = math.nan
    notes: list = field(default_factory=list)

    @property
    def levels(self) -> int:
        return len(self.values)

    @property
    def finest(self) -> float:
        return self.values[0]

    def band_at(self, spacing=None) -> float:
        """Band (absolute, the quantity's unit) of the level at `spacing` (default: the finest)."""
        if self.convergence == SINGLE or not self.values:
            return math.nan
        k = 0 if spacing is None else _find(self.spacings, spacing)
        if k is None:
            return math.nan
        phi = self.values[k]
        if self.order_source == "exact":
            return 0.0
        if self.convergence in ("monotone", UNOBSERVED):
            return self.safety * abs(self.extrapolated - phi)
        # oscillatory / divergent: the range of the levels (it covers every level from any one of
        # them), never below the two-level band of the finest pair
        spread = max(self.values) - min(self.values)
        return max(spread, _two_level_band(self, k))

    @property
    def band(self) -> float:
        return self.band_at()


def _find(spacings, h):
    """Index of the level at spacing h, or None."""
    for k, s in enumerate(spacings):
        if math.isclose(s, h, rel_tol=1e-9):
            return k
    return None


def _two_level_band(est: Estimate, k: int) -> float:
    """Fs = 3 band of level k from the finest pair and the assumed order (the floor of spread bands)."""
    p = est.order if math.isfinite(est.order) else math.nan
    if not math.isfinite(p) or est.levels < 2:
        return 0.0
    r = est.spacings[1] / est.spacings[0]
    ext = est.values[0] + (est.values[0] - est.values[1]) / (r ** p - 1.0)
    return SAFETY_TWO * abs(ext - est.values[k])


def _is_zero(d, scale) -> bool:
    return abs(d) <= REL_TOL * scale or d == 0


def solve_order(eps21, eps32, r21, r32, tol=1e-12, max_iter=500) -> float:
    """Celik eqs (3a)-(3c) for s > 0 without the outer |.|: the order p > 0 of the error model, or
    nan when none exists (divergent).  Fixed-point iteration from q = 0; bisection if it stalls."""
    ratio = eps32 / eps21
    if not ratio > 0:
        raise ValueError("solve_order: successive differences of opposite sign (oscillatory)")
    if not ratio > math.log(r32) / math.log(r21) * (1 + 1e-12):
        return math.nan
    lr = math.log(r21)

    def q(p):
        return math.log((r21 ** p - 1.0) / (r32 ** p - 1.0))

    p = math.log(ratio) / lr
    if p <= 0:           # non-uniform ratios: the explicit start may be negative though a root exists
        p = 1.0
    for _ in range(max_iter):
        try:
            p_new = (math.log(ratio) + q(p)) / lr
        except (ValueError, ZeroDivisionError, OverflowError):
            break
        if not (p_new > 0 and math.isfinite(p_new)):
            break
        if abs(p_new - p) <= tol * max(1.0, p):
            return p_new
        p = p_new

    # bisection on the model ratio F(p) = ln(eps32/eps21) - p ln r21 - q(p) = 0, F increasing in p
    def resid(p):
        return p * lr + math.log((r32 ** p - 1.0) / (r21 ** p - 1.0)) - math.log(ratio)

    lo, hi = 1e-9, 1.0
    while resid(hi) < 0:
        hi *= 2
        if hi > 1e3:
            return math.inf
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if resid(mid) < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def estimate(spacings, values, assumed_order=None, order_max=None) -> Estimate:
    """Band estimate of one quantity on one refinement axis.

    spacings: step sizes of the levels (any order, all different, > 0); values: the quantity there.
    assumed_order: the order used with two levels and as the floor of spread bands (required for
    two levels).  order_max: cap on the observed order (the formal order), or None."""
    if len(spacings) != len(values):
        raise ValueError(f"{len(spacings)} spacings but {len(values)} values")
    pairs = sorted(zip((float(h) for h in spacings), (float(v) for v in values)))
    for h, _ in pairs:
        if not (math.isfinite(h) and h > 0):
            raise ValueError(f"level spacing {h!r}: must be positive")
    for (a, _), (b, _) in zip(pairs, pairs[1:]):
        if math.isclose(a, b, rel_tol=1e-9):
            raise ValueError(f"two levels have the same spacing {a!r}")
    dropped = [h for h, v in pairs if not math.isfinite(v)]
    pairs = [(h, v) for h, v in pairs if math.isfinite(v)]
    hs = [h for h, _ in pairs]
    vs = [v for _, v in pairs]
    if assumed_order is not None and not (math.isfinite(assumed_order) and assumed_order > 0):
        raise ValueError(f"assumed order {assumed_order!r}: must be positive")
    p_assumed = float(assumed_order) if assumed_order is not None else math.nan
    if len(vs) < 2:
        return Estimate(hs, vs, SINGLE, notes=["one level: no band"])
    if len(vs) == 2:
        if not math.isfinite(p_assumed):
            raise ValueError("two levels need an assumed order")
        r = hs[1] / hs[0]
        e = Estimate(hs, vs, UNOBSERVED, order=p_assumed, order_source="assumed", safety=SAFETY_TWO,
                     extrapolated=vs[0] + (vs[0] - vs[1]) / (r ** p_assumed - 1.0),
                     notes=["two levels: assumed order"])
        if vs[0] == vs[1]:
            e.order_source = "exact"
        return e
    extra = hs[3:]
    hs3, vs3 = hs[:3], vs[:3]
    (h1, h2, h3), (f1, f2, f3) = hs3, vs3
    notes = [f"finest three of {len(vs)} levels"] if extra else []
    if min(h2 / h1, h3 / h2) < MIN_RATIO:
        notes.append(f"refinement ratio {min(h2 / h1, h3 / h2):.3g} below {MIN_RATIO} (Celik: r > 1.3 desirable)")
    if dropped:
        notes.append(f"no value at spacing(s) {dropped}")
    scale = max(abs(f1), abs(f2), abs(f3), 1e-300)
    e21, e32 = f2 - f1, f3 - f2
    r21, r32 = h2 / h1, h3 / h2
    base = dict(order=p_assumed, safety=math.nan)
    if _is_zero(e21, scale) and _is_zero(e32, scale):
        return Estimate(hs, vs, "monotone", order_source="exact", extrapolated=f1,
                        notes=notes + ["levels equal to round-off: band 0"])
    if _is_zero(e21, scale):
        return Estimate(hs, vs, "oscillatory", order_source="spread", **base,
                        notes=notes + ["finest pair equal, coarse level differs: spread band"])
    if _is_zero(e32, scale):
        return Estimate(hs, vs, "divergent", order_source="spread", **base,
                        notes=notes + ["coarse pair equal, fine pair differs: spread band"])
    if e32 / e21 < 0:
        return Estimate(hs, vs, "oscillatory", order_source="spread", **base, notes=notes)
    p = solve_order(e21, e32, r21, r32)
    if not math.isfinite(p):
        return Estimate(hs, vs, "divergent", order_source="spread", **base,
                        notes=notes + ["changes do not shrink under refinement"])
    used, source = p, "observed"
    if order_max is not None and p > order_max:
        used, source = float(order_max), "capped"
    ext = (r21 ** used * f1 - f2) / (r21 ** used - 1.0)
    return Estimate(hs, vs, "monotone", observed_order=p, order=used, order_source=source,
                    safety=SAFETY_THREE, extrapolated=ext, notes=notes)


def worst(kinds) -> str:
    """The least favourable of several convergence kinds (divergent > oscillatory > unobserved >
    monotone); 'single level' where nothing was estimated."""
    kinds = list(kinds)
    return max(kinds, key=lambda k: _WORST.get(k, 5)) if kinds else SINGLE


def combine(bands) -> float:
    """Root-sum-square of the bands of independent axes (nan if any is nan; see the docstring)."""
    b = list(bands)
    if not b:
        return math.nan
    return float(math.sqrt(sum(x * x for x in b)))


def combined_extrapolation(production, extrapolated) -> float:
    """production + the sum of each axis' correction (phi_ext,axis - production)."""
    return float(production + sum(e - production for e in extrapolated))


# ---------------------------------------------------------------------------------------------
# trajectory bands
# ---------------------------------------------------------------------------------------------
def common_times(series) -> np.ndarray:
    """Common output grid of several (t, y) series: the overlap of their spans at the coarsest
    median output interval."""
    spans = [(np.asarray(t, float)[0], np.asarray(t, float)[-1], float(np.median(np.diff(t)))) for t, _ in series]
    t0, t1 = max(s[0] for s in spans), min(s[1] for s in spans)
    dt = max(s[2] for s in spans)
    if not t1 > t0:
        raise ValueError("the levels do not overlap in time")
    n = int(math.floor((t1 - t0) / dt * (1 + 1e-12))) + 1
    return t0 + dt * np.arange(n)


def trajectory_band(spacings, series, production_spacing, assumed_order, order_max=None, times=None):
    """Band over time of one trajectory on one axis: series[k] = (t, y) of the level at spacings[k].
    Returns (t, production values, band at the production level, convergence kind per time)."""
    t = common_times(series) if times is None else np.asarray(times, float)
    ys = [np.interp(t, np.asarray(tt, float), np.asarray(yy, float)) for tt, yy in series]
    k = _find([float(h) for h in spacings], production_spacing)
    if k is None:
        raise ValueError(f"production spacing {production_spacing!r} is not one of the levels {spacings}")
    prod = ys[k].copy()
    band, kinds = np.empty(len(t)), []
    for i in range(len(t)):
        e = estimate(spacings, [y[i] for y in ys], assumed_order, order_max)
        band[i] = e.band_at(production_spacing)
        kinds.append(e.convergence)
    return t, prod, band, kinds
