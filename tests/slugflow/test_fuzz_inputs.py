"""Fuzz the case-file boundary: hundreds of mutated and malformed case files (file-level damage and
key-level mistakes), each of which must give one line on stderr, a non-zero exit, no traceback and
nothing written.  Most go through ``dlm.cli.main`` / ``cfddem.cli.main`` in-process (fast); a sample
goes through the real command lines as subprocesses."""
from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CASE_A = ROOT / "cases" / "A.yaml"
TEXT = CASE_A.read_text()
RAW = yaml.safe_load(TEXT)


def _leaves(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, prefix + k + ".")
        else:
            yield prefix + k


LEAVES = sorted(set(_leaves(RAW)) - {"description", "notes", "events"})
BAD_VALUES = ["banana", "-1", "0", "1e300", "-1e300", "1" * 400, "[]", "{}", "null", ".nan", ".inf",
              "[1, 2]", "[[[[1]]]]", "{a: 1}", "true", "'" + "x" * 5000 + "'",
              "!!python/object/apply:os.system ['echo pwned']", "!!binary aGVsbG8=", "2020-01-01",
              "[banana, 1, 2]", "[1e300, 0, 0]", "0x7fffffffffffffffffffffffffffffffff"]


def _set(raw, key, value):
    node = raw
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value


def _dump(raw):
    return yaml.safe_dump(raw, sort_keys=False)


def _value_mutations(rng):
    """Every leaf key gets wrong values; only combinations that must be refused are kept."""
    from slugflow.case import CaseError, validate
    out = []
    for key in LEAVES:
        for text in rng.sample(BAD_VALUES, 6):
            # write the value textually, so tags and huge numbers reach the YAML reader as written
            raw = yaml.safe_load(TEXT)
            _set(raw, key, "__MUT__")
            body = _dump(raw).replace("__MUT__", text.replace("\\", "\\\\"), 1)
            try:
                from slugflow import caseyaml
                validate(caseyaml.load(body))
            except (CaseError, ValueError):
                out.append((f"{key}={text[:20]}", body.encode()))
    return out


def _file_damage(rng):
    b = TEXT.encode()
    cut = TEXT.index("\nrun:")               # truncated before the required run.end_time_s
    cases = []
    for n in range(12):
        at = rng.randrange(0, cut)
        cases.append((f"truncated@{at}", b[:at]))
    for n in range(12):
        at = rng.randrange(0, len(b))
        cases.append((f"latin1@{at}", b[:at] + bytes([rng.choice([0xe9, 0xff, 0xc3, 0x80])]) + b"\n" + b[at:]))
    for n in range(10):
        cases.append((f"binary{n}", bytes(rng.randrange(256) for _ in range(rng.randrange(8, 4000))) + b"\x00"))
    cases.append(("nul-inside", b.replace(b"name:", b"na\x00me:", 1)))
    cases.append(("utf16", TEXT.encode("utf-16")))
    cases.append(("empty", b""))
    cases.append(("only-comment", b"# nothing here\n"))
    cases.append(("huge-file", b"notes: [" + b"1, " * 600_000 + b"1]\n" + b))
    for depth in (41, 100, 1000, 3000, 20000):
        cases.append((f"deep-list{depth}", b + f"\nnotes: {'[' * depth}{']' * depth}\n".encode()))
        cases.append((f"deep-map{depth}", b.replace(b"description:", b"description_x:", 1)
                      + ("\ndescription: " + "{a: " * depth + "1" + "}" * depth + "\n").encode()))
    for width, depth in ((10, 9), (10, 30), (50, 5), (3, 40), (100, 4)):
        lines = [f"x0: &a0 [{', '.join(['x'] * width)}]"]
        lines += [f"x{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]" for i in range(1, depth)]
        bomb = "\n".join(lines) + f"\n"
        cases.append((f"alias-bomb-name{width}x{depth}", (bomb + TEXT.replace("name: A", f"name: *a{depth - 1}", 1)).encode()))
        cases.append((f"alias-bomb-notes{width}x{depth}", (bomb + TEXT + f"\nnotes: *a{depth - 1}\n").encode()))
    for digits in (31, 400, 5000, 100000):
        cases.append((f"bigint{digits}", TEXT.replace("viscosity_P: 1", "viscosity_P: " + "9" * digits).encode()))
    for top in ("- a\n- b\n", "42\n", "'just a string'\n", "[1, 2, 3]\n", "null\n", "~\n", "!!set {a, b}\n"):
        cases.append((f"top:{top.strip()}", top.encode()))
    cases.append(("dup-top", (TEXT + "\nname: B\n").encode()))
    cases.append(("dup-nested", TEXT.replace("fluid:\n", "fluid:\n  viscosity_P: 3\n", 1).encode()))
    cases.append(("tabs", TEXT.replace("  ", "\t").encode()))
    cases.append(("unclosed", (TEXT + "\nnotes: [1, 2\n").encode()))
    cases.append(("python-tag", (TEXT + "\nnotes: !!python/object/apply:os.system ['true']\n").encode()))
    cases.append(("contact-0", (TEXT + "\ncontact: 0\n").encode()))
    cases.append(("contact-list", (TEXT + "\ncontact: [1, 2]\n").encode()))
    cases.append(("multi-doc", (TEXT + "\n---\nname: B\n").encode()))
    cases.append(("key-list", (TEXT + "\n[a, b]: 1\n").encode()))
    cases.append(("merge-weird", (TEXT + "\nrun2: &r {a: 1}\n").encode()))
    cases.append(("crlf-bad", TEXT.replace("\n", "\r").replace("name: A", "name: [A", 1).encode()))
    return cases


