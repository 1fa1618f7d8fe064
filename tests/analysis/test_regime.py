"""Regime map metrics and classification (analysis/regime.py) on synthetic particle data with known
answers (analysis.synthetic: every particle of initial layer k moves with the flow at U_k(1 - e^{-t/tau})
and rises by a_k(1 - e^{-t/tau})), the point names and overrides, the table and the figures."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis import regime
from analysis.runs import load_run
from analysis.synthetic import write_run
from slugflow.case import load_case, particle_positions

CASE_A = "cases/A.yaml"
R = 0.1
H = 1.8
HEIGHTS = np.array([0.14, 0.42, 0.70])          # the three lattice rows of case A (cm)
V_SPHERE = 4 / 3 * math.pi * R ** 3


def synthetic(tmp_path, speeds, rises=(0.0, 0.0, 0.0), tau=0.05, end=0.9, point="g981_G100_mu1"):
    case = load_case(CASE_A, [f"run.end_time_s={end}"] + regime.point_overrides(load_case(CASE_A), point))
    write_run(tmp_path / point, case, layer_speeds=speeds, layer_rises=rises, tau=tau)
    return regime.point_metrics(load_run(tmp_path / point), point)


def tracer_speeds(scale):
    """Passive tracers of the clear channel's Poiseuille profile at the lattice rows."""
    return list(scale * HEIGHTS * (H - HEIGHTS))


# --- names and overrides ----------------------------------------------------------------------------
def test_point_names_round_trip():
    assert regime.point_name(371, 200, 5) == "g371_G200_mu5"
    assert regime.point_name(98.0, 50, 0.5) == "g98_G50_mu0p5"
    assert regime.parse_point("g98_G50_mu0p5") == {"gravity_cm_s2": 98.0, "gradient_dyn_cm3": 50.0, "viscosity_P": 0.5}
    with pytest.raises(ValueError, match="g<gravity>_G<gradient>_mu<viscosity>"):
        regime.parse_point("A")


def test_sweep_has_every_combination():
    pts = regime.sweep_points({"gravity_cm_s2": [981, 371, 162, 98], "gradient_dyn_cm3": [50, 100, 200, 400],
                               "viscosity_P": [1, 5]})
    assert len(pts) == 32 == len(set(pts)) and "g162_G400_mu5" in pts


def test_overrides_keep_directions_and_validate():
    base = load_case(CASE_A)
    case = load_case(CASE_A, regime.point_overrides(base, "g371_G200_mu5"))
    assert case["forcing"]["gravity_cm_s2"] == [-371.0, 0.0, 0.0]               # along -x, as in A
    assert case["forcing"]["mean_pressure_gradient_dyn_cm3"] == [0.0, 0.0, 200.0]
    assert case["fluid"]["viscosity_P"] == 5.0
    assert case["particles"] == base["particles"] and case["domain"] == base["domain"]


# --- geometry ---------------------------------------------------------------------------------------
def test_periodic_extent_wraps():
    # centres at 3.5 and 0.1 cm on a 3.6 cm period are 0.2 cm apart across the seam
    assert regime.periodic_extent([3.5, 0.1], 3.6, 0.2) == pytest.approx(0.4)
    assert regime.periodic_extent([3.5 + 7.2, 0.1 - 3.6], 3.6, 0.2) == pytest.approx(0.4)   # unwrapped input
    assert regime.periodic_extent([0.0, 0.9, 1.8, 2.7], 3.6, 0.2) == pytest.approx(3.6 - 0.9 + 0.2)
    assert regime.periodic_extent([0.0, 0.9, 1.8, 2.7], 3.6, 1.0) == pytest.approx(3.6)       # capped


def test_cloud_geometry_of_the_base_lattice():
    case = load_case(CASE_A)
    X = particle_positions(case)
    frame = pd.DataFrame({"x_cm": X[:, 0], "y_cm": X[:, 1], "z_cm": X[:, 2]})
    geo = regime.cloud_geometry(frame, case)
    assert geo["length_cm"] == pytest.approx(7 * 0.28 + 0.2)        # 8 rows along z, surface to surface
    assert geo["height_cm"] == pytest.approx(2 * 0.28 + 0.2)        # 3 rows in x
    assert geo["width_cm"] == pytest.approx(0.8)                    # covers the y period
    assert geo["solid_fraction"] == pytest.approx(72 * V_SPHERE / (2.16 * 0.76 * 0.8))   # 0.23
    # the same lattice shifted across the z seam has the same extent
    frame["z_cm"] = (frame["z_cm"] + 2.5) % 3.6
    assert regime.cloud_geometry(frame, case)["length_cm"] == pytest.approx(2.16)


