"""cfddem run directories: a foreign folder is refused, a completed run is replaced only with --force
and survives a failed forced rerun, run.json records status and provenance (versions.cfddemFoam is
the sha256 of the solver's sources)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from cfddem import build_info

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.cfddem
SHORT = ["--set", "run.end_time_s=0.004", "--set", "run.output_interval_s=0.002", "--quiet"]


def cfddem(out, *extra):
    return subprocess.run([sys.executable, "-m", "cfddem", "run", str(REPO / "cases/A.yaml"), "--out", str(out),
                           *SHORT, *extra], cwd=REPO, capture_output=True, text=True, timeout=300)


def test_cfddem_run_directory_rules(tmp_path, solver_built):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    p = cfddem(foreign)
    assert p.returncode == 2 and p.stderr.startswith("cfddem: error:") and "not a cfddem run directory" in p.stderr
    assert sorted(q.name for q in foreign.iterdir()) == ["notes.txt"]

    out = tmp_path / "r"
    p = cfddem(out)
    assert p.returncode == 0, p.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "completed" and info["n_procs"] == 1
    for key in ("python", "case_file_sha256", "overrides", "started_utc", "ended_utc", "host", "git_revision"):
        assert info.get(key) is not None, key
    assert info["versions"]["cfddemFoam"].startswith("sha256:" + build_info.sources_sha256()[:12])
    before = {q.name: q.read_bytes() for q in out.iterdir() if q.is_file() and q.name != ".lock"}

    p = cfddem(out)
    assert p.returncode == 2 and "use --force" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    # a forced rerun that fails in the solver keeps the completed run
    p = cfddem(out, "--force", "--set", "cfddem.young_modulus_softening=1e-9")
    assert p.returncode == 1 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert {q.name: q.read_bytes() for q in out.iterdir() if q.is_file() and q.name != ".lock"} == before
    p = cfddem(out, "--force", "--set", "run.end_time_s=0.002")
    assert p.returncode == 0, p.stderr
    assert json.loads((out / "run.json").read_text())["case"]["run"]["end_time_s"] == 0.002
    assert not (out / ".next").exists()


def test_cfddem_sigterm_stops_the_solver_and_says_so(tmp_path, solver_built):
    import signal
    import time
    out = tmp_path / "r"
    proc = subprocess.Popen([sys.executable, "-m", "cfddem", "run", str(REPO / "cases/A.yaml"), "--out", str(out),
                             "--set", "run.end_time_s=2.0", "--quiet"], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    log = out / "case" / "log.cfddemFoam"
    t0 = time.time()
    while not (log.exists() and "t = " in log.read_text(errors="replace")):
        assert proc.poll() is None and time.time() - t0 < 120, proc.communicate()
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "SIGTERM" in lines[0] and "Traceback" not in err, err
    assert json.loads((out / "run.json").read_text())["status"] == "interrupted"
    assert not (out / "slug.csv").exists()
    import os
    left = []
    for pid in filter(str.isdigit, os.listdir("/proc")):      # the solver (cwd in DIR/case) stopped too
        try:
            if os.readlink(f"/proc/{pid}/cwd").startswith(str(out)):
                left.append(pid)
        except OSError:
            pass
    assert not left, left
