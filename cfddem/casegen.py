"""Case generation: a validated slugflow case (CGS) -> an OpenFOAM case + LIGGGHTS input (SI).

Everything OpenFOAM or LIGGGHTS would reject (both exit the process on a bad command) is checked
here first, with one-line ``CaseError`` messages naming key, value and unit.

Written into the case folder
  system/{blockMeshDict,controlDict,fvSchemes,fvSolution}   uniform Cartesian block mesh
  constant/cfddemProperties                                  coupling settings + event states
  0/{U,p,voidfraction}                                       initial fields (fluid at rest)
  in.liggghts, particles.data                                DEM input (same centres as dlm)

Coupling rules asserted (see ``check_coupling``):
  * DEM dt x coupling interval = CFD dt (by construction: DEM dt = cfddem.dt_s / coupling_interval)
  * DEM dt <= RAYLEIGH_FRACTION x the Rayleigh time of the (softened) Hertz contact
  * smoothing length >= particle diameter; cells >= the quadrature spacing d/4 (cells may be
    smaller than a particle: void fraction and drag are averaged over the smoothing length)
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from slugflow.case import AXES, CaseError, event_values, flow_axis, particle_positions

# CGS -> SI
CM = 1e-2            # cm -> m
G_CM3 = 1e3          # g/cm^3 -> kg/m^3
POISE = 0.1          # P -> Pa s
DYN_CM3 = 10.0       # dyn/cm^3 -> Pa/m
DYN_CM2 = 0.1        # dyn/cm^2 -> Pa
CM_S2 = 1e-2         # cm/s^2 -> m/s^2

RAYLEIGH_FRACTION = 0.2       # DEM dt must stay below this fraction of the Rayleigh time
MAX_CFL = 0.5                 # estimated convective Courant number limit (plane Poiseuille peak)
VOID_FRACTION_MIN = 0.25      # clip of the smoothed void fraction
QUADRATURE_LATTICE = 4        # 4^3 lattice -> 32 quadrature points per sphere
DRAG_LAWS = ("difelice", "beetstra", "ergun")   # 'ergun' (packed beds) for verification only
FOAM_HEADER = """FoamFile
{{
    version 2.0;
    format ascii;
    class {cls};
    location "{loc}";
    object {obj};
}}
"""


def _fail(key, value, unit, why):
    u = f" {unit}" if unit else ""
    raise CaseError(f"cfddem: key '{key}' = {value!r}{u}: {why}")


def rayleigh_time(case) -> float:
    """Rayleigh time (s) of the Hertz contact: pi R sqrt(rho/G) / (0.1631 nu + 0.8766)."""
    c = case["contact"]
    E = c["young_modulus_dyn_cm2"] * DYN_CM2 * case["cfddem"]["young_modulus_softening"]
    nu = c["poisson_ratio"]
    G = E / (2 * (1 + nu))
    # the lightest density over all events gives the shortest Rayleigh time
    rho = min([case["particles"]["density_g_cm3"]]
              + [e["set"]["particles.density_g_cm3"] for e in case["events"]
                 if "particles.density_g_cm3" in e["set"]]) * G_CM3
    R = case["particles"]["radius_cm"] * CM
    return math.pi * R * math.sqrt(rho / G) / (0.1631 * nu + 0.8766)


def mesh_counts(case) -> list[int]:
    h = case["cfddem"]["cell_size_cm"]
    return [max(1, int(round(L / h))) for L in case["domain"]["size_cm"]]


def _forcing_si(values, fluid_density_g_cm3) -> dict:
    """The forcing state (SI) of the event keys' values (slugflow.case.EVENT_KEYS, case-file units)."""
    return {"gravity": [g * CM_S2 for g in values["forcing.gravity_cm_s2"]],
            "meanPressureGradient": [g * DYN_CM3 for g in values["forcing.mean_pressure_gradient_dyn_cm3"]],
            "nu": values["fluid.viscosity_P"] * POISE / (fluid_density_g_cm3 * G_CM3),
            "rhoParticle": values["particles.density_g_cm3"] * G_CM3}


def event_states(case) -> list[dict]:
    """The full forcing state (SI) from t = 0 and after every event."""
    rho_f = case["fluid"]["density_g_cm3"]
    values = event_values(case)
    out = [{"time": 0.0, **_forcing_si(values, rho_f)}]
    for ev in case["events"]:
        values = {**values, **ev["set"]}
        out.append({"time": ev["time_s"], **_forcing_si(values, rho_f)})
    return out


