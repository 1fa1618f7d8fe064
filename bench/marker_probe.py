"""The regularised footprint as an experiment (prints figures; not a test).  docs/scheme.md,
section 6, quotes it.

    python bench/marker_probe.py position [--N 32] [--c 0.064] [--retraction 0.367]
    python bench/marker_probe.py frame    [--N 16] [--nudt 1 10] [--cfl 0.05 0.15 0.3]

The same simple cubic array as bench/accuracy_probe.py (one sphere in a periodic unit box,
mu = rho = 1, G = 1 along z; K from the relative superficial velocity), but the sphere is a shell of
surface markers (dlm/markers.py) instead of the grid footprint of dlm/constraint.py.  Each step
runs dlm's own advection, viscous step and projection (Simulation's sub-steps 1-3, without
particles) and then the implicit coupling on the markers: GMRES (dlm.coupling.gmres) finds the
marker forcing g with  I(u + P H S g) = V  at every marker (I interpolation, S spreading,
P H the projection after the viscous step), so the shell moves rigidly with the sphere's velocity V.
The forcing is kept as the markers' multipliers (the memory, spread as a body force before the
viscous step of the next step), in the body frame exactly since the markers move with the sphere.
settle: accuracy_probe's free settling sphere with the markers (the momentum balance of
dlm/markers.py's MarkerCoupling, the predictor reduced to gravity: no contact).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from accuracy_probe import ZICK_HOMSY, make_case  # noqa: E402
from dlm.markers import MarkerCoupling  # noqa: E402
from dlm.simulation import Simulation  # noqa: E402


def periodic_box(N, dt, **kw):
    """A Simulation without particles in the periodic unit box (dlm's fluid sub-steps only)."""
    return Simulation(make_case(domain__size_cm=[1.0, 1.0, 1.0], domain__boundaries=["periodic"] * 3,
                                dlm__h_cm=1.0 / N, dlm__dt_max_s=dt, dlm__cfl=100.0, **kw), threads=1)


def fluid_substeps(sim, coupling, dt, X_next, change=None):
    """Simulation's sub-steps 1-3 with the markers' memory spread before the viscous step and,
    for free spheres, change = the arguments of share_with_interior after X."""
    sim._advect(dt)
    coupling.apply_memory(sim.u, dt, X_next=X_next)
    if change is not None:
        coupling.share_with_interior(sim.u, X_next, *change)
    sim._viscous(dt)
    sim._project(dt, False)


def marker_K(c, N, dt, centre=(0.5, 0.5, 0.5), V=0.0, retraction=0.367, iterations=12,
             tolerance=1e-8, tol=2e-5, max_steps=4000):
    """(K, steps, fluctuation): the array's drag coefficient with the marker footprint, the sphere
    held at centre (V = 0) or moved at (0, 0, V) from there with the fluid started at V; the
    fluctuation is (max - min) / mean of the relative superficial velocity over the last window."""
    a = (3 * c / (4 * np.pi)) ** (1 / 3)
    h = 1.0 / N
    sim = periodic_box(N, dt, forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -1.0],
                       forcing__gravity_cm_s2=[0, 0, 0])
    nu = sim.implicit_nu
    mc = MarkerCoupling(sim.grid, [a], retraction, sim.helmholtz, sim.poisson, iterations, tolerance)
    sim.u[2] += V
    U_set = np.array([[0.0, 0.0, V]])
    zero, one = np.zeros((1, 3)), np.ones(1)
    window = max(20, int(np.ceil(h / max(abs(V) * dt, 1e-30)))) if V else 20
    hist = []
    for s in range(max_steps):
        X = np.asarray(centre, dtype=float)[None, :] + (s + 0.5) * dt * U_set     # time-centred
        fluid_substeps(sim, mc, dt, X)
        mc.couple(sim.u, sim.p, X, U_set, zero, one, one, [False], U_set, sim.rho_l, nu, dt)
        hist.append(sim.u[2].mean() - V)
        if s > 2 * window and s % 10 == 0:
            m1, m0 = np.mean(hist[-window:]), np.mean(hist[-2 * window:-window])
            if abs(m1 - m0) < tol * abs(m1):
                break
    Us = float(np.mean(hist[-window:]))
    return 1.0 / (6 * np.pi * a * Us), s + 1, (max(hist[-window:]) - min(hist[-window:])) / Us


def marker_settle(dt, t_end, N=32, retraction=0.367, iterations=12, tolerance=1e-8,
                  centre=(0.5, 0.5, 0.5)):
    """accuracy_probe.settle_run with the markers: a free sphere (rho_p 2, R 0.15, mu 0.1 P,
    gravity 100 cm/s^2 along -z) from rest; (U_z, z, momentum error) at t_end, the error being
    that of the total momentum (fluid + excess) against the gravity impulse m_e g t, relative."""
    rho_p, R, grav = 2.0, 0.15, np.array([0.0, 0.0, -100.0])
    sim = periodic_box(N, dt, fluid__viscosity_P=0.1, forcing__gravity_cm_s2=list(grav))
    nu = sim.implicit_nu
    mc = MarkerCoupling(sim.grid, [R], retraction, sim.helmholtz, sim.poisson, iterations, tolerance)
    V = 4.0 / 3.0 * np.pi * R ** 3
    m_e, I_e = np.array([(rho_p - sim.rho_l) * V]), np.array([(rho_p - sim.rho_l) * 0.4 * V * R * R])
    X, U, W = np.array([centre], dtype=float), np.zeros((1, 3)), np.zeros((1, 3))
    for _ in range(int(round(t_end / dt))):
        U_pred = U + dt * grav                              # the predictor: gravity on the excess mass
        X_half = X + 0.5 * dt * U + 0.25 * dt * dt * grav
        fluid_substeps(sim, mc, dt, X_half, (U_pred - U, np.zeros((1, 3)), rho_p, sim.rho_l, [True]))
        U_new, W, _ = mc.couple(sim.u, sim.p, X_half, U_pred, W, m_e, I_e, [True], np.zeros((1, 3)),
                                sim.rho_l, nu, dt)
        X, U = X + 0.5 * dt * (U + U_new), U_new
    n = int(round(t_end / dt))
    total = sim.rho_l * sim.u.reshape(3, -1).sum(axis=1) * sim.grid.h ** 3 + m_e[0] * U[0]
    impulse = m_e[0] * grav * n * dt
    return float(U[0, 2]), float(X[0, 2]), float(np.linalg.norm(total - impulse) / np.linalg.norm(impulse))


