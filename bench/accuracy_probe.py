"""Accuracy probes of the DLM/FD scheme (prints figures; not a test).  docs/scheme.md quotes them.

    python bench/accuracy_probe.py frame    [--N 16 32] [--c 0.064] [--set dlm.key=value ...]
    python bench/accuracy_probe.py position [--N 32] [--c 0.064 0.125]
    python bench/accuracy_probe.py settle   [--dt 2e-3 1e-3 5e-4]
    python bench/accuracy_probe.py wall     [--N 16] [--nudt 0.5 2 8]

frame:    simple cubic array (one sphere in a periodic unit box, Zick & Homsy set-up, mu = rho = 1,
          G = 1 along z) held fixed and moved at a prescribed V along z; K from the relative
          superficial velocity (mean u_z - V).  Galilean invariance: both K must agree.
position: fixed array, K over sphere-centre positions relative to the cells.
settle:   a free sphere settling from rest in a periodic box; velocity at a fixed time for
          several dt (observed order).
wall:     steady flux past a fixed sphere between two walls for several nu dt/h^2 (a steady
          state must not depend on dt).
Runs are single-threaded (numba's parallel regions stall on a loaded machine).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from slugflow.case import apply_overrides, validate  # noqa: E402
from dlm.simulation import Simulation  # noqa: E402

ZICK_HOMSY = {0.027: 2.008, 0.064: 2.810, 0.125: 4.292}
# the grid footprint, closed-form constraint and incremental projection (docs/scheme.md, sections 1-5)
PROBE_SCHEME = {"footprint": "radius", "coupling_iterations": 0, "time_scheme": "incremental"}


def make_case(extra=(), **kw):
    """A validated case with no particles: keyword paths with "__" (domain__size_cm=[...]) set
    Python values, ``extra`` strings as dlm check's --set.  The base keeps the grid scheme
    (PROBE_SCHEME, dlm's default until the markers became it), so that the figures docs/scheme.md
    quotes from these probes stay reproducible; ``extra`` selects another."""
    raw = {"name": "probe", "fluid": {"viscosity_P": 1.0}, "run": {"end_time_s": 1.0},
           "particles": {"arrangement": {"type": "none"}},
           "dlm": {"collision": {"model": "none"}, **PROBE_SCHEME}}
    for key, val in kw.items():
        node = raw
        parts = key.split("__")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = val
    return validate(apply_overrides(raw, extra, src="probe"))     # extra: "dlm.key=value" strings


def array_K(c, N, dt, V=0.0, centre=(0.5, 0.5, 0.5), extra=(), tol=2e-5, max_steps=4000,
            threads=1):
    """(K, steps): drag coefficient of a simple cubic array, sphere fixed (V = 0) or moving at
    (0, 0, V) with the fluid started at V (so only the relative flow spins up)."""
    a = (3 * c / (4 * np.pi)) ** (1 / 3)
    kw = dict(domain__size_cm=[1.0, 1.0, 1.0], domain__boundaries=["periodic"] * 3,
              forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -1.0], forcing__gravity_cm_s2=[0, 0, 0],
              particles__radius_cm=float(a),
              particles__arrangement={"type": "list", "positions_cm": [list(centre)]},
              dlm__h_cm=1.0 / N, dlm__dt_max_s=dt, dlm__cfl=100.0)
    if V:
        kw.update(particles__motion="prescribed", particles__prescribed_velocity_cm_s=[0, 0, V])
    else:
        kw.update(particles__motion="fixed")
    sim = Simulation(make_case(extra, **kw), threads=threads)
    sim.u[2] += V
    hist = []
    # relative velocity averaged over the last cell crossing (a moving sphere's drag oscillates)
    window = max(20, int(np.ceil(1.0 / N / max(abs(V) * dt, 1e-30)))) if V else 20
    for s in range(max_steps):
        sim.step(dt)
        hist.append(sim.u[2].mean() - V)
        if s > 2 * window and s % 10 == 0:
            m1 = np.mean(hist[-window:])
            m0 = np.mean(hist[-2 * window:-window])
            if abs(m1 - m0) < tol * abs(m1):
                break
    Us = float(np.mean(hist[-window:]))
    fluct = (max(hist[-window:]) - min(hist[-window:])) / Us
    return 1.0 / (6 * np.pi * a * Us), s + 1, fluct


def stokes_only():
    """Drop the advection term (Stokes flow): isolates the coupling's frame error from that of
    the discrete advection (which is not exactly Galilean-invariant either)."""
    import dlm.simulation as S

    def no_advection(u, walls, h, N, N_old, a_new, a_old, dt, body, out, chunks):
        for c in range(3):
            out[c] = u[c] + dt * body[c]
    S.ops = type("ops", (), {k: getattr(S.ops, k) for k in dir(S.ops) if not k.startswith("__")})
    S.ops.advect_update_planes = staticmethod(no_advection)


def wall_flux(N, dt, extra=(), tol=1e-6, max_steps=6000, threads=1):
    """Steady flux of a channel (walls at x = 0, 1; periodic y, z with period 1) past a fixed sphere
    (R = 0.2 at the centre), mu = rho = 1, G = 1 along z; (flux, steps)."""
    kw = dict(domain__size_cm=[1.0, 1.0, 1.0], domain__boundaries=["wall", "periodic", "periodic"],
              forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -1.0], forcing__gravity_cm_s2=[0, 0, 0],
              particles__radius_cm=0.2, particles__motion="fixed",
              particles__arrangement={"type": "list", "positions_cm": [[0.5, 0.5, 0.5]]},
              dlm__h_cm=1.0 / N, dlm__dt_max_s=dt, dlm__cfl=100.0)
    sim = Simulation(make_case(extra, **kw), threads=threads)
    prev = None
    for s in range(max_steps):
        sim.step(dt)
        if s % 10 == 9:
            q = sim.mean_velocity()[2]
            if prev is not None and abs(q - prev) < tol * abs(q):
                break
            prev = q
    return float(sim.mean_velocity()[2]), s + 1


def cmd_wall(args):
    print(f"wall probe: fixed sphere between walls, steady mean u_z, options {args.set}")
    for N in args.N:
        h = 1.0 / N
        ref = None
        for nudt in args.nudt:
            q, s = wall_flux(N, nudt * h * h, extra=args.set)
            ref = q if ref is None else ref
            print(f"  N {N:3d}  nu dt/h2 {nudt:6.2f}  mean u_z {q:.6f}  ({100 * (q / ref - 1):+.3f} % vs first)  steps {s}",
                  flush=True)


def cmd_frame(args):
    if args.stokes:
        stokes_only()
    print(f"frame probe, c = {args.c}, options {args.set}; K_path: the fixed array's K averaged over "
          f"{args.path} centre positions along the path (z offsets k h / {args.path}), which the moving "
          f"sphere samples; diff % against K_fixed (one position) and K_path")
    print("  N  d/h   nu dt/h2  V dt/h     dt        V      K_fixed   K_path   K_moving   diff %  "
          "vs path %  fluct %")
    for N in args.N:
        h = 1.0 / N
        a = (3 * args.c / (4 * np.pi)) ** (1 / 3)
        for nudt in args.nudt:
            dt = nudt * h * h
            path = [array_K(args.c, N, dt, centre=(0.5, 0.5, 0.5 + k * h / args.path), extra=args.set)[0]
                    for k in range(args.path)]
            K0, Kp = path[0], float(np.mean(path))
            for cfl in args.cfl:
                V = -cfl * h / dt
                K1, s1, fl = array_K(args.c, N, dt, V=V, extra=args.set)
                print(f"{N:3d} {2 * a * N:5.1f} {nudt:8.2f} {cfl:8.3f} {dt:10.3g} {V:8.3f} "
                      f"{K0:9.4f} {Kp:8.4f} {K1:10.4f} {100 * (K1 / K0 - 1):8.2f} {100 * (K1 / Kp - 1):9.2f} "
                      f"{100 * fl:8.2f}", flush=True)


def cmd_position(args):
    rng = np.random.default_rng(1)
    for c in args.c:
        for N in args.N:
            h = 1.0 / N
            a = (3 * c / (4 * np.pi)) ** (1 / 3)
            # the sphere's centre relative to the pressure cells: corner, face centre, cell centre,
            # quarter-h shifts, random
            base = 0.5 if N % 2 == 0 else 0.5 - 0.5 * h      # 0.5 is a cell corner for even N
            offs = {"corner": (0, 0, 0), "face": (0.5, 0.5, 0), "edge": (0.5, 0, 0),
                    "centre": (0.5, 0.5, 0.5), "q1": (0.25, 0, 0), "q111": (0.25, 0.25, 0.25),
                    "q3": (0.75, 0.25, 0.5)}
            for r in range(args.random):
                offs[f"rand{r}"] = tuple(rng.random(3))
            Ks = []
            print(f"position probe c = {c} N = {N} d/h = {2 * a * N:.1f} dt = {args.dt}, options {args.set}")
            for name, o in offs.items():
                centre = tuple(base + np.array(o) * h)
                K, s, _ = array_K(c, N, args.dt, centre=centre, extra=args.set)
                Ks.append(K)
                print(f"  {name:8s} offset/h {np.round(o, 3)}  K {K:.4f}  ({100 * (K / ZICK_HOMSY[c] - 1):+.2f} % vs ZH)  steps {s}",
                      flush=True)
            Ks = np.array(Ks)
            print(f"  c {c} N {N}: mean {Ks.mean():.4f} ({100 * (Ks.mean() / ZICK_HOMSY[c] - 1):+.2f} % vs ZH "
                  f"{ZICK_HOMSY[c]}), spread (max-min)/mean {100 * np.ptp(Ks) / Ks.mean():.2f} %")


def settle_run(dt, t_end, N=32, extra=(), threads=1, box_cm=1.0):
    """A free sphere (rho_p 2, R = 0.15 in a periodic box of side box_cm, mu 0.1, gravity 100 along
    -z) from rest: its velocity at t_end."""
    L = box_cm
    kw = dict(domain__size_cm=[L, L, L], domain__boundaries=["periodic"] * 3,
              fluid__viscosity_P=0.1, forcing__gravity_cm_s2=[0, 0, -100.0],
              particles__radius_cm=0.15, particles__density_g_cm3=2.0,
              particles__arrangement={"type": "list", "positions_cm": [[L / 2, L / 2, L / 2]]},
              dlm__h_cm=L / N, dlm__dt_max_s=dt, dlm__cfl=100.0)
    sim = Simulation(make_case(extra, **kw), threads=threads)
    n = int(round(t_end / dt))
    for _ in range(n):
        sim.step(dt)
    return float(sim.U[0, 2]), float(sim.X[0, 2])


def unsteady_stokes_settling(t_end, rho_p, rho_f=1.0, R=0.15, mu=0.1, g=100.0, box_cm=None, n=2000):
    """|U| at t_end of a sphere released from rest under gravity g in Stokes flow: the equation of
    Maxey & Riley (1983, Phys. Fluids 26:883) with added mass 1/2 and the Basset history force,

        (rho_p + rho_f/2) V dW/dt = F - 6 pi mu R W - 6 R^2 sqrt(pi mu rho_f) int_0^t W'(s) ds / sqrt(t - s),

    W the velocity relative to the fluid, F = (rho_p - rho_f) V g.  In a periodic box of side L
    without a balancing pressure gradient the whole fluid takes the excess weight too and
    accelerates at A = (rho_p - rho_f) V g / (rho_f L^3); then F gains (3/2) rho_f V A - (rho_p +
    rho_f / 2) V A and U = W + A t.  The box's images are left out (the drag's change from them is
    small while the vorticity has not spread far: sqrt(nu t) = 0.07 cm at t = 0.05 s).  Implicit
    steps of t_end / n, the history integral exact for a piecewise-constant W'; n = 2000 is within
    1e-4 of n = 32000."""
    V = 4.0 / 3.0 * np.pi * R ** 3
    A = (rho_p - rho_f) * V * g / (rho_f * box_cm ** 3) if box_cm else 0.0
    M = (rho_p + 0.5 * rho_f) * V
    F = (rho_p - rho_f) * V * g + 1.5 * rho_f * V * A - M * A
    c = 6.0 * np.pi * mu * R
    b = 6.0 * R * R * np.sqrt(np.pi * mu * rho_f)
    dt = t_end / n
    a, W = np.zeros(n), 0.0
    for k in range(n):
        s = np.arange(k) * dt
        t = (k + 1) * dt
        history = float(np.sum(a[:k] * 2.0 * (np.sqrt(t - s) - np.sqrt(t - s - dt))))
        a[k] = (F - c * W - b * history) / (M + c * dt + 2.0 * b * np.sqrt(dt))
        W += a[k] * dt
    return W + A * t_end


def cmd_settle(args):
    print(f"settle probe t_end {args.t_end} N {args.N[0]} options {args.set}")
    res = []
    for dt in args.dt:
        t0 = time.time()
        v, z = settle_run(dt, args.t_end, N=args.N[0], extra=args.set)
        res.append(v)
        print(f"  dt {dt:.3g}  U_z {v:.6f}  z {z:.6f}  ({time.time() - t0:.0f} s)", flush=True)
    if len(res) >= 3:
        r = (res[0] - res[1]) / (res[1] - res[2])
        q = args.dt[0] / args.dt[1]
        print(f"  observed order {np.log(abs(r)) / np.log(q):.2f}; Richardson dt->0 "
              f"{res[-1] + (res[-1] - res[-2]) / (q ** (np.log(abs(r)) / np.log(q)) - 1):.6f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("probe", choices=("frame", "position", "settle", "wall"))
    ap.add_argument("--N", type=int, nargs="+", default=[16, 32])
    ap.add_argument("--c", type=float, nargs="+", default=[0.064])
    ap.add_argument("--nudt", type=float, nargs="+", default=[1.0, 10.0], help="nu dt / h^2")
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.05, 0.15], help="|V| dt / h")
    ap.add_argument("--dt", type=float, nargs="+", default=[4e-3])
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--random", type=int, default=3)
    ap.add_argument("--path", type=int, default=16, help="frame: fixed positions along the path")
    ap.add_argument("--stokes", action="store_true", help="no advection term")
    ap.add_argument("--set", nargs="*", default=[], help="case overrides key=value")
    args = ap.parse_args()
    if args.probe == "frame":
        args.c = args.c[0]
        cmd_frame(args)
    elif args.probe == "wall":
        cmd_wall(args)
    elif args.probe == "position":
        args.dt = args.dt[0]
        cmd_position(args)
    else:
        cmd_settle(args)


if __name__ == "__main__":
    main()