def check_coupling(case, inflow=None) -> dict:
    """Validate everything cfddemFoam/LIGGGHTS need; return derived settings (SI)."""
    cd, c, run = case["cfddem"], case["contact"], case["run"]
    if cd["drag"] not in DRAG_LAWS:
        _fail("cfddem.drag", cd["drag"], "", "must be one of " + ", ".join(DRAG_LAWS))
    dt = cd["dt_s"]
    dt_dem = dt / cd["coupling_interval"]
    n = mesh_counts(case)
    L = case["domain"]["size_cm"]
    hx = [L[a] / n[a] for a in range(3)]
    R = case["particles"]["radius_cm"]
    nP = len(particle_positions(case))
    # Void fraction and drag are averaged over the smoothing length, not over a cell (diffusion-based
    # coarse graining, Sun & Xiao 2015; Capecelatro & Desjardins 2013), so cells may be smaller than
    # a particle.  The averaging length must cover a particle, and the cells must resolve the
    # quadrature points that deposit a sphere (spacing 2R/QUADRATURE_LATTICE).
    if nP and cd["smoothing_length_cm"] < 2 * R:
        _fail("cfddem.smoothing_length_cm", cd["smoothing_length_cm"], "cm",
              f"below the particle diameter {2 * R:.4g} cm (the void fraction must be an average over "
              f"at least one particle)")
    if nP and min(hx) < 2 * R / QUADRATURE_LATTICE * (1 - 1e-9):
        _fail("cfddem.cell_size_cm", cd["cell_size_cm"], "cm",
              f"cells below the quadrature spacing {2 * R / QUADRATURE_LATTICE:.4g} cm of a sphere "
              f"(d/{QUADRATURE_LATTICE}) would leave holes in the deposited volume")
    for a in range(3):
        if abs(hx[a] - cd["cell_size_cm"]) > 0.25 * cd["cell_size_cm"]:
            _fail("cfddem.cell_size_cm", cd["cell_size_cm"], "cm",
                  f"domain {AXES[a]} size {L[a]} cm cannot be split into cells of about that size")
    if not 0 < c["restitution"] <= 1:
        _fail("contact.restitution", c["restitution"], "", "must be in (0, 1]")
    if not 0 <= c["poisson_ratio"] < 0.5:
        _fail("contact.poisson_ratio", c["poisson_ratio"], "", "must be in [0, 0.5)")
    if nP:
        tR = rayleigh_time(case)
        if dt_dem > RAYLEIGH_FRACTION * tR:
            _fail("cfddem.dt_s", dt, "s",
                  f"DEM step dt_s/coupling_interval = {dt_dem:.3g} s exceeds {RAYLEIGH_FRACTION} x "
                  f"the Rayleigh time {tR:.3g} s (lower dt_s, raise coupling_interval or soften "
                  f"the modulus with cfddem.young_modulus_softening)")
    else:
        tR = None
    steps = run["end_time_s"] / dt
    if abs(steps - round(steps)) > 1e-6 * max(1.0, steps) or round(steps) < 1:
        _fail("run.end_time_s", run["end_time_s"], "s", f"not a whole number of steps of cfddem.dt_s = {dt} s")
    if run["output_interval_s"] < dt * (1 - 1e-9):
        _fail("run.output_interval_s", run["output_interval_s"], "s", f"shorter than cfddem.dt_s = {dt} s")
    if run["field_output_interval_s"] < dt * (1 - 1e-9):
        _fail("run.field_output_interval_s", run["field_output_interval_s"], "s",
              f"shorter than cfddem.dt_s = {dt} s")
    states = event_states(case)
    # convective Courant number estimate from the clear-channel peak velocity (plane Poiseuille
    # between the walls normal to gravity, or the imposed inflow velocity)
    walls = [a for a in range(3) if case["domain"]["boundaries"][a] == "wall"]
    umax = 0.0
    for s in states:
        G = np.linalg.norm(s["meanPressureGradient"])
        mu = s["nu"] * case["fluid"]["density_g_cm3"] * G_CM3
        if walls:
            H = max(L[a] for a in walls) * CM
            umax = max(umax, G * H ** 2 / (8 * mu))
    if inflow is not None:
        umax = max(umax, abs(inflow["velocity_m_s"]))
    cfl = umax * dt / (min(hx) * CM)
    if cfl > MAX_CFL:
        _fail("cfddem.dt_s", dt, "s", f"estimated Courant number {cfl:.3g} exceeds {MAX_CFL} "
              f"(peak velocity {umax:.3g} m/s, cell {min(hx):.3g} cm)")
    return {"n": n, "h_cm": hx, "dt": dt, "dt_dem": dt_dem, "rayleigh_time_s": tR,
            "cfl_estimate": cfl, "states": states, "n_particles": nP}


