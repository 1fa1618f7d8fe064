"""Run directories (slugflow/rundir.py through dlm run): bad output paths give one line and write
nothing; one run per directory (lock); a foreign directory is refused; a completed run is replaced
only with --force and only once the new run has finished; stale files of our earlier runs go;
files respect the umask; temporary files of a killed write are cleaned up."""
from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path

import pytest

from dlm.cli import main
from slugflow import runio
from slugflow.rundir import RunDir, RunDirError

ROOT = Path(__file__).resolve().parents[2]
CASE_A = str(ROOT / "cases" / "A.yaml")
QUICK = ["--quiet", "--set", "dlm.h_cm=0.1", "--set", "run.end_time_s=0.004", "--set", "dlm.threads=1",
         "--set", "run.output_interval_s=0.002", "--set", "run.field_output_interval_s=0.002"]


def run(out, *extra):
    return main(["run", CASE_A, "--out", str(out), *QUICK, *extra])


def one_line(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("out, needle", [
    ("", "empty path"),
    ("/dev/null", "not a directory"),
    ("{file}/run", "is not a directory"),
    ("{file}", "not a directory"),
])
def test_bad_output_paths(tmp_path, capsys, out, needle):
    f = tmp_path / "file"
    f.write_text("x")
    assert run(out.format(file=f)) == 2
    assert needle in one_line(capsys)
    assert f.read_text() == "x" and sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_unwritable_place_and_disk_full(tmp_path, capsys, monkeypatch):
    real_mkdir = Path.mkdir

    def read_only(self, *a, **k):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(self))
    monkeypatch.setattr(Path, "mkdir", read_only)
    assert run(tmp_path / "ro") == 2
    assert "Read-only file system" in one_line(capsys)
    monkeypatch.setattr(Path, "mkdir", real_mkdir)

    real_write = runio.atomic_write_bytes

    def full(path, data):
        if Path(path).name == "slug.csv":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real_write(path, data)
    monkeypatch.setattr(runio, "atomic_write_bytes", full)
    assert run(tmp_path / "full") == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0], err
    assert json.loads((tmp_path / "full/run.json").read_text())["status"] == "failed"


def test_foreign_directory_is_refused_and_untouched(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.pdf").write_text("user data")
    assert run(out) == 2
    assert "not a dlm run directory" in one_line(capsys)
    assert sorted(p.name for p in out.iterdir()) == ["thesis.pdf"]


def test_lock_refuses_a_second_run(tmp_path, capsys):
    first = RunDir(tmp_path / "r", "dlm", ["slug.csv", "run.json"])
    first.open()
    try:
        assert run(tmp_path / "r") == 2
        assert "in use by another run" in one_line(capsys)
    finally:
        first.close()
    other = RunDir(tmp_path / "r", "cfddem", ["slug.csv", "run.json"])
    with pytest.raises(RunDirError, match="run directory of dlm"):
        other.open()


def test_completed_run_needs_force_and_survives_a_failed_rerun(tmp_path, capsys):
    out = tmp_path / "r"
    assert run(out) == 0
    capsys.readouterr()
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name != ".lock"}
    assert json.loads(before["run.json"])["status"] == "completed"
    assert run(out, "--set", "run.end_time_s=0.006") == 2
    assert "holds a completed dlm run; use --force" in one_line(capsys)
    # a forced rerun that blows up keeps the old, completed run
    rc = run(out, "--force", "--set", "dlm.cfl=40", "--set", "dlm.dt_max_s=0.05", "--set",
             "fluid.viscosity_P=0.0001", "--set", "forcing.mean_pressure_gradient_dyn_cm3=[0,0,5000]",
             "--set", "dlm.collision.model=none", "--set", "run.end_time_s=0.5")
    assert rc == 3
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name != ".lock"}
    assert after == before
    # a forced rerun that finishes replaces it, and leaves no stale VTK files of the longer run
    assert run(out, "--force", "--set", "run.end_time_s=0.002") == 0
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "completed" and info["case"]["run"]["end_time_s"] == 0.002
    assert sorted(p.name for p in (out / "vtk").iterdir() if not p.name.startswith(".")) == \
        ["fluid_00000.vtr", "fluid_00001.vtr", "particles_00000.vtp", "particles_00001.vtp"]
    assert not (out / ".next").exists()
    for key in ("python", "case_file", "case_file_sha256", "overrides", "started_utc", "ended_utc",
                "host", "threads", "git_revision"):
        assert info.get(key) is not None, key
    assert info["case_file_sha256"] == runio.file_sha256(CASE_A)
    assert "run.end_time_s=0.002" in info["overrides"]


def test_stale_files_of_an_unfinished_run_are_removed(tmp_path):
    out = tmp_path / "r"
    assert run(out, "--set", "run.end_time_s=0.006") == 0
    info = json.loads((out / "run.json").read_text())
    info["status"] = "failed"
    (out / "run.json").write_text(json.dumps(info))
    (out / ".checkpoint.npz.abc123").write_bytes(b"half a write")
    assert run(out) == 0
    assert len(list((out / "vtk").glob("fluid_*.vtr"))) == 3        # t = 0, 0.002, 0.004 only
    assert not (out / ".checkpoint.npz.abc123").exists()


def test_files_respect_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        runio.atomic_write_text(tmp_path / "a.txt", "x")
        assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o640
        os.umask(0o002)
        runio.atomic_write_text(tmp_path / "b.txt", "x")
        assert stat.S_IMODE((tmp_path / "b.txt").stat().st_mode) == 0o664
    finally:
        os.umask(old)


def test_threads_and_resume_without_checkpoint(tmp_path, capsys):
    assert run(tmp_path / "t", "--threads", "-3") == 2
    assert "--threads = -3" in one_line(capsys)
    assert not (tmp_path / "t").exists()
    assert run(tmp_path / "n", "--resume") == 2
    assert "no checkpoint.npz" in one_line(capsys)


def test_user_files_in_our_folders_are_kept(tmp_path, capsys):
    out = tmp_path / "r"
    assert run(out, "--set", "run.end_time_s=0.006") == 0
    (out / "vtk" / "my_notes.txt").write_text("mine")
    info = json.loads((out / "run.json").read_text())
    info["status"] = "failed"
    (out / "run.json").write_text(json.dumps(info))
    capsys.readouterr()
    assert run(out) == 0
    assert "kept them in" in capsys.readouterr().err
    assert (out / "vtk.kept-1" / "my_notes.txt").read_text() == "mine"
    assert sorted(p.name for p in (out / "vtk.kept-1").iterdir()) == ["my_notes.txt"]
    assert len(list((out / "vtk").glob("fluid_*.vtr"))) == 3
    info["status"] = "failed"
    (out / "run.json").write_text(json.dumps(info))
    assert run(out) == 0                       # the kept folder does not make the directory foreign
