"""Figures in the spirit of thesis ch. 5, one PNG each:
  fig5_1_snapshots  particle distributions at three times, 3-D and in the yz plane (Fig. 5.1)
  fig5_2a_com       centre of mass x, y, z vs t (Fig. 5.2a)
  fig5_2b_velocity  mean translational velocity components vs t (Fig. 5.2b)
  fig5_3_x          x of the centre of mass and x velocity vs t (Fig. 5.3)
Event times (cases C, D) are marked by dashed vertical lines.  A panel whose series is zero or constant
to round-off (e.g. the mean y velocity of a slug symmetric in y: 1e-16 cm/s) says so instead of plotting
the round-off; axes never use an offset ("1e-7+4e-1").  Positions along a periodic axis are unwrapped (the
centre of mass keeps moving past the period) and labelled so.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .metrics import layer_ids  # noqa: E402

FIGURES = {
    "fig5_1_snapshots": "Particle distribution at three times, 3-D and yz plane (thesis Fig. 5.1)",
    "fig5_2a_com": "Centre of mass x, y, z vs time (thesis Fig. 5.2a)",
    "fig5_2b_velocity": "Mean translational velocity components vs time (thesis Fig. 5.2b)",
    "fig5_3_x": "x of the centre of mass and x velocity vs time (thesis Fig. 5.3)",
}
LAYER_COLOURS = ["tab:brown", "tab:orange", "tab:blue"]
DPI = 110


def _title(run):
    c = run.case
    G = np.linalg.norm(c["forcing"]["mean_pressure_gradient_dyn_cm3"])
    return (f"case {run.name} ({run.simulator}): dp/dz = {G:g} dyn/cm³, μ = {c['fluid']['viscosity_P']:g} P, "
            f"ρp = {c['particles']['density_g_cm3']:g} g/cm³")


def _mark_events(ax, run):
    for k, te in enumerate(run.event_times):
        ax.axvline(te, color="k", ls="--", lw=0.8, label="event" if k == 0 else None)


ROUND_OFF = 1e-9          # relative size below which a series or its variation is round-off


def round_off_kind(y, scale):
    """'zero' if |y| is round-off against ``scale`` (the largest magnitude of the figure's panels),
    'constant' if y varies only by round-off of its own size, else None."""
    y = np.asarray(y, dtype=float)
    y = y[np.isfinite(y)]
    if not len(y):
        return None
    big = float(np.abs(y).max())
    if big <= ROUND_OFF * max(scale, 1e-300) or big == 0.0:
        return "zero"
    if float(y.max() - y.min()) <= ROUND_OFF * big:
        return "constant"
    return None


def _plot_series(ax, t, y, scale):
    kind = round_off_kind(y, scale)
    ax.ticklabel_format(axis="y", useOffset=False)
    if kind == "zero":
        ax.axhline(0.0, lw=1.4)
        ax.set_ylim(-1, 1)
        ax.set_yticks([0])
        ax.text(0.5, 0.6, "0 (symmetric; |value| below round-off)", transform=ax.transAxes, ha="center",
                fontsize=8)
    elif kind == "constant":
        v = float(np.nanmean(y))
        ax.axhline(v, lw=1.4)
        ax.set_ylim(v - 0.01 * abs(v), v + 0.01 * abs(v))
        ax.text(0.5, 0.6, f"constant {v:.6g} (varies only by round-off)", transform=ax.transAxes,
                ha="center", fontsize=8)
    else:
        ax.plot(t, y, lw=1.4)
    return kind


def _time_series(run, columns, labels, ylabel, path):
    s = run.slug
    fig, axes = plt.subplots(len(columns), 1, figsize=(6.4, 2.0 * len(columns) + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    groups = {}                       # panels of the same quantity share one scale
    for col in columns:
        groups.setdefault(col.split("_")[0], []).append(col)
    scale = {col: float(np.nanmax(np.abs(s[groups[col.split("_")[0]]].to_numpy()))) for col in columns}
    for ax, col, lab in zip(axes, columns, labels):
        _plot_series(ax, s["t_s"], s[col], scale[col])
        ax.set_ylabel(f"{lab} {ylabel}".strip(), fontsize=9)
        ax.grid(alpha=0.3)
        _mark_events(ax, run)
    if run.event_times:
        axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(_title(run), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def fig_com(run, path):
    periodic = [b == "periodic" for b in run.case["domain"]["boundaries"]]
    labels = [f"{a} of centre of mass (cm)" + (",\nunwrapped (periodic)" if periodic[k] else "")
              for k, a in enumerate("xyz")]
    _time_series(run, ["com_x_cm", "com_y_cm", "com_z_cm"], labels, "", path)


def fig_velocity(run, path):
    _time_series(run, ["vel_x_cm_s", "vel_y_cm_s", "vel_z_cm_s"], ["u", "v", "w"], "(cm/s)", path)


def fig_x(run, path):
    _time_series(run, ["com_x_cm", "vel_x_cm_s"], ["x of COM (cm)", "x velocity (cm/s)"], "", path)


def snapshot_times(run, n=3):
    """The case's snapshot times clipped to the run; evenly spread output times if none fit."""
    t = run.slug["t_s"].to_numpy()
    want = [x for x in run.case["run"].get("snapshot_times_s", []) if t[0] <= x <= t[-1] + 1e-9]
    if len(want) < n:
        want = list(np.linspace(t[0], t[-1], n))
    return want[:n]


def fig_snapshots(run, path, times=None):
    """3-D view (z along the flow, x up) and yz-plane view at three times; colour = initial layer."""
    case = run.case
    L = case["domain"]["size_cm"]
    periodic = [b == "periodic" for b in case["domain"]["boundaries"]]
    times = times or snapshot_times(run)
    lid = layer_ids(run.particles, case)
    fig = plt.figure(figsize=(4.4 * len(times), 5.6))
    gs = fig.add_gridspec(2, len(times), height_ratios=[2.4, 1.0])
    for k, t in enumerate(times):
        f = run.frame(t)
        X = f[["x_cm", "y_cm", "z_cm"]].to_numpy().copy()
        for a in range(3):
            if periodic[a]:
                X[:, a] = np.mod(X[:, a], L[a])
        c = [LAYER_COLOURS[lid[i] % len(LAYER_COLOURS)] for i in f["id"]]
        t_shown = float(f["t_s"].iloc[0])
        ax = fig.add_subplot(gs[0, k], projection="3d")
        ax.scatter(X[:, 2], X[:, 1], X[:, 0], c=c, s=40, depthshade=True, edgecolors="k", linewidths=0.3)
        ax.set_xlim(0, L[2]); ax.set_ylim(0, L[1]); ax.set_zlim(0, L[0])
        ax.set_box_aspect((L[2], L[1], L[0]))
        ax.set_yticks([0, L[1]])
        ax.set_xlabel("z (cm)"); ax.set_ylabel("y (cm)"); ax.set_zlabel("x (cm)")
        ax.set_title(f"t = {t_shown:.4g} s", fontsize=10)
        ax.view_init(elev=18, azim=-60)
        ax2 = fig.add_subplot(gs[1, k])
        # circles of the true radius in the yz plane, seen from above (along -x), higher ones on top;
        # each layer shifted by `shift` in y and z so that layers stacked exactly (t = 0) stay visible
        R = float(f["radius_cm"].iloc[0])
        shift = 0.35 * R
        for n in np.argsort(X[:, 0]):
            (x, y, z), col = X[n], c[n]
            d = shift * lid[int(f["id"].iloc[n])]
            ax2.add_patch(plt.Circle((z + d, y + d), R, color=col, ec="k", lw=0.3, alpha=0.8))
        ax2.set_xlim(0, L[2] + 2 * shift); ax2.set_ylim(0, L[1] + 2 * shift); ax2.set_aspect("equal")
        ax2.set_xlabel("z (cm)"); ax2.set_ylabel("y (cm)")
        ax2.set_title(f"yz plane, t = {t_shown:.4g} s; middle/top layer drawn shifted by "
                      f"{shift:.3g}/{2 * shift:.3g} cm in y and z", fontsize=7)
    handles = [plt.Line2D([], [], marker="o", ls="", color=col, label=lab)
               for col, lab in zip(LAYER_COLOURS, ["bottom layer", "middle layer", "top layer"])]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8)
    fig.suptitle(_title(run) + "  (flow along -z, gravity along -x; layers by initial height)", fontsize=9)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def all_figures(run, outdir) -> list[Path]:
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    makers = {"fig5_1_snapshots": fig_snapshots, "fig5_2a_com": fig_com,
              "fig5_2b_velocity": fig_velocity, "fig5_3_x": fig_x}
    paths = []
    for name, make in makers.items():
        p = outdir / f"{name}.png"
        make(run, p)
        paths.append(p)
    return paths


def fig_walls(plane, duct, path):
    """Side-wall effect: slug speed and x of the centre of mass, case A (periodic y) vs A-duct."""
    from .metrics import flow_speed
    fig, axes = plt.subplots(2, 1, figsize=(6.4, 5.0), sharex=True)
    for run, lab in ((plane, f"{plane.name}: periodic in y"), (duct, f"{duct.name}: walls in y")):
        axes[0].plot(run.slug["t_s"], flow_speed(run.slug, run.case), label=lab)
        axes[1].plot(run.slug["t_s"], run.slug["com_x_cm"], label=lab)
    axes[0].set_ylabel("slug speed along the flow (cm/s)")
    axes[1].set_ylabel("x of centre of mass (cm)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Side walls: {plane.name} vs {duct.name} ({plane.simulator})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