# ------------------------------------------------------------------------------------------------
# writers
# ------------------------------------------------------------------------------------------------
def _vec(v):
    return "(" + " ".join(f"{x:.17g}" for x in v) + ")"


def _foam(path: Path, cls, obj, body, loc="system"):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(FOAM_HEADER.format(cls=cls, loc=loc, obj=obj) + body)


PATCH_FACES = {  # vertex quads of the single block, outward normals
    (0, 0): "(0 4 7 3)", (0, 1): "(1 2 6 5)",
    (1, 0): "(0 1 5 4)", (1, 1): "(3 7 6 2)",
    (2, 0): "(0 3 2 1)", (2, 1): "(4 5 6 7)",
}


def patch_types(case, inflow=None):
    """[(name, kind)] per axis side: kind 'wall', 'cyclic', 'inlet' or 'outlet'."""
    out = {}
    for a in range(3):
        for side in (0, 1):
            name = f"{AXES[a]}{'min' if side == 0 else 'max'}"
            if inflow is not None and inflow["axis"] == a:
                kind = "inlet" if side == 0 else "outlet"
            elif case["domain"]["boundaries"][a] == "periodic":
                kind = "cyclic"
            else:
                kind = "wall"
            out[(a, side)] = (name, kind)
    return out


def write_block_mesh(case_dir, case, n, patches):
    L = [x * CM for x in case["domain"]["size_cm"]]
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
    vtxt = "\n".join("    " + _vec([v[i] * L[i] for i in range(3)]) for v in verts)
    bnd = []
    for (a, side), (name, kind) in patches.items():
        if kind == "cyclic":
            other = patches[(a, 1 - side)][0]
            bnd.append(f"    {name} {{ type cyclic; neighbourPatch {other}; faces ({PATCH_FACES[(a, side)]}); }}")
        else:
            t = "wall" if kind == "wall" else "patch"
            bnd.append(f"    {name} {{ type {t}; faces ({PATCH_FACES[(a, side)]}); }}")
    body = (f"convertToMeters 1;\nvertices\n(\n{vtxt}\n);\n"
            f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1)\n);\n"
            f"edges ();\nboundary\n(\n" + "\n".join(bnd) + "\n);\nmergePatchPairs ();\n")
    _foam(Path(case_dir) / "system/blockMeshDict", "dictionary", "blockMeshDict", body)


def write_fields(case_dir, patches, inflow=None):
    def bc(field):
        lines = []
        for (a, side), (name, kind) in patches.items():
            if kind == "cyclic":
                lines.append(f"    {name} {{ type cyclic; }}")
            elif field == "U":
                if kind == "wall":
                    lines.append(f"    {name} {{ type noSlip; }}")
                elif kind == "inlet":
                    u = [0.0, 0.0, 0.0]
                    u[inflow["axis"]] = inflow["velocity_m_s"]
                    # cfddemFoam resets the value to the superficial velocity / eps on the patch
                    lines.append(f"    {name} {{ type fixedValue; value uniform {_vec(u)}; }}")
                else:
                    lines.append(f"    {name} {{ type zeroGradient; }}")
            elif field == "p":
                if kind == "outlet":
                    lines.append(f"    {name} {{ type fixedValue; value uniform 0; }}")
                else:
                    lines.append(f"    {name} {{ type zeroGradient; }}")
            else:
                lines.append(f"    {name} {{ type zeroGradient; }}")
        return "\n".join(lines)

    specs = {"U": ("volVectorField", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)"),
             "p": ("volScalarField", "[0 2 -2 0 0 0 0]", "uniform 0"),
             "voidfraction": ("volScalarField", "[0 0 0 0 0 0 0]", "uniform 1")}
    for name, (cls, dims, val) in specs.items():
        _foam(Path(case_dir) / "0" / name, cls, name,
              f"dimensions {dims};\ninternalField {val};\nboundaryField\n{{\n{bc(name)}\n}}\n", loc="0")


