"""The bands figure (rule ``bands``): steady slug speed of each case by both methods, with each method's
Richardson band as an error bar where a second resolution was run, and dlm with the matched contact
law (triangles) where run.  A case without a bar says so on the figure, with the reason: the profile ran
no second level for it (config/config.yaml, profile key second_resolution, explains the choice)."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import DPI  # noqa: E402


def fig_bands(compare_jsons, path, hertz_jsons=()):
    cs = [json.loads(Path(p).read_text()) for p in compare_jsons]
    hz = {c["case"]: c for c in (json.loads(Path(p).read_text()) for p in hertz_jsons)}
    fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(cs) + 2), 4.0))
    x = np.arange(len(cs))
    missing = {}
    for k, (role, marker) in enumerate((("test", "o"), ("ref", "s"))):
        vals = [c["slug"]["phases"][0][f"steady_speed_{role}_cm_s"] for c in cs]
        bands = [c["bands"].get(c[role], {}).get("band") for c in cs]
        for c, b in zip(cs, bands):
            if b is None:
                missing.setdefault(c[role], []).append(c["case"])
        ax.errorbar(x + (k - 0.5) * 0.3, vals, yerr=[b or 0.0 for b in bands], fmt=marker, capsize=4,
                    label=f"{cs[0][role]} (bar: Richardson band)" if cs else role)
    xs = [k for k, c in enumerate(cs) if c["case"] in hz]
    if xs:
        hc = [hz[cs[k]["case"]] for k in xs]
        ax.errorbar(xs, [c["slug"]["phases"][0]["steady_speed_test_cm_s"] for c in hc],
                    yerr=[c["bands"].get(c["test"], {}).get("band", 0.0) for c in hc], fmt="^", capsize=4,
                    label="dlm, matched Hertz contact (bar: band in space)")
    ax.set_xticks(x, [c["case"] for c in cs])
    ax.set_ylabel("steady slug speed along the flow (cm/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if missing:
        note = "; ".join(f"no {sim} bar for {', '.join(cases)}: no second resolution run for "
                         f"{'it' if len(cases) == 1 else 'them'}" for sim, cases in missing.items())
        fig.text(0.01, 0.01, note + " (see second_resolution in config/config.yaml)", fontsize=7,
                 ha="left", va="bottom", wrap=True)
        fig.tight_layout(rect=(0, 0.06, 1, 1))
    else:
        fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return missing
