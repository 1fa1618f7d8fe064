"""Resolution profiles (config/config.yaml) -> ``--set key=value`` overrides for a simulator run.

A profile's ``set`` mapping is passed on as is.  If it shortens the run (``run.end_time_s`` below the
case's own) and ``rescale_events`` is true, event and snapshot times are scaled by the same factor so
a short smoke run still passes through every event (cases C and D).
"""
from __future__ import annotations

import yaml

from slugflow.case import load_case


def _fmt(value) -> str:
    return yaml.safe_dump(value, default_flow_style=True, width=10 ** 6).strip().removesuffix("...").strip()


def keys_of(block: dict, case: str) -> dict:
    """A config block's keys for one case: its `set`, then its `case_set[case]` (convergence levels)."""
    return dict(block.get("set") or {}, **(block.get("case_set") or {}).get(case, {}))


def case_overrides(case_path, profile: dict) -> list[str]:
    sets = dict(profile.get("set") or {})
    out = [f"{k}={_fmt(v)}" for k, v in sets.items()]
    end_new = sets.get("run.end_time_s")
    if end_new is not None and profile.get("rescale_events", False):
        case = load_case(case_path)
        end = case["run"]["end_time_s"]
        if end_new < end:
            f = end_new / end
            events = [{"time_s": round(e["time_s"] * f, 9), "set": e["set"],
                       "note": (e["note"] + " " if e["note"] else "") + f"(time scaled by {f:.4g})"}
                      for e in case["events"]]
            if events:
                out.append(f"events={_fmt(events)}")
            snaps = [round(t * f, 9) for t in case["run"]["snapshot_times_s"]]
            if snaps:
                out.append(f"run.snapshot_times_s={_fmt(snaps)}")
    return out