def write_system(case_dir, case, d, needs_ref):
    run = case["run"]
    body = (f"application cfddemFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\n"
            f"endTime {run['end_time_s']:.17g};\ndeltaT {d['dt']:.17g};\n"
            f"writeControl adjustableRunTime;\nwriteInterval {run['field_output_interval_s']:.17g};\n"
            f"purgeWrite 0;\nwriteFormat ascii;\nwritePrecision 10;\nwriteCompression off;\n"
            f"timeFormat general;\ntimePrecision 8;\nrunTimeModifiable false;\n")
    _foam(Path(case_dir) / "system/controlDict", "dictionary", "controlDict", body)
    schemes = """ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    default none;
    div(phi,U) Gauss limitedLinearV 1;
    div(((nu*voidfraction)*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
"""
    _foam(Path(case_dir) / "system/fvSchemes", "dictionary", "fvSchemes", schemes)
    solution = f"""solvers
{{
    p {{ solver PCG; preconditioner DIC; tolerance 1e-10; relTol 0.01; }}
    pFinal {{ $p; relTol 0; }}
    U {{ solver PBiCGStab; preconditioner DILU; tolerance 1e-12; relTol 0; }}
    voidfraction {{ solver PCG; preconditioner DIC; tolerance 1e-12; relTol 0; }}
}}
PISO
{{
    momentumPredictor yes;
    nCorrectors 2;
    nNonOrthogonalCorrectors 0;
    pRefCell 0;
    pRefValue 0;
}}
"""
    _foam(Path(case_dir) / "system/fvSolution", "dictionary", "fvSolution", solution)


def write_properties(case_dir, case, d, inflow=None):
    cd = case["cfddem"]
    L = [x * CM for x in case["domain"]["size_cm"]]
    periodic = [int(b == "periodic" and not (inflow and inflow["axis"] == a))
                for a, b in enumerate(case["domain"]["boundaries"])]
    ev = "\n".join(
        f"    e{i} {{ time {s['time']:.17g}; gravity {_vec(s['gravity'])}; "
        f"meanPressureGradient {_vec(s['meanPressureGradient'])}; nu {s['nu']:.17g}; "
        f"rhoParticle {s['rhoParticle']:.17g}; }}" for i, s in enumerate(d["states"]))
    axis = inflow["axis"] if inflow else flow_axis(case)
    body = (f"rhoFluid {case['fluid']['density_g_cm3'] * G_CM3:.17g};\n"
            f"couplingInterval {cd['coupling_interval']};\n"
            f"demTimeStep {d['dt_dem']:.17g};\n"
            f"drag {cd['drag']};\n"
            f"smoothingLength {cd['smoothing_length_cm'] * CM:.17g};\n"
            f"wallLayer {cd['wall_layer']};\n"
            f"voidFractionMin {VOID_FRACTION_MIN};\n"
            f"quadratureLattice {QUADRATURE_LATTICE};\n"
            f"particlesFixed {'true' if case['particles']['motion'] == 'fixed' else 'false'};\n"
            f"boxMin (0 0 0);\nboxMax {_vec(L)};\nnCells ({d['n'][0]} {d['n'][1]} {d['n'][2]});\n"
            f"periodic ({periodic[0]} {periodic[1]} {periodic[2]});\n"
            f"flowAxis {axis};\n"
            f"outputInterval {case['run']['output_interval_s']:.17g};\n"
            f"demInput \"in.liggghts\";\nseriesDir \"series\";\n"
            + (f"inflowPatch {AXES[inflow['axis']]}min;\ninflowSuperficialVelocity "
               f"{_vec([inflow['velocity_m_s'] if a == inflow['axis'] else 0.0 for a in range(3)])};\n"
               if inflow else "")
            + 
            f"events\n{{\n{ev}\n}}\n")
    _foam(Path(case_dir) / "constant/cfddemProperties", "dictionary", "cfddemProperties", body,
          loc="constant")


