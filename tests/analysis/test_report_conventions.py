"""Report, index, publish and first-hour conventions: markdown rendered by a real markdown library,
contents with links, wide tables made narrow, claims notes kept, the smoke warning first, the revision
stated once; every figure on the index page; publish refuses results of unclean or mixed revisions;
command-line conventions (--version, help, program-name prefix); README, LICENSE, CITATION, template."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis import publish as pub
from analysis.report import claims_pivot, md_table, revision_line, slug, to_html

ROOT = Path(__file__).resolve().parents[2]


def test_md_table_transposes_or_splits_wide_tables():
    wide = pd.DataFrame({"case": ["A", "B"], **{f"c{k}": [1.23456789, 2.0] for k in range(20)}})
    t = md_table(wide).splitlines()
    assert t[0].startswith("| case | A | B |") and len(t) == 22           # transposed: 20 rows
    assert "| c0 | 1.235 | 2 |" in t                                       # 4 significant digits
    many = pd.DataFrame({"run": [f"r{k}" for k in range(15)], **{f"c{k}": np.arange(15.0) for k in range(20)}})
    parts = md_table(many).split("\n\n")
    assert len(parts) == 3
    for part in parts:
        header = part.splitlines()[0]
        assert header.startswith("| run |") and header.count("|") - 1 <= 9


def test_html_is_real_markdown_with_anchors():
    text = ("# T\n\nContents: [Summary](#summary)\n\n## Summary\n\n**bold** *it* `code` [link](x.html)\n\n"
            "| a | b |\n|---|---|\n| 1 \\| 2 | <script> |\n\n![cap](fig.png)\n")
    h = to_html(text, "t")
    assert '<h2 id="summary">' in h and 'href="#summary"' in h
    assert "<strong>bold</strong>" in h and "<em>it</em>" in h and "<code>code</code>" in h
    assert '<a href="x.html">link</a>' in h and '<img src="fig.png" alt="cap"' in h
    assert "<table" in h and "<td>1 | 2</td>" in h and "<script>" not in h
    assert "**" not in h and "`" not in h
    assert slug("Cross-validation: dlm vs cfddem") == "cross-validation-dlm-vs-cfddem"


def test_revision_line():
    one = pd.DataFrame({"git revision": ["abc", "abc"]})
    assert "one clean git revision, `abc`" in revision_line(one)
    mixed = pd.DataFrame({"git revision": ["abc", "def-dirty", "def-dirty"]})
    line = revision_line(mixed)
    assert line.startswith("**Not from one clean revision:**") and "2 runs from a revision with" in line


def test_claims_notes_are_kept():
    rows = [{"simulator": s, "claim": 1, "cases": "A", "metric": "m", "expected": "> 0", "value": 1.0,
             "holds": "yes", "note": n} for s, n in (("dlm", "not steady (A phase 0: drift 0.06)"), ("cfddem", ""))]
    p = claims_pivot(pd.DataFrame(rows), notes=True)
    assert p["notes"].iloc[0] == "dlm: not steady (A phase 0: drift 0.06)"


def _runs(tmp_path, revs):
    for k, r in enumerate(revs):
        d = tmp_path / "res" / "dlm" / f"C{k}"
        d.mkdir(parents=True)
        (d / "run.json").write_text(json.dumps({"git_revision": r, "wall_time_s": 1.0}))
        (d / "slug.csv").write_text("t_s\n0\n")
    return tmp_path / "res"


@pytest.mark.parametrize("revs, needle", [(["abc", "abc-dirty"], "uncommitted"), (["abc", "def"], "2 git revisions"),
                                          ([None], "uncommitted changes or none")])
def test_publish_refuses_unclean_or_mixed_revisions(tmp_path, revs, needle):
    res = _runs(tmp_path, revs)
    with pytest.raises(pub.PublishError, match=needle):
        pub.publish(res, tmp_path / "dest", "full")
    assert not (tmp_path / "dest").exists()


def test_publish_states_the_one_revision(tmp_path):
    res = _runs(tmp_path, ["abc", "abc"])
    pub.publish(res, tmp_path / "dest", "full")
    assert "Every run below comes from git revision `abc` (clean)." in (tmp_path / "dest/README.md").read_text()


@pytest.mark.parametrize("member", ["dlm-ens/A/s3", "regime/cfddem/g162_G100_mu5"])
def test_publish_checks_ensemble_members_and_regime_points(tmp_path, member):
    res = _runs(tmp_path, ["abc"])
    d = res / member
    d.mkdir(parents=True)
    (d / "run.json").write_text(json.dumps({"git_revision": "abc-dirty", "wall_time_s": 1.0}))
    with pytest.raises(pub.PublishError, match=f"uncommitted.*{member}"):
        pub.publish(res, tmp_path / "dest", "full")
    assert not (tmp_path / "dest").exists()


def test_publish_leaves_the_smoke_runs_out_of_the_full_profile(tmp_path):
    res = _runs(tmp_path, ["abc"])
    d = res / "smoke" / "dlm" / "A"
    d.mkdir(parents=True)
    (d / "run.json").write_text(json.dumps({"git_revision": "old-dirty", "wall_time_s": 1.0}))
    pub.publish(res, tmp_path / "dest", "full")
    readme = (tmp_path / "dest/README.md").read_text()
    assert "`abc` (clean)" in readme and "old-dirty" not in readme


def test_committed_results_come_from_one_clean_revision():
    pub.check_revisions(ROOT / "docs" / "results", "full")


def test_index_shows_compare_figures_and_bands(tmp_path):
    from analysis.index import write_index
    pngs = []
    for rel in ("dlm/A/figures/fig5_2a_com.png", "compare/A/overlay.png", "compare-hertz/A/snapshots.png",
                "compare/bands.png", "dlm/walls/walls.png"):
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"png")
        pngs.append(p)
    write_index(tmp_path / "index.html", pngs)
    h = (tmp_path / "index.html").read_text()
    for rel in ("compare/A/overlay.png", "compare-hertz/A/snapshots.png", "compare/bands.png"):
        assert f"src='{rel}'" in h
    assert "compare-hertz / case A" in h


def test_bands_figure_says_why_a_bar_is_missing(tmp_path):
    from analysis.bands import fig_bands
    js = []
    for case, band in (("A", 1.0), ("B", None)):
        c = {"case": case, "test": "dlm", "ref": "cfddem",
             "slug": {"phases": [{"steady_speed_test_cm_s": 20.0, "steady_speed_ref_cm_s": 22.0}]},
             "bands": {"cfddem": {"band": 2.0}, **({"dlm": {"band": band}} if band else {})}}
        p = tmp_path / f"{case}.json"
        p.write_text(json.dumps(c))
        js.append(p)
    assert fig_bands(js, tmp_path / "bands.png") == {"dlm": ["B"]}
    assert (tmp_path / "bands.png").stat().st_size > 1000


def _cli(*args):
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "NUMBA_NUM_THREADS": "1"})


def test_command_line_conventions():
    v = _cli("dlm", "--version")
    assert v.returncode == 0 and re.match(r"dlm \d+\.\d+\.\d+ \(git ", v.stdout)
    v = _cli("cfddem", "--version")
    assert v.returncode == 0 and v.stdout.startswith("cfddem ")
    h = _cli("dlm", "--help")
    assert "``" not in h.stdout and "validate a case" in h.stdout and "run a case" in h.stdout
    e = _cli("cfddem", "check", "cases/A.yaml", "--set", "contact.restitution=5")
    assert e.returncode == 2 and e.stderr.startswith("cfddem: error: A.yaml: key 'contact.restitution'")
    e = _cli("cfddem", "run", "cases/A.yaml", "--out", "a b")
    assert e.returncode == 2 and "white space" in e.stderr and len(e.stderr.strip().splitlines()) == 1
    e = _cli("dlm", "run", "cases/A.yaml", "--threads", "x", "--out", "y")
    assert e.returncode == 2 and len(e.stderr.strip().splitlines()) == 1 and e.stderr.startswith("dlm: error:")
    ok = _cli("cfddem", "check", "cases/TEMPLATE.yaml.example")
    assert ok.returncode == 0 and "ok | mesh 9 x 4 x 18 cells" in ok.stdout
    assert _cli("dlm", "check", "cases/TEMPLATE.yaml.example").returncode == 0


def test_cfddem_check_refuses_too_many_ranks_and_too_big_a_mesh(monkeypatch, capsys):
    from cfddem import runner
    from cfddem.cli import main
    assert main(["check", str(ROOT / "cases/A.yaml"), "--np", "1000"]) == 2
    assert "--np = 1000: must be in 1.." in capsys.readouterr().err
    monkeypatch.setattr(runner, "MAX_CELLS", 100)
    assert main(["check", str(ROOT / "cases/A.yaml")]) == 2
    assert "mesh of 648 cells needs about" in capsys.readouterr().err


def test_readme_and_project_files():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.encode()) < 10_000
    assert "make smoke" in readme.split("## ")[1] and "make smoke-dlm" in readme
    assert "make figures" in readme and "make test" in readme
    assert "Numerical Study of Pneumatic Conveying of Powders" in readme and "January 2003" in readme
    assert "/work/" not in readme and "../" not in readme
    for link in re.findall(r"\]\(([^)#]+)", readme):
        if not link.startswith("http"):
            assert (ROOT / link).exists(), link
    assert "MIT License" in (ROOT / "LICENSE").read_text() and "slugflow developers" in (ROOT / "LICENSE").read_text()
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["license"] == "MIT" and cff["references"][0]["authors"][0]["family-names"] == "Qureshi"
    make = (ROOT / "Makefile").read_text()
    assert re.search(r"^smoke-dlm: setup-python", make, re.M) and "simulators=[dlm]" in make
    assert re.search(r"^figures: setup", make, re.M) and re.search(r"^test: setup", make, re.M)


def test_round_off_panels_are_named_not_plotted():
    from analysis.figures import round_off_kind
    assert round_off_kind([1e-16, -2e-16, 0.0], scale=3.0) == "zero"
    assert round_off_kind([0.4 + 1e-13, 0.4 - 1e-13, 0.4], scale=0.4) == "constant"
    assert round_off_kind([0.0, 0.01, 0.02], scale=0.02) is None
    assert round_off_kind([0.0, 0.0], scale=0.0) == "zero"
