"""Run directories: one run per directory, never mixed, never destroyed by accident.

``RunDir(out, simulator, files, dirs).open(resume=..., force=...)`` before a run:

* checks the path (``--out ''``, a file, a path under a file, an unwritable place: one line);
* takes an exclusive lock (``DIR/.lock``, ``flock``): a second run into the same directory is refused;
* refuses a non-empty directory that is not a run directory of ours (ours: it holds our marker
  ``.slugflow-run``, or nothing but the names a run of ours writes);
* refuses a directory holding another simulator's run;
* refuses to replace a completed run unless ``force``; with ``force`` the new run works in
  ``DIR/.next/`` and ``promote()`` replaces the old files only once the new run has finished;
* removes the stale files of our own earlier run (older, longer runs' VTK files, temporary files of a
  killed atomic write), except on resume.

``write_status`` writes run.json (status ``running`` first, ``completed``/``failed``/``interrupted``
last).  All problems raise ``RunDirError`` with a one-line message.
"""
from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
from pathlib import Path

from slugflow import runio

MARKER = ".slugflow-run"
MANIFEST = ".slugflow-manifest"       # inside a folder of ours: the files our run wrote there
LOCK = ".lock"
NEXT = ".next"
# written by the analysis into a run directory: known, kept, never removed here
ANALYSIS = ("metrics.json", "figures")


class RunDirError(RuntimeError):
    """A run directory problem; the message is one line."""


def os_reason(exc: OSError) -> str:
    return exc.strerror or errno.errorcode.get(exc.errno or 0, "") or str(exc)


def check_path(out, allow_spaces=True) -> Path:
    text = os.fspath(out)
    if not text.strip():
        raise RunDirError("--out: empty path (name a run directory)")
    if not allow_spaces and any(ch.isspace() for ch in text):
        raise RunDirError(f"--out: {text!r} contains white space, which OpenFOAM cannot handle "
                          "(choose a path without spaces)")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise RunDirError(f"--out: {text} exists and is not a directory")
    for parent in path.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise RunDirError(f"--out: {text}: {parent} is not a directory")
            break
    return path


