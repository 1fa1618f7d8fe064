"""Pressure-projection schemes of the time step (case key ``dlm.time_scheme``), registered by name.

Both solve one Poisson problem per step, L phi = div u**, and set u = u** - grad phi.  They differ
in what the momentum predictor knows of the pressure (Guermond, Minev & Shen 2006, review of
projection methods):

  thesis       non-incremental (Chorin): the predictor has no pressure gradient, p = rho phi / dt.
               With walls, the viscous step and the projection do not commute, so even a steady
               state depends on dt (first order); docs/scheme.md measures it.
  incremental  pressure correction (van Kan 1986): the predictor includes -dt grad p^n / rho and
               the projection corrects the increment, p^{n+1} = p^n + rho phi / dt.  At a steady
               state phi = 0, so the steady state is that of the discrete steady equations,
               whatever dt.
  rotational   incremental in rotational form (Timmermans et al. 1996):
               p^{n+1} = p^n + rho phi / dt - mu div u**, which removes the artificial Neumann
               condition the incremental form puts on the pressure.
"""
from __future__ import annotations

from .fluid import operators as ops

SCHEMES = {}


def register(name):
    def deco(cls):
        cls.name = name
        SCHEMES[name] = cls
        return cls
    return deco


def make_scheme(name):
    try:
        return SCHEMES[name]()
    except KeyError:
        raise ValueError(f"key 'dlm.time_scheme' = {name!r}: expected one of {', '.join(SCHEMES)}") from None


@register("thesis")
class NonIncremental:
    def predict_pressure(self, u, p, walls, h, dt, rho):
        """The predictor's pressure term (none here)."""

    def project(self, u, p, div, poisson, walls, h, dt, rho, mu):
        """u -= grad phi with L phi = div u (div: work array, destroyed); p updated.  Returns
        max |u| after the projection."""
        ops.divergence(u, walls, h, div)
        phi = poisson.solve_destroying(div)
        return ops.subtract_gradient(u, phi, walls, h, 1.0, p, rho / dt)


@register("incremental")
class Incremental(NonIncremental):
    rotational = False

    def predict_pressure(self, u, p, walls, h, dt, rho):
        ops.subtract_gradient(u, p, walls, h, dt / rho)

    def project(self, u, p, div, poisson, walls, h, dt, rho, mu):
        ops.divergence(u, walls, h, div)
        if self.rotational:
            p -= mu * div                 # before the solve destroys div
        phi = poisson.solve_destroying(div)
        umax = ops.subtract_gradient(u, phi, walls, h, 1.0)
        p += (rho / dt) * phi
        return umax


@register("rotational")
class Rotational(Incremental):
    rotational = True