def test_shear_index_limits():
    assert regime.shear_index([5.0, 5.0, 5.0], HEIGHTS, H) == pytest.approx(0.0)
    assert regime.shear_index(tracer_speeds(30.0), HEIGHTS, H) == pytest.approx(1.0)


# --- metrics and regimes ----------------------------------------------------------------------------
def test_rigid_plug(tmp_path):
    m = synthetic(tmp_path, (20.0, 20.0, 20.0))
    assert m["slug_speed_cm_s"] == pytest.approx(20.0, rel=1e-3)     # tau = 0.05 s: e^-13.5 left at 0.675 s
    assert m["mobility_cm4_dyn_s"] == pytest.approx(0.2, rel=1e-3)
    assert m["speed_over_poiseuille_mean"] == pytest.approx(20.0 / (100 * H ** 2 / 12), rel=1e-3)
    assert m["shear_index"] == pytest.approx(0.0, abs=1e-6)
    assert m["slug_length_ratio"] == pytest.approx(1.0) and m["solid_fraction_ratio"] == pytest.approx(1.0)
    assert m["slug_height_ratio"] == pytest.approx(1.0)
    assert m["com_rise_R"] == pytest.approx(0.0, abs=1e-9)
    assert m["steady"] and m["regime"] == "plug"


def test_sheared_slug_like_tracers(tmp_path):
    m = synthetic(tmp_path, tracer_speeds(40.0))
    assert m["shear_index"] == pytest.approx(1.0, rel=1e-3)
    assert m["layer_speed_cm_s"] == pytest.approx(tracer_speeds(40.0), rel=1e-3)
    assert m["regime"] == "sheared slug"
    # the layers separate along the flow: the cloud grows and thins
    assert m["slug_length_ratio"] > 1.2 and m["solid_fraction_ratio"] < 0.9


def test_lifted(tmp_path):
    m = synthetic(tmp_path, (20.0, 20.0, 20.0), rises=(0.15, 0.15, 0.15))
    assert m["com_rise_R"] == pytest.approx(1.5, rel=1e-3)
    assert m["regime"] == "lifted / dispersed"


def test_dispersed(tmp_path):
    # the two lower rows sink by 0.035 cm, the top row rises by 0.36 cm: the cloud's height grows from
    # 0.76 to 1.155 cm (x 1.52) while the centre of mass rises by 0.29/3 = 0.097 cm, less than R
    m = synthetic(tmp_path, (20.0, 20.0, 20.0), rises=(-0.035, -0.035, 0.36))
    assert m["slug_height_ratio"] == pytest.approx(1.155 / 0.76, rel=1e-3)
    assert m["com_rise_R"] == pytest.approx(0.29 / 3 / R, rel=1e-3) and m["com_rise_R"] < regime.LIFT_R
    assert m["regime"] == "lifted / dispersed"


def test_settled_bed(tmp_path):
    m = synthetic(tmp_path, (0.0, 1.0, 2.0), rises=(0.0, 0.0, 0.0))
    assert m["bottom_over_mean"] == pytest.approx(0.0, abs=1e-9)
    assert m["regime"] == "settled bed"


def test_not_steady_while_accelerating(tmp_path):
    m = synthetic(tmp_path, (20.0, 20.0, 20.0), tau=1.0)
    # u = U (1 - e^{-t}) over the last quarter of 0.9 s changes by far more than 5 % of itself
    assert m["speed_drift"] > regime.STEADY_DRIFT and not m["steady"]


def test_classify_thresholds_and_precedence():
    base = {"com_rise_R": 0.2, "slug_height_ratio": 1.1, "bottom_over_mean": 0.6, "shear_index": 0.8}
    assert regime.classify(base) == "sheared slug"
    assert regime.classify(dict(base, shear_index=0.49)) == "plug"
    assert regime.classify(dict(base, slug_height_ratio=1.51)) == "lifted / dispersed"
    assert regime.classify(dict(base, com_rise_R=1.01, shear_index=0.1)) == "lifted / dispersed"
    assert regime.classify(dict(base, com_rise_R=0.0, bottom_over_mean=0.05)) == "settled bed"
    assert regime.classify(dict(base, com_rise_R=0.3, bottom_over_mean=0.05)) == "sheared slug"   # rising: no bed


# --- table, disagreement, figures, report -------------------------------------------------------------
def _metrics(point, sim, U, regime_name="plug"):
    p = regime.parse_point(point)
    return dict(p, point=point, simulator=sim, regime=regime_name, steady=True, slug_speed_cm_s=U,
                mobility_cm4_dyn_s=U / p["gradient_dyn_cm3"], layer_speed_cm_s=[U, U, U], com_rise_R=0.0,
                shear_index=0.0, run_info={"wall_time_s": 1.0})


