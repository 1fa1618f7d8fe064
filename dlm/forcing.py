"""Forcing state and the events that change it at given times (thesis cases C and D)."""
from __future__ import annotations

import copy

import numpy as np

from slugflow.case import event_values


def _value(v):
    return np.array(v, float) if isinstance(v, list) else float(v)


class Forcing:
    """Current values of the quantities an event may change (slugflow/case.py EVENT_KEYS; case-file
    units, CGS)."""

    def __init__(self, case):
        self.values = {key: _value(v) for key, v in event_values(case).items()}
        self.events = copy.deepcopy(case["events"])
        self.next_event = 0

    @property
    def gravity(self):
        return self.values["forcing.gravity_cm_s2"]

    @property
    def grad_p(self):
        return self.values["forcing.mean_pressure_gradient_dyn_cm3"]

    @property
    def viscosity(self):
        return self.values["fluid.viscosity_P"]

    @property
    def particle_density(self):
        return self.values["particles.density_g_cm3"]

    def next_event_time(self):
        if self.next_event < len(self.events):
            return self.events[self.next_event]["time_s"]
        return np.inf

    def apply_due(self, t, tol):
        """Apply every event with time <= t + tol; returns the list of applied events."""
        applied = []
        while self.next_event < len(self.events) and self.events[self.next_event]["time_s"] <= t + tol:
            ev = self.events[self.next_event]
            for key, v in ev["set"].items():
                self.values[key] = _value(v)
            applied.append(ev)
            self.next_event += 1
        return applied

    def state(self):
        return {"values": {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                           for k, v in self.values.items()},
                "next_event": self.next_event}

    def restore(self, state):
        for k, v in state["values"].items():
            self.values[k] = _value(v)
        self.next_event = int(state["next_event"])