def cmd_position(args):
    rng = np.random.default_rng(1)
    offs = {"corner": (0, 0, 0), "face": (0.5, 0.5, 0), "edge": (0.5, 0, 0), "centre": (0.5, 0.5, 0.5),
            "q1": (0.25, 0, 0), "q111": (0.25, 0.25, 0.25), "q3": (0.75, 0.25, 0.5)}
    for r in range(args.random):
        offs[f"rand{r}"] = tuple(rng.random(3))
    for c in args.c:
        for N in args.N:
            h = 1.0 / N
            a = (3 * c / (4 * np.pi)) ** (1 / 3)
            print(f"marker position probe c = {c} N = {N} d/h = {2 * a * N:.1f} retraction {args.retraction} h, "
                  f"nu dt/h2 {args.nudt[0]}")
            Ks = []
            for name, o in list(offs.items())[:args.positions]:
                K, s, _ = marker_K(c, N, args.nudt[0] * h * h, centre=tuple(0.5 + np.array(o) * h),
                                   retraction=args.retraction)
                Ks.append(K)
                print(f"  {name:8s} offset/h {np.round(o, 3)}  K {K:.4f}  ({100 * (K / ZICK_HOMSY[c] - 1):+.2f} % vs ZH)  "
                      f"steps {s}", flush=True)
            Ks = np.array(Ks)
            print(f"  c {c} N {N}: mean {Ks.mean():.4f} ({100 * (Ks.mean() / ZICK_HOMSY[c] - 1):+.2f} % vs ZH "
                  f"{ZICK_HOMSY[c]}), spread (max-min)/mean {100 * np.ptp(Ks) / Ks.mean():.2f} %", flush=True)


def cmd_frame(args):
    c = args.c[0]
    print(f"marker frame probe, c = {c}, retraction {args.retraction} h; K_path: the fixed array's K over "
          f"{args.path} centre positions along the path")
    print("  N  d/h   nu dt/h2  V dt/h    K_path   K_moving  vs path %  fluct %")
    for N in args.N:
        h = 1.0 / N
        a = (3 * c / (4 * np.pi)) ** (1 / 3)
        for nudt in args.nudt:
            dt = nudt * h * h
            Kp = float(np.mean([marker_K(c, N, dt, centre=(0.5, 0.5, 0.5 + k * h / args.path),
                                         retraction=args.retraction)[0] for k in range(args.path)]))
            for cfl in args.cfl:
                K, s, fl = marker_K(c, N, dt, V=-cfl * h / dt, retraction=args.retraction)
                print(f"{N:3d} {2 * a * N:5.1f} {nudt:8.2f} {cfl:8.3f} {Kp:9.4f} {K:10.4f} "
                      f"{100 * (K / Kp - 1):9.2f} {100 * fl:8.2f}", flush=True)


def cmd_settle(args):
    print(f"marker settle probe t_end {args.t_end} N {args.N[0]} retraction {args.retraction} h")
    res = []
    for dt in args.dt:
        v, z, err = marker_settle(dt, args.t_end, N=args.N[0], retraction=args.retraction)
        res.append(v)
        print(f"  dt {dt:.3g}  U_z {v:.6f}  z {z:.6f}  momentum error {err:.1e}", flush=True)
    if len(res) >= 3:
        r = (res[0] - res[1]) / (res[1] - res[2])
        q = args.dt[0] / args.dt[1]
        print(f"  observed order {np.log(abs(r)) / np.log(q):.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("probe", choices=("position", "frame", "settle"))
    ap.add_argument("--dt", type=float, nargs="+", default=[2e-3, 1e-3, 5e-4])
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--N", type=int, nargs="+", default=[16])
    ap.add_argument("--c", type=float, nargs="+", default=[0.064])
    ap.add_argument("--nudt", type=float, nargs="+", default=[10.0], help="nu dt / h^2")
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.05, 0.15, 0.3], help="|V| dt / h")
    ap.add_argument("--retraction", type=float, default=0.367, help="marker shell at R - retraction h")
    ap.add_argument("--positions", type=int, default=99, help="position: the first this many positions")
    ap.add_argument("--random", type=int, default=0, help="position: random positions added")
    ap.add_argument("--path", type=int, default=8, help="frame: fixed positions along the path")
    args = ap.parse_args()
    {"position": cmd_position, "frame": cmd_frame, "settle": cmd_settle}[args.probe](args)


if __name__ == "__main__":
    main()