def write_liggghts(case_dir, case, d, inflow=None):
    X = particle_positions(case) * CM
    R = case["particles"]["radius_cm"] * CM
    rho_p = case["particles"]["density_g_cm3"] * G_CM3
    L = [x * CM for x in case["domain"]["size_cm"]]
    lines = ["LIGGGHTS data file written by cfddem.casegen (SI units)", "",
             f"{len(X)} atoms", "1 atom types", ""]
    for a in range(3):
        lines.append(f"0 {L[a]:.17g} {'xyz'[a]}lo {'xyz'[a]}hi")
    lines += ["", "Atoms", ""]
    for i, x in enumerate(X):
        xi = [x[a] % L[a] if case["domain"]["boundaries"][a] == "periodic" else x[a] for a in range(3)]
        lines.append(f"{i + 1} 1 {2 * R:.17g} {rho_p:.17g} {xi[0]:.17g} {xi[1]:.17g} {xi[2]:.17g}")
    (Path(case_dir) / "particles.data").write_text("\n".join(lines) + "\n")

    c, cd = case["contact"], case["cfddem"]
    E = c["young_modulus_dyn_cm2"] * DYN_CM2 * cd["young_modulus_softening"]
    periodic = [b == "periodic" and not (inflow and inflow["axis"] == a)
                for a, b in enumerate(case["domain"]["boundaries"])]
    s0 = d["states"][0]
    g = np.array(s0["gravity"])
    gmag = np.linalg.norm(g) * (1 - case["fluid"]["density_g_cm3"] * G_CM3 / s0["rhoParticle"])
    gdir = g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, -1.0])
    if gmag < 0:
        gmag, gdir = -gmag, -gdir
    # contact history (Mindlin) needs atom ids, which LIGGGHTS enables only when atoms exist
    tangential = "history" if len(X) else "no_history"
    dump_every = max(1, int(round(case["run"]["field_output_interval_s"] / d["dt_dem"])))
    inp = [
        "# LIGGGHTS input written by cfddem.casegen: granular spheres, Hertz-Mindlin, SI units",
        "atom_style granular",
        # an atom map needs ids, which LIGGGHTS only enables when there are atoms
        "atom_modify map array" if len(X) else "atom_modify sort 0 0.0",
        "boundary " + " ".join("p" if p else "f" for p in periodic),
        "newton off", "communicate single vel yes", "units si",
        "read_data particles.data",
        f"neighbor {0.2 * R:.17g} bin", "neigh_modify delay 0",
        f"fix m1 all property/global youngsModulus peratomtype {E:.17g}",
        f"fix m2 all property/global poissonsRatio peratomtype {c['poisson_ratio']:.17g}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {c['restitution']:.17g}",
        f"fix m4 all property/global coefficientFriction peratomtypepair 1 {c['friction']:.17g}",
        f"pair_style gran model hertz tangential {tangential}", "pair_coeff * *",
        f"timestep {d['dt_dem']:.17g}",
    ]
    for a in range(3):
        if not periodic[a]:
            for side, val in (("lo", 0.0), ("hi", L[a])):
                inp.append(f"fix wall_{'xyz'[a]}{side} all wall/gran model hertz tangential {tangential} "
                           f"primitive type 1 {'xyz'[a]}plane {val:.17g}")
    motion = case["particles"]["motion"]
    if motion == "free":
        inp.append("fix integrate all nve/sphere")
    elif motion == "prescribed":
        v = [u * CM for u in case["particles"]["prescribed_velocity_cm_s"]]
        inp.append(f"fix integrate all move linear {v[0]:.17g} {v[1]:.17g} {v[2]:.17g}")
    inp += [
        f"fix cfddem_gravity all gravity {gmag:.17g} vector {gdir[0]:.17g} {gdir[1]:.17g} {gdir[2]:.17g}",
    ]
    if len(X):   # couple/cfd needs atoms with ids
        inp += ["fix cfd all couple/cfd couple_every 0 mpi", "fix cfd2 all couple/cfd/force"]
    inp += [
        "thermo_style custom step atoms ke", "thermo 10000", "thermo_modify lost error norm no",
        f"dump vtk all custom/vtk {dump_every} post/particles_*.vtk id x y z vx vy vz "
        "omegax omegay omegaz fx fy fz radius",
    ]
    (Path(case_dir) / "in.liggghts").write_text("\n".join(inp) + "\n")
    (Path(case_dir) / "post").mkdir(exist_ok=True)


def generate(case, case_dir, inflow=None) -> dict:
    """Validate and write the OpenFOAM/LIGGGHTS case.  inflow (verification only):
    {'axis': a, 'velocity_m_s': U} turns that axis into a fixed-velocity inlet at its minimum and
    a fixed-pressure outlet at its maximum (DEM walls at both ends).  Returns derived settings."""
    d = check_coupling(case, inflow)
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    patches = patch_types(case, inflow)
    write_block_mesh(case_dir, case, d["n"], patches)
    write_fields(case_dir, patches, inflow)
    needs_ref = not any(k == "outlet" for _, k in patches.values())
    write_system(case_dir, case, d, needs_ref)
    write_properties(case_dir, case, d, inflow)
    write_liggghts(case_dir, case, d, inflow)
    return d
