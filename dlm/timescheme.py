"""The time step's schemes, registered by name: the pressure projection (case key
``dlm.time_scheme``) and the viscous step (``dlm.viscous_scheme``).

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

The viscous step solves (I - theta nu dt L) u^{n+1} = rhs with one fast Helmholtz solve per
component (theta: the implicit share, ``share`` below):

  backward_euler  theta = 1, rhs = u* (first order).
  crank_nicolson  theta = 1/2, rhs = u* + (nu dt / 2) L u^n (second order with the AB2 advection).
                  Since (I - c L)^{-1} (I + c L) = 2 (I - c L)^{-1} - I, the step is
                  u^{n+1} = (I - c L)^{-1} (u* + u^n) - u^n: the same one solve per component,
                  no stencil, and L is exactly the solver's own (walls included).
A coupling's response to a forcing goes through the same implicit part, so it is solved with
theta nu; the rotational pressure correction carries - theta mu div u**.
"""
from __future__ import annotations

from .fluid import operators as ops

SCHEMES = {}
VISCOUS = {}


def register(name, registry=SCHEMES):
    def deco(cls):
        cls.name = name
        registry[name] = cls
        return cls
    return deco


def _make(registry, key, name):
    try:
        return registry[name]()
    except KeyError:
        raise ValueError(f"key 'dlm.{key}' = {name!r}: expected one of {', '.join(registry)}") from None


def make_scheme(name):
    return _make(SCHEMES, "time_scheme", name)


def make_viscous(name):
    return _make(VISCOUS, "viscous_scheme", name)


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


def implicit_solve(helmholtz, u, c):
    """u <- (I - c L)^{-1} u in place, component by component."""
    for comp in range(3):
        helmholtz[comp].solve(u[comp], c, out=u[comp])


@register("backward_euler", VISCOUS)
class BackwardEuler:
    share = 1.0

    def solve(self, helmholtz, u, u_old, nu, dt):
        """u <- (I - nu dt L)^{-1} u (u_old unused)."""
        implicit_solve(helmholtz, u, nu * dt)


@register("crank_nicolson", VISCOUS)
class CrankNicolson:
    share = 0.5

    def solve(self, helmholtz, u, u_old, nu, dt):
        """u <- (I - c L)^{-1} (u + u_old) - u_old with c = nu dt / 2 (module docstring)."""
        u += u_old
        implicit_solve(helmholtz, u, 0.5 * nu * dt)
        u -= u_old
