"""Load a run directory written by dlm or cfddem (formats in slugflow.runio)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from slugflow.runio import PARTICLE_COLUMNS, SLUG_COLUMNS


class RunError(ValueError):
    """A run directory is missing a file or a column."""


@dataclass
class Run:
    path: Path
    info: dict
    slug: pd.DataFrame
    simulator: str
    _particles: pd.DataFrame | None = field(default=None, repr=False)

    @property
    def case(self) -> dict:
        return self.info["case"]

    @property
    def name(self) -> str:
        return self.case["name"]

    @cached_property
    def particles(self) -> pd.DataFrame:
        if self._particles is not None:
            return self._particles
        p = self.path / "particles.parquet"
        if not p.exists():
            raise RunError(f"{p}: missing")
        df = pd.read_parquet(p)
        _require_columns(p, df, PARTICLE_COLUMNS)
        return df.sort_values(["t_s", "id"], ignore_index=True)

    @property
    def event_times(self) -> list[float]:
        return [float(e["time_s"]) for e in self.case.get("events", [])]

    def frame(self, t: float) -> pd.DataFrame:
        """Particle states at the output time nearest to t."""
        times = np.unique(self.particles["t_s"].to_numpy())
        t_near = times[np.argmin(np.abs(times - t))]
        return self.particles[self.particles["t_s"] == t_near]


def _require_columns(path, df, cols):
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise RunError(f"{path}: missing columns {', '.join(missing)}")


def load_run(path) -> Run:
    path = Path(path)
    info_path = path / "run.json"
    slug_path = path / "slug.csv"
    for p in (info_path, slug_path):
        if not p.exists():
            raise RunError(f"{p}: missing")
    info = json.loads(info_path.read_text())
    if "case" not in info or "name" not in info["case"]:
        raise RunError(f"{info_path}: key 'case' (the resolved case) missing")
    slug = pd.read_csv(slug_path)
    _require_columns(slug_path, slug, SLUG_COLUMNS)
    if len(slug) < 2:
        raise RunError(f"{slug_path}: {len(slug)} rows, need at least 2 output times")
    simulator = info.get("simulator") or path.parent.name
    return Run(path=path, info=info, slug=slug.sort_values("t_s", ignore_index=True), simulator=simulator)