class RunDir:
    def __init__(self, out, simulator, files, dirs=(), allow_spaces=True, resumable=True):
        self.resumable = resumable
        self.out = check_path(out, allow_spaces)
        self.simulator = simulator
        self.files = tuple(files)             # what a run of ours writes at the top level
        self.dirs = tuple(dirs)               # folders of ours (removed whole when stale)
        self.work = self.out                  # where the run writes (DIR or DIR/.next)
        self._lock_fh = None
        self.replacing = False

    # ------------------------------------------------------------------------------------------
    def open(self, resume=False, force=False) -> Path:
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            self._check_owner()          # before the lock file is made: a foreign folder stays as it is
            self._lock()
            self._check_owner()
            previous = self._previous_status()
            if resume:
                self._clean_temporaries(self.out)
            elif previous == "completed" and not force:
                raise RunDirError(f"{self.out} holds a completed {self.simulator} run; use --force to "
                                  "replace it (the old run is kept until the new one has finished)"
                                  + (" or --resume to continue it" if self.resumable else ""))
            else:
                self._remove(self.out / NEXT)
                if previous == "completed":
                    self.replacing = True
                    self.work = self.out / NEXT
                    self.work.mkdir()
                else:
                    self.remove_stale()
            self._write_marker()
        except OSError as exc:
            self.close()
            raise RunDirError(f"cannot use {exc.filename or self.out} as run directory: {os_reason(exc)}")
        except RunDirError:
            self.close()
            raise
        return self.work

    def _lock(self):
        fh = open(self.out / LOCK, "a+")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            who = fh.read().strip()[:100]
            fh.close()
            raise RunDirError(f"{self.out} is in use by another run ({who or 'a running process'}); "
                              "wait for it or choose another --out")
        fh.seek(0)
        fh.truncate()
        fh.write(f"{self.simulator} pid {os.getpid()} on {os.uname().nodename}\n")
        fh.flush()
        self._lock_fh = fh

    def close(self):
        if self._lock_fh is not None:
            self._lock_fh.close()
            self._lock_fh = None

    def _ours(self):
        return set(self.files) | set(self.dirs) | {MARKER, LOCK, NEXT, *ANALYSIS} \
            | {p.name for p in self.out.glob("*.kept-*") if p.name.split(".kept-")[0] in self.dirs}

    def _check_owner(self):
        marker = self.out / MARKER
        if marker.exists():
            try:
                owner = json.loads(marker.read_text()).get("simulator")
            except (ValueError, UnicodeDecodeError, AttributeError):
                owner = None
            if owner != self.simulator:
                raise RunDirError(f"{self.out} is a run directory of {owner or 'an unknown program'}, "
                                  f"not of {self.simulator}; choose another --out")
            return
        foreign = sorted(p.name for p in self.out.iterdir()
                         if p.name not in self._ours() and not self._is_temporary(p.name))
        if foreign:
            more = f" and {len(foreign) - 3} more" if len(foreign) > 3 else ""
            raise RunDirError(f"{self.out} is not empty and not a {self.simulator} run directory (holds "
                              f"{', '.join(foreign[:3])}{more}); choose an empty or new --out")
        info = self.read_run_json()
        if info is not None and info.get("simulator") not in (None, self.simulator):
            raise RunDirError(f"{self.out} holds a {info.get('simulator')} run, not a {self.simulator} "
                              "run; choose another --out")

    def read_run_json(self):
        try:
            info = json.loads((self.out / "run.json").read_text())
        except (OSError, ValueError, UnicodeDecodeError):
            return None
        return info if isinstance(info, dict) else None

    def _previous_status(self):
        info = self.read_run_json()
        return None if info is None else info.get("status", "completed")

    def _write_marker(self):
        runio.atomic_write_text(self.out / MARKER, json.dumps({"simulator": self.simulator}) + "\n")

    def _is_temporary(self, name):
        # runio.atomic_write_bytes writes ".<name>.<random>" beside <name>
        return name.startswith(".") and any(name.startswith(f".{f}.") for f in self.files + ("vtk",)) \
            or name.startswith((".fluid_", ".particles_", f"{MARKER}."))

    def _clean_temporaries(self, folder):
        for p in list(folder.iterdir()) if folder.is_dir() else []:
            if p.is_file() and self._is_temporary(p.name):
                p.unlink()
        for d in self.dirs:
            sub = folder / d
            if sub.is_dir():
                for p in sub.iterdir():
                    if p.is_file() and p.name.startswith("."):
                        p.unlink()

    def remove_stale(self, folder=None):
        folder = folder or self.out
        for name in self.files:
            (folder / name).unlink(missing_ok=True)
        for name in self.dirs:
            self._remove_ours(folder / name)
        self._clean_temporaries(folder)

    def write_manifest(self, name):
        """Record the files of our folder ``name`` (in the working directory), so that a later run
        removes only those and keeps anything a user added."""
        folder = self.work / name
        if folder.is_dir():
            files = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())
            runio.atomic_write_text(folder / MANIFEST, "\n".join(files) + "\n")

    def _remove_ours(self, folder):
        """A folder of ours: with a manifest, remove the listed files (and folders left empty); a
        folder still holding other files is kept, renamed <name>.kept-N, and named on stderr."""
        manifest = folder / MANIFEST
        if not folder.is_dir() or folder.is_symlink() or not manifest.is_file():
            self._remove(folder)
            return
        for rel in manifest.read_text(errors="replace").splitlines():
            p = folder / rel
            if rel and ".." not in Path(rel).parts and (p.is_file() or p.is_symlink()):
                p.unlink()
        manifest.unlink()
        for d in sorted((p for p in folder.rglob("*") if p.is_dir()), key=lambda p: -len(p.parts)):
            if not any(d.iterdir()):
                d.rmdir()
        if any(folder.iterdir()):
            n = 1
            while folder.with_name(f"{folder.name}.kept-{n}").exists():
                n += 1
            kept = folder.with_name(f"{folder.name}.kept-{n}")
            folder.rename(kept)
            import sys
            sys.stderr.write(f"{self.simulator}: note: {folder} held files the earlier run did not write; "
                             f"kept them in {kept}\n")
        else:
            folder.rmdir()

    @staticmethod
    def _remove(path):
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        elif path.exists() or path.is_symlink():
            path.unlink()

    def promote(self):
        """After a successful run in DIR/.next: replace the old run's files by the new ones."""
        if not self.replacing:
            return
        self.remove_stale(self.out)
        for p in sorted(self.work.iterdir(), key=lambda p: p.name == "run.json"):   # run.json last
            if p.name in (MARKER, LOCK):
                continue
            os.replace(p, self.out / p.name)
        self._remove(self.work)
        self.work = self.out
        self.replacing = False

    def write_status(self, info: dict):
        runio.write_run_json(self.work / "run.json", info)
