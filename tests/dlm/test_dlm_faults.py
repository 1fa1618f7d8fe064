"""Faults of a running dlm: damaged checkpoints (one line naming the file and what is wrong, nothing
overwritten), resume with changed run-control keys, truthful checkpoint messages, SIGINT/SIGTERM (the
step finishes, a checkpoint and run.json "interrupted" are written, one line says how to resume, exit
130/143, and the resumed run is bit-identical to an uninterrupted one), the child stops when the process
it watches dies, and blow-ups far outside the case's regime stop with a line naming the guard."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dlm.cli import main

ROOT = Path(__file__).resolve().parents[2]
CASE_A = str(ROOT / "cases" / "A.yaml")
# h = R/2 with the repulsion's range at the profile's 0.0375 cm: the coarsest grid the surface markers
# resolve (at h = R the default scheme lets A's spheres overlap by R/2 at t = 0.022 s)
QUICK = ["--quiet", "--set", "dlm.h_cm=0.05", "--set", "dlm.collision.range_h=0.75", "--set", "dlm.threads=1", "--set", "run.output_interval_s=0.002",
         "--set", "run.field_output_interval_s=0.004", "--set", "dlm.checkpoint_every_steps=4"]


def run(out, end, *extra):
    return main(["run", CASE_A, "--out", str(out), *QUICK, "--set", f"run.end_time_s={end}", *extra])


def one_line(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.fixture(scope="module")
def stopped_run(tmp_path_factory):
    """A run stopped at t = 0.004 s (its checkpoint at step 4), to be resumed to 0.008 s."""
    out = tmp_path_factory.mktemp("ckpt") / "r"
    assert run(out, 0.004) == 0
    info = json.loads((out / "run.json").read_text())
    info["status"] = "interrupted"
    (out / "run.json").write_text(json.dumps(info))
    return out


def _damage(kind, src: Path, dst: Path):
    data = src.read_bytes()
    if kind == "truncated":
        dst.write_bytes(data[: len(data) // 2])
    elif kind == "empty":
        dst.write_bytes(b"")
    elif kind == "bit-flips":
        b = bytearray(data)
        rng = np.random.default_rng(1)
        for i in rng.integers(len(b) // 4, len(b), 40):
            b[i] ^= 0x5A
        dst.write_bytes(bytes(b))
    elif kind == "random-bytes":
        dst.write_bytes(np.random.default_rng(2).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    elif kind == "directory":
        dst.unlink()
        dst.mkdir()
    elif kind == "not-a-checkpoint":
        np.savez(dst, x=np.arange(3))
    else:
        from dlm.io.checkpoint import load_checkpoint, save_checkpoint
        s = load_checkpoint(src)
        if kind == "nan":
            s["sim"]["u"] = s["sim"]["u"].copy()
            s["sim"]["u"][0, 1, 1, 1] = np.nan
        elif kind == "wrong-shape":
            s["sim"]["p"] = np.zeros((3, 3, 3))
        elif kind == "missing-key":
            del s["sim"]["X"]
        elif kind == "wrong-type":
            s["n_out"] = "many"
        elif kind == "other-case":
            s["digest"] = "0" * 16
        elif kind == "other-axes":               # written by a dlm computing in another axis order
            s["sim"]["axes"] = [0, 1, 2]
        elif kind == "before-solver-axes":       # written before dlm/frame.py: the case's axes
            del s["sim"]["axes"]
        elif kind == "bad-axes":
            s["sim"]["axes"] = ["x", "y", "z"]
        save_checkpoint(dst, s)


DAMAGE = ["truncated", "empty", "bit-flips", "random-bytes", "directory", "not-a-checkpoint", "nan",
          "wrong-shape", "missing-key", "wrong-type", "other-case", "other-axes", "before-solver-axes", "bad-axes"]


@pytest.mark.parametrize("kind", DAMAGE)
def test_damaged_checkpoint_gives_one_line(tmp_path, stopped_run, capsys, kind):
    import shutil
    out = tmp_path / "r"
    shutil.copytree(stopped_run, out)
    ckpt = out / "checkpoint.npz"
    _damage(kind, stopped_run / "checkpoint.npz", ckpt)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name not in (".lock",)}
    rc = run(out, 0.008, "--resume")
    err = one_line(capsys)
    assert rc == 2, err
    assert "checkpoint.npz" in err, err
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name not in (".lock",)}
    assert after == before                       # nothing overwritten, run.json included


def test_resume_with_changed_output_interval_is_refused(tmp_path, stopped_run, capsys):
    import shutil
    out = tmp_path / "r"
    shutil.copytree(stopped_run, out)
    for value in ("0.001", "0.003"):
        rc = run(out, 0.008, "--resume", "--set", f"run.output_interval_s={value}")
        err = one_line(capsys)
        assert rc == 2 and "run.output_interval_s" in err and "0.002" in err, err
    assert run(out, 0.003, "--resume") == 2                  # end time before the checkpoint's time
    assert "run.end_time_s" in one_line(capsys)


def test_blow_up_before_any_checkpoint_says_so(tmp_path, capsys):
    out = tmp_path / "boom"
    rc = run(out, 0.5, "--set", "dlm.cfl=40", "--set", "dlm.dt_max_s=0.05", "--set", "fluid.viscosity_P=0.0001",
             "--set", "forcing.mean_pressure_gradient_dyn_cm3=[0,0,5000]", "--set", "dlm.collision.model=none",
             "--set", "dlm.checkpoint_every_steps=100000")
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 3 and "no checkpoint was written" in err and "kept in" not in err, err
    assert json.loads((out / "run.json").read_text())["status"] == "failed"


def test_far_outside_the_regime_stops_and_names_the_guard(tmp_path, capsys):
    """Thesis case A with a gradient of 1e7 dyn/cm^3 (1e5 x the case's): caught within seconds."""
    out = tmp_path / "fast"
    t0 = time.perf_counter()
    rc = run(out, 0.5, "--set", "forcing.mean_pressure_gradient_dyn_cm3=[0,0,1e7]")
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 3, err
    assert any(w in err for w in ("particle Reynolds number", "cell Reynolds number", "moved", "time step collapsed")), err
    assert "at step" in err and "t =" in err
    assert time.perf_counter() - t0 < 120


def _spawn(out, end, *extra, env=None):
    cmd = [sys.executable, "-m", "dlm", "run", CASE_A, "--out", str(out), *QUICK, "--set", f"run.end_time_s={end}",
           *extra]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "1", **(env or {})})