def test_table_and_disagreement():
    ms = [_metrics("g981_G100_mu1", "dlm", 20.0), _metrics("g981_G100_mu1", "cfddem", 23.0),
          _metrics("g98_G100_mu1", "dlm", 24.0), _metrics("g98_G100_mu1", "cfddem", 40.0, "sheared slug")]
    df = regime.regime_table(ms, bands={("g981_G100_mu1", "dlm"): 1.0, ("g981_G100_mu1", "cfddem"): 4.6})
    assert len(df) == 4 and list(df.columns) == regime.COLUMNS
    dis = regime.disagreement(df).set_index("point")
    # measured bands: |20 - 23| / (1 + 4.6) < 1, agree
    assert dis.loc["g981_G100_mu1", "difference_over_band"] == pytest.approx(3 / 5.6)
    assert dis.loc["g981_G100_mu1", "band_sources"] == "measured/measured"
    # no band at g98: each method's relative band at mu = 1 (0.05 and 0.2) is assumed: 1.2 + 8 = 9.2
    assert dis.loc["g98_G100_mu1", "combined_band_cm_s"] == pytest.approx(0.05 * 24 + 0.2 * 40)
    assert dis.loc["g98_G100_mu1", "difference_over_band"] == pytest.approx(16 / 9.2)
    assert bool(dis.loc["g98_G100_mu1", "regimes_differ"]) and not bool(dis.loc["g981_G100_mu1", "regimes_differ"])


def test_figures_and_report_section(tmp_path):
    ms = [_metrics(p, s, u) for p, s, u in (("g981_G100_mu1", "dlm", 20.0), ("g981_G100_mu1", "cfddem", 23.0),
                                             ("g98_G400_mu5", "dlm", 30.0), ("g98_G400_mu5", "cfddem", 28.0))]
    csv = tmp_path / "regime.csv"
    regime.regime_table(ms).to_csv(csv, index=False)
    paths = regime.write_figures(csv, tmp_path / "regime")
    assert [p.name for p in paths] == [f"{n}.png" for n in regime.FIGURES]
    for p in paths:
        assert p.read_bytes()[:4] == b"\x89PNG" and p.stat().st_size > 5000
    md = regime.report_section(tmp_path)
    assert "## Regime map" in md and "g98_G400_mu5" in md and "regime/regime_map.png" in md
    assert "Not run" in regime.report_section(tmp_path / "nothing")


def test_cli_refuses_a_bad_run_dir(tmp_path, capsys):
    out = tmp_path / "m.json"
    assert regime.main(["metrics", str(tmp_path / "missing"), str(out)]) == 1
    assert "missing" in capsys.readouterr().err and not out.exists()


# --- the sweep in the workflow (dry run) ----------------------------------------------------------------
@pytest.mark.workflow
def test_dry_run_plans_the_whole_map(tmp_path):
    import shutil
    import subprocess
    import sys
    from pathlib import Path
    import yaml
    root = Path(__file__).resolve().parents[2]
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=root,
                           capture_output=True, text=True, check=True).stdout.split("\0")
    repo = tmp_path / "repo"
    for f in filter(None, files):
        if (root / f).is_file() and not f.startswith(("docs/results/", "results/")):
            (repo / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / f, repo / f)
    cfg = yaml.safe_load((root / "config/config.yaml").read_text())
    points = regime.sweep_points(cfg["regime"])
    bands = cfg["profiles"]["full"]["regime"]["second_resolution"]["points"]
    r = subprocess.run([sys.executable, "-m", "snakemake", "-n", "-p", "--cores", "2", "regime_map"], cwd=repo,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    out = r.stdout + r.stderr
    counts = {line.split()[0]: int(line.split()[1]) for line in out.splitlines()
              if len(line.split()) == 2 and line.split()[1].isdigit()}
    assert len(points) == 32
    assert counts["regime_dlm_run"] == counts["regime_cfddem_run"] == 32 + len(bands)
    assert counts["regime_metrics"] == 2 * (32 + len(bands)) and counts["regime_table"] == 1
    # one point's dlm command: the base case file with the point's overrides and the regime resolution
    assert ("dlm run cases/A.yaml --out results/regime/dlm/g371_G200_mu5 --set 'forcing.gravity_cm_s2=[-371, 0, 0]'"
            " --set 'forcing.mean_pressure_gradient_dyn_cm3=[0, 0, 200]' --set fluid.viscosity_P=5"
            " --set dlm.h_cm=0.05 --set dlm.collision.model=hertz") in out
    assert f"results/regime/dlm-res2/{bands[0]}/slug.csv" in out