def _semantic(rng):
    """Valid YAML, valid types, impossible cases (from the reproduced reports)."""
    sets = [
        "particles.radius_cm=0.5", "particles.radius_cm=0.41", "run.output_interval_s=5",
        "run.snapshot_times_s=[banana]", "run.snapshot_times_s=[-1]", "contact.restitution=5",
        "contact.poisson_ratio=0.7", "dlm.footprint_offset_h=-10", "dlm.h_cm=0.0001",
        "fluid.viscosity_P=1e300", "domain.size_cm=[1e300,1,1]", "particles.arrangement.counts=[1000,1000,1000]",
        "particles.arrangement.counts=[a,b,c]", "particles.arrangement.spacing_cm=[0.1,0.1,0.1]",
        "dlm.threads=-3", "dlm.threads=100000", "dlm.dt_min_s=1", "events=[{time_s: 99, set: {fluid.viscosity_P: 2}}]",
        "events=[{time_s: banana}]", "events=banana", "events=[{time_s: 0.1, set: {dlm.h_cm: 1}}]",
        "name=[a]", "domain.boundaries=[wall,wall]", "particles.arrangement.positions_cm=[[1,2]]",
        "particles.arrangement.type=grid", "run.end_time_s=-0.1", "dlm.collision.substeps=0",
        "dlm.collision.substeps=1.5", "dlm.checkpoint_every_steps=" + "9" * 40, "notes=" + "[" * 50 + "]" * 50,
    ]
    return [(f"--set {s[:40]}", TEXT.encode(), [s]) for s in sets]


def all_mutations():
    rng = random.Random(20031)
    cases = [(name, data, []) for name, data in _value_mutations(rng) + _file_damage(rng)]
    return cases + _semantic(rng)


MUTATIONS = all_mutations()


def test_enough_mutations():
    assert len(MUTATIONS) >= 200, len(MUTATIONS)


def _assert_one_line(rc, err, out_dir):
    assert rc not in (0, None), err
    assert "Traceback" not in err, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err[:2000]
    assert len(lines[0]) < 600, lines[0][:2000]
    assert not out_dir.exists(), list(out_dir.iterdir())


@pytest.mark.parametrize("n", range(len(MUTATIONS)), ids=[m[0][:50] for m in MUTATIONS])
def test_dlm_refuses_in_process(tmp_path, capsys, monkeypatch, n):
    from dlm.cli import main
    import dlm.runner

    def accepted(*a, **k):
        raise AssertionError("the case was accepted and a run started")
    monkeypatch.setattr(dlm.runner, "Runner", accepted)
    name, data, sets = MUTATIONS[n]
    case = tmp_path / "case.yaml"
    case.write_bytes(data)
    out = tmp_path / "run"
    argv = ["run", str(case), "--out", str(out), "--quiet"] + [a for s in sets for a in ("--set", s)]
    rc = main(argv)
    _assert_one_line(rc, capsys.readouterr().err, out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


@pytest.mark.parametrize("n", range(0, len(MUTATIONS), 7))
def test_cfddem_check_refuses_in_process(tmp_path, capsys, n):
    from cfddem.cli import main
    name, data, sets = MUTATIONS[n]
    if any(s.startswith(("dlm.", "particles.arrangement.counts=[1000")) for s in sets):
        pytest.skip("a dlm-only key")
    case = tmp_path / "case.yaml"
    case.write_bytes(data)
    out = tmp_path / "run"
    rc = main(["check", str(case)] + [a for s in sets for a in ("--set", s)])
    _assert_one_line(rc, capsys.readouterr().err, out)


SAMPLE = list(range(0, len(MUTATIONS), max(1, len(MUTATIONS) // 21)))[:21]


@pytest.mark.slow
@pytest.mark.parametrize("k", range(len(SAMPLE)))
def test_command_lines_refuse(tmp_path, k):
    """The real programs: dlm check, dlm run, python -m cfddem check (a rotating sample)."""
    name, data, sets = MUTATIONS[SAMPLE[k]]
    case = tmp_path / "case.yaml"
    case.write_bytes(data)
    out = tmp_path / "run"
    extra = [a for s in sets for a in ("--set", s)]
    cmd = [[sys.executable, "-m", "dlm", "check", str(case)],
           [sys.executable, "-m", "dlm", "run", str(case), "--out", str(out)],
           [sys.executable, "-m", "cfddem", "check", str(case)]][k % 3]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.run(cmd + extra, cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env)
    _assert_one_line(proc.returncode, proc.stderr, out)
    assert proc.returncode == 2, proc.stderr