def _wait_rows(out, n, proc, timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout:
        p = out / "slug.csv"
        if p.exists() and len(p.read_text().splitlines()) > n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("run did not progress")


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_checkpoints_and_resume_is_bit_identical(tmp_path, sig, code):
    end = 0.05
    full = tmp_path / "full"
    assert run(full, end) == 0
    part = tmp_path / "part"
    proc = _spawn(part, end)
    _wait_rows(part, 3, proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert "--resume" in lines[0] and signal.Signals(sig).name in lines[0]
    info = json.loads((part / "run.json").read_text())
    assert info["status"] == "interrupted" and info["steps"] > 0
    assert (part / "checkpoint.npz").exists()
    assert main(["run", CASE_A, "--out", str(part), *QUICK, "--set", f"run.end_time_s={end}", "--resume"]) == 0
    assert (full / "slug.csv").read_bytes() == (part / "slug.csv").read_bytes()
    pd.testing.assert_frame_equal(pd.read_parquet(full / "particles.parquet"),
                                  pd.read_parquet(part / "particles.parquet"), check_exact=True)
    assert json.loads((part / "run.json").read_text())["status"] == "completed"


@pytest.mark.slow
def test_child_stops_when_the_watched_parent_dies(tmp_path):
    parent = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    out = tmp_path / "orphan"
    proc = _spawn(out, 0.5, env={"SLUGFLOW_WATCH_PID": str(parent.pid)})
    _wait_rows(out, 2, proc)
    parent.kill()
    parent.wait()
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert "parent process" in err and json.loads((out / "run.json").read_text())["status"] == "interrupted"
