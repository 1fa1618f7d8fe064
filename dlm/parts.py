"""Typed parts of a simulation, built once from the validated case (slugflow/case.py): the domain
with its walls, the time-step controller and the contact model with its parameters.  The forcing
is ``dlm/forcing.py``.  Below these parts no dlm module reads the case dict."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slugflow.case import wall_axes

from .particles import ContactModel, make_contact_model


@dataclass(frozen=True)
class Domain:
    size_cm: tuple    # box lengths (x, y, z)
    walls: tuple      # per axis: True = no-slip walls at 0 and L, False = periodic

    @classmethod
    def from_case(cls, case):
        return cls(tuple(case["domain"]["size_cm"]), wall_axes(case))

    @property
    def periodic(self):
        return tuple(not w for w in self.walls)


@dataclass(frozen=True)
class TimeStepController:
    """dt = cfl h / max|u| capped by dt_max (``dlm.cfl``, ``dlm.dt_max_s``); runs stop when the
    CFL limit falls below dt_min (``dlm.dt_min_s``, dlm/callbacks.py MinimumTimeStep)."""
    cfl: float
    h: float
    dt_max: float
    dt_min: float

    @classmethod
    def from_case(cls, case, h):
        d = case["dlm"]
        return cls(d["cfl"], h, d["dt_max_s"], d["dt_min_s"])

    def limit(self, umax):
        """(dt, limiter) for a velocity bound umax [cm/s]: 'cfl' or 'dt_max'."""
        dt_cfl = self.cfl * self.h / umax if umax > 0 else math.inf
        if dt_cfl < self.dt_max:
            return dt_cfl, "cfl"
        return self.dt_max, "dt_max"


def contact_parameters(case):
    """The parameters of every contact model in one mapping: ``dlm.collision`` (thesis repulsion,
    sub-steps), ``contact`` (Hertz), the fluid density (the mass the Hertz sub-steps move) and
    cfddem's Young's-modulus softening, which the matched Hertz law shares with the LIGGGHTS run.
    Each model takes the keys it needs (``ContactModel.from_parameters``)."""
    return {**case["dlm"]["collision"], **case["contact"],
            "young_modulus_softening": case["cfddem"]["young_modulus_softening"],
            "fluid_density_g_cm3": case["fluid"]["density_g_cm3"]}


@dataclass
class Contact:
    """The contact model (dlm/particles/) and how the step uses it: K sub-steps at least
    (``dlm.collision.substeps``) and the position update ('trapezoid' or the thesis's eq. 31)."""
    model: ContactModel
    substeps: int
    position_update: str

    @classmethod
    def from_case(cls, case, domain, h):
        col = case["dlm"]["collision"]
        model = make_contact_model(col["model"], np.array(domain.size_cm), domain.walls, h,
                                   contact_parameters(case))
        return cls(model, col["substeps"], col["position_update"])
