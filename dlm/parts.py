"""Typed parts of a simulation, built once from the validated case (slugflow/case.py)."""
from __future__ import annotations


def contact_parameters(case):
    """The parameters of every contact model in one mapping: ``dlm.collision`` (thesis repulsion,
    sub-steps), ``contact`` (Hertz), the fluid density (the mass the Hertz sub-steps move) and
    cfddem's Young's-modulus softening, which the matched Hertz law shares with the LIGGGHTS run.
    Each model takes the keys it needs (``ContactModel.from_parameters``)."""
    return {**case["dlm"]["collision"], **case["contact"],
            "young_modulus_softening": case["cfddem"]["young_modulus_softening"],
            "fluid_density_g_cm3": case["fluid"]["density_g_cm3"]}
