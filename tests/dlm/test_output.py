"""dlm.io (vtk, checkpoint, progress): ParaView files decode back to what was written, .pvd ordering and resume truncation,
bitwise checkpoint round trip and atomicity, progress line fields and throttling.

The VTK files are read back by a small reader written here from the VTK XML format description
(inline base64, UInt64 headers, optional zlib blocks), independent of the writer's code.
"""
import base64
import io
import math
import os
import struct
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

from dlm.fluid.grid import Grid
from dlm.io.checkpoint import load_checkpoint, save_checkpoint
from dlm.io.progress import ProgressReporter
from dlm.io.vtk import PvdCollection, write_fluid_vtr, write_particles_vtp

VTK_DTYPES = {"Float32": "<f4", "Float64": "<f8", "Int32": "<i4", "Int64": "<i8", "UInt8": "u1"}


# ----------------------------------------------------------------------------------------------
# A minimal reader of VTK XML inline-binary data arrays
# ----------------------------------------------------------------------------------------------
def _b64_len(nbytes):
    return 4 * ((nbytes + 2) // 3)


def decode_data_array(el, root):
    assert el.get("format") == "binary"
    assert root.get("byte_order") == "LittleEndian" and root.get("header_type") == "UInt64"
    text = "".join(el.text.split())
    if root.get("compressor") is None:
        raw = base64.b64decode(text)
        nbytes = int(np.frombuffer(raw[:8], "<u8")[0])
        data = raw[8:8 + nbytes]
        assert len(data) == nbytes
    else:
        assert root.get("compressor") == "vtkZLibDataCompressor"
        first = base64.b64decode(text[:_b64_len(24)])
        nblocks, bsize, last = np.frombuffer(first[:24], "<u8")
        hlen = _b64_len(8 * (3 + int(nblocks)))
        header = np.frombuffer(base64.b64decode(text[:hlen]), "<u8")
        sizes = header[3:3 + int(nblocks)]
        blob = base64.b64decode(text[hlen:])
        assert len(blob) == int(sizes.sum())
        chunks, pos = [], 0
        for i, s in enumerate(sizes):
            chunk = zlib.decompress(blob[pos:pos + int(s)])
            expect = int(last) if (i == nblocks - 1 and last) else int(bsize)
            assert len(chunk) == expect
            chunks.append(chunk)
            pos += int(s)
        data = b"".join(chunks)
    arr = np.frombuffer(data, VTK_DTYPES[el.get("type")])
    ncomp = int(el.get("NumberOfComponents", 1))
    return arr.reshape(-1, ncomp) if ncomp > 1 else arr


def read_vtk(path):
    root = ET.parse(path).getroot()          # also proves the file is well-formed XML
    arrays = {}
    for parent in root.iter():
        for el in parent.findall("DataArray"):
            key = f"{parent.tag}/{el.get('Name')}"
            arrays[key] = (decode_data_array(el, root) if el.get("format") == "binary"
                           else np.array(el.text.split(), float))
    return root, arrays


def cells_to_grid(flat, n):
    """x-fastest flat cell data -> (nx, ny, nz[, c])."""
    nx, ny, nz = n
    if flat.ndim == 1:
        return flat.reshape(nz, ny, nx).transpose(2, 1, 0)
    return flat.reshape(nz, ny, nx, -1).transpose(2, 1, 0, 3)


# ----------------------------------------------------------------------------------------------
# Fluid .vtr
# ----------------------------------------------------------------------------------------------
COEF = np.array([[0.7, 1.3, -0.4, 2.1],     # component a: c0 + c1 x + c2 y + c3 z
                 [-1.1, 0.5, 0.9, -0.6],
                 [0.3, -0.8, 1.7, 0.25]])


def linear(a, x, y, z):
    return COEF[a, 0] + COEF[a, 1] * x + COEF[a, 2] * y + COEF[a, 3] * z


def expected_centre_velocity(grid):
    """Mean of the two faces of each cell, from the analytic field at the face positions:
    a wall face (0 or L) carries 0; along a periodic axis the face at L is the face at 0."""
    h, n = grid.h, grid.n
    out = np.empty(tuple(n) + (3,))
    for a in range(3):
        c = [(np.arange(n[b]) + 0.5) * h for b in range(3)]
        i = np.arange(n[a])
        lo_pos, hi_pos = i * h, (i + 1) * h
        lo_zero = np.zeros(n[a], bool)
        hi_zero = np.zeros(n[a], bool)
        if grid.walls[a]:
            lo_zero[0] = hi_zero[-1] = True
        else:
            hi_pos = np.where(i + 1 == n[a], 0.0, hi_pos)
        vals = []
        for pos, zero in ((lo_pos, lo_zero), (hi_pos, hi_zero)):
            cc = list(c)
            cc[a] = pos
            X, Y, Z = np.meshgrid(*cc, indexing="ij")
            f = linear(a, X, Y, Z)
            shape = [1, 1, 1]
            shape[a] = n[a]
            vals.append(np.where(zero.reshape(shape), 0.0, f))
        out[..., a] = 0.5 * (vals[0] + vals[1])
    return out


def face_field(grid):
    u = grid.zeros_velocity()
    for a in range(3):
        X, Y, Z = np.meshgrid(*grid.component_coords(a), indexing="ij")
        u[a] = linear(a, X, Y, Z)           # deliberately non-zero on the wall face 0 too
    return u


WALL_SETS = [(True, False, False), (True, True, True), (False, False, False), (False, True, False)]


@pytest.mark.parametrize("walls", WALL_SETS)
@pytest.mark.parametrize("compress", [True, False])
def test_vtr_round_trip_float64(tmp_path, walls, compress):
    grid = Grid((4, 5, 7), 0.1, walls)
    u = face_field(grid)
    rng = np.random.default_rng(1)
    p = rng.standard_normal(grid.n)
    ind = rng.uniform(size=grid.n)
    path = tmp_path / "f.vtr"
    write_fluid_vtr(path, grid, u, p, ind, 0.125, dtype=np.float64, compress=compress)
    root, arr = read_vtk(path)

    assert root.get("type") == "RectilinearGrid"
    assert root.find("RectilinearGrid").get("WholeExtent") == "0 4 0 5 0 7"
    assert arr["FieldData/TimeValue"][0] == 0.125
    np.testing.assert_allclose(cells_to_grid(arr["CellData/velocity"], grid.n),
                               expected_centre_velocity(grid), rtol=1e-14, atol=1e-15)
    assert np.array_equal(cells_to_grid(arr["CellData/pressure"], grid.n), p)
    assert np.array_equal(cells_to_grid(arr["CellData/indicator"], grid.n), ind)
    for a, name in enumerate("xyz"):
        x = arr[f"Coordinates/{name}"]
        assert len(x) == grid.n[a] + 1 and x[0] == 0.0
        np.testing.assert_allclose(x, np.linspace(0.0, grid.size[a], grid.n[a] + 1), rtol=0, atol=1e-15)


def test_vtr_default_float32_and_extra(tmp_path):
    grid = Grid((6, 4, 5), 0.05, (True, False, False))
    u = face_field(grid)
    p = np.arange(grid.ncells, dtype=float).reshape(grid.n)
    div = -p
    path = tmp_path / "f.vtr"
    write_fluid_vtr(path, grid, u, p, np.ones(grid.n), 2.0, extra_cell_data={"divergence": div})
    root, arr = read_vtk(path)
    assert arr["CellData/velocity"].dtype == np.float32
    np.testing.assert_allclose(cells_to_grid(arr["CellData/velocity"], grid.n),
                               expected_centre_velocity(grid), rtol=1e-6, atol=1e-6)
    assert np.array_equal(cells_to_grid(arr["CellData/pressure"], grid.n), p)   # small ints: exact
    assert np.array_equal(cells_to_grid(arr["CellData/divergence"], grid.n), div)


def test_vtr_rejects_wrong_shape(tmp_path):
    grid = Grid((4, 4, 4), 0.1, (True, False, False))
    with pytest.raises(ValueError, match="pressure"):
        write_fluid_vtr(tmp_path / "f.vtr", grid, grid.zeros_velocity(), np.zeros((4, 4, 5)),
                        grid.zeros(), 0.0)
    assert not (tmp_path / "f.vtr").exists()


# ----------------------------------------------------------------------------------------------
# Particles .vtp
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("compress", [True, False])
def test_vtp_round_trip_and_wrapping(tmp_path, compress):
    grid = Grid((10, 20, 30), 0.1, (True, False, False))      # L = (1, 2, 3); y, z periodic
    X = np.array([[0.5, -0.5, 7.0],
                  [0.25, 2.5, -3.5],
                  [0.75, 1.0, 0.5]])
    wrapped = np.array([[0.5, 1.5, 1.0],                      # by hand: y mod 2, z mod 3
                        [0.25, 0.5, 2.5],
                        [0.75, 1.0, 0.5]])
    R = np.array([0.1, 0.12, 0.09])
    U = np.arange(9.0).reshape(3, 3) - 4
    W = np.arange(9.0).reshape(3, 3) * 0.5
    ids = np.array([7, 3, 11], dtype=np.int32)
    path = tmp_path / "p.vtp"
    write_particles_vtp(path, X, R, U, W, ids, 0.5, grid, point_data={"density": [1.1, 1.2, 1.3]},
                        compress=compress)
    root, arr = read_vtk(path)
    piece = root.find("PolyData/Piece")
    assert piece.get("NumberOfPoints") == "3" and piece.get("NumberOfVerts") == "3"
    np.testing.assert_allclose(arr["Points/Points"], wrapped, rtol=0, atol=1e-15)
    assert np.array_equal(arr["PointData/unwrapped"], X)
    assert np.array_equal(arr["PointData/radius"], R)
    assert np.array_equal(arr["PointData/velocity"], U)
    assert np.array_equal(arr["PointData/angular_velocity"], W)
    assert arr["PointData/id"].dtype == np.int64 and list(arr["PointData/id"]) == [7, 3, 11]
    assert np.array_equal(arr["PointData/density"], [1.1, 1.2, 1.3])
    assert list(arr["Verts/connectivity"]) == [0, 1, 2] and list(arr["Verts/offsets"]) == [1, 2, 3]
    assert arr["FieldData/TimeValue"][0] == 0.5


def test_vtp_no_particles(tmp_path):
    grid = Grid((4, 4, 4), 0.1, (False, False, False))
    path = tmp_path / "p.vtp"
    write_particles_vtp(path, np.zeros((0, 3)), [], np.zeros((0, 3)), np.zeros((0, 3)), [], 0.0, grid)
    root, arr = read_vtk(path)
    assert root.find("PolyData/Piece").get("NumberOfPoints") == "0"
    assert arr["Points/Points"].size == 0


# ----------------------------------------------------------------------------------------------
# .pvd series
# ----------------------------------------------------------------------------------------------
def pvd_entries(path):
    return [(float(d.get("timestep")), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]


def test_pvd_order_and_resume(tmp_path):
    path = tmp_path / "fluid.pvd"
    pvd = PvdCollection(path)
    assert pvd_entries(path) == []
    t3 = 0.1 + 0.2                                   # not a short decimal: must round-trip exactly
    pvd.add(0.2, "fluid/f2.vtr")
    pvd.add(0.1, "fluid/f1.vtr")
    pvd.add(t3, "fluid/f3.vtr")
    pvd.add(0.4, "fluid/f4.vtr")
    assert pvd_entries(path) == [(0.1, "fluid/f1.vtr"), (0.2, "fluid/f2.vtr"), (t3, "fluid/f3.vtr"),
                                 (0.4, "fluid/f4.vtr")]
    pvd.add(0.2, "fluid/f2b.vtr")                    # same time again replaces
    assert [f for _, f in pvd_entries(path)] == ["fluid/f1.vtr", "fluid/f2b.vtr", "fluid/f3.vtr",
                                                  "fluid/f4.vtr"]

    resumed = PvdCollection(path, resume_time=t3)    # keeps t <= t3, on disk at once
    assert [f for _, f in pvd_entries(path)] == ["fluid/f1.vtr", "fluid/f2b.vtr", "fluid/f3.vtr"]
    resumed.add(0.35, "fluid/f35.vtr")
    assert pvd_entries(path)[-1] == (0.35, "fluid/f35.vtr") and len(pvd_entries(path)) == 4

    PvdCollection(path, resume_time=0.15)
    assert pvd_entries(path) == [(0.1, "fluid/f1.vtr")]
    PvdCollection(path)                              # a fresh run starts empty
    assert pvd_entries(path) == []
    PvdCollection(tmp_path / "none.pvd", resume_time=1.0)   # resume without a file: empty series
    assert pvd_entries(tmp_path / "none.pvd") == []


# ----------------------------------------------------------------------------------------------
# Checkpoints
# ----------------------------------------------------------------------------------------------
def make_state(seed):
    rng = np.random.default_rng(seed)
    return {
        "u": rng.standard_normal((3, 4, 5, 6)),
        "p": np.asfortranarray(rng.standard_normal((4, 5, 6)).astype(np.float32)),
        "ids": np.arange(5, dtype=np.int32),
        "fixed": np.array([True, False, True]),
        "empty": np.zeros((0, 3)),
        "zero_d": np.array(2.5),
        "step": 1234 + seed,
        "t": 0.1 + 0.2,
        "dt": np.float64(1.0) / 3.0,
        "neg_zero": -0.0,
        "specials": [math.inf, -math.inf, math.nan],
        "big": 2 ** 70,
        "name": "case A",
        "nothing": None,
        "flag": True,
        "events": {"done": [0, 2], "next": {"time_s": 0.25, "gravity": (0.0, 0.0, -981.0)}},
        "frames": [{"x": rng.standard_normal(4), "t": np.float32(0.5)}, {"x": np.ones(2, np.int64)}],
    }


def assert_bitwise_equal(a, b, where="state"):
    assert type(a) is type(b), f"{where}: {type(a)} vs {type(b)}"
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, where
        assert a.tobytes() == b.tobytes(), where
    elif isinstance(a, np.generic):
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), where
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            assert_bitwise_equal(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_bitwise_equal(x, y, f"{where}[{i}]")
    elif isinstance(a, float):
        assert struct.pack("<d", a) == struct.pack("<d", b), where
    else:
        assert a == b, where


def test_checkpoint_round_trip_bitwise(tmp_path):
    state = make_state(0)
    path = tmp_path / "ckpt.npz"
    save_checkpoint(path, state)
    back = load_checkpoint(path)
    assert_bitwise_equal(state, back)
    assert back["p"].flags.f_contiguous            # memory order kept too


def test_checkpoint_failed_write_keeps_previous(tmp_path, monkeypatch):
    path = tmp_path / "ckpt.npz"
    save_checkpoint(path, make_state(0))
    real_fdopen = os.fdopen
    calls = []

    class HalfWriter:
        """Writes half of what it is given to the real temporary file, then fails (disk full)."""
        def __init__(self, fh):
            self.fh = fh

        def write(self, data):
            calls.append(len(data))
            self.fh.write(data[:len(data) // 2])
            self.fh.flush()
            raise OSError("simulated: no space left on device")

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.fh.close()

    monkeypatch.setattr(os, "fdopen", lambda fd, mode="r", *a, **k: HalfWriter(real_fdopen(fd, mode, *a, **k)))
    with pytest.raises(OSError, match="simulated"):
        save_checkpoint(path, make_state(1))
    monkeypatch.undo()
    assert calls and calls[0] > 1000                 # the failure really happened mid-file
    assert_bitwise_equal(load_checkpoint(path), make_state(0))
    assert sorted(os.listdir(tmp_path)) == ["ckpt.npz"]   # no half-written temporary left behind

    with pytest.raises(TypeError, match="state.frames"):  # unserialisable value: nothing written
        save_checkpoint(path, {"step": 1, "frames": [{1, 2}]})
    assert_bitwise_equal(load_checkpoint(path), make_state(0))


def test_checkpoint_rejects_foreign_npz(tmp_path):
    path = tmp_path / "other.npz"
    np.savez(path, a=np.zeros(3))
    with pytest.raises(ValueError, match="not a slugflow checkpoint"):
        load_checkpoint(path)


# ----------------------------------------------------------------------------------------------
# Progress line
# ----------------------------------------------------------------------------------------------
class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


class TtyStream(io.StringIO):
    def isatty(self):
        return True


STEP_WALL = 1 / 64          # wall seconds per step, exact in binary: 15.625 ms/step


def drive(reporter, clock, nsteps, dt=1e-3):
    for step in range(1, nsteps + 1):
        clock.now = step * STEP_WALL
        reporter.update(step, step * dt, dt)


def test_progress_plain_lines_fields_and_throttle():
    clock, out = FakeClock(), io.StringIO()
    rep = ProgressReporter(1.0, out, clock=clock)
    drive(rep, clock, 1000)
    rep.close()
    lines = out.getvalue().splitlines()
    # not a TTY: every 5 s of wall time = 320 steps, plus the first and the last call
    assert [ln.rsplit("step ", 1)[1] for ln in lines] == ["1", "321", "641", "961", "1000"]
    assert "\r" not in out.getvalue()
    # at step 321: sim rate 1e-3 s per 1/64 s wall -> remaining 0.679 s takes 10.6 s
    assert lines[1] == "t = 0.321 / 1 s (32.1%) | dt 0.001 s | 15.6 ms/step | ETA 0:00:11 | step 321"
    assert lines[-1] == "t = 1 / 1 s (100.0%) | dt 0.001 s | 15.6 ms/step | ETA 0:00:00 | step 1000"
    assert "-- ms/step" in lines[0]                 # no timing yet after one call


def test_progress_tty_redraws_in_place_and_ends_line():
    clock, out = FakeClock(), TtyStream()
    rep = ProgressReporter(1.0, out, clock=clock)
    drive(rep, clock, 1000)
    text = out.getvalue()
    assert "\n" not in text
    # TTY: at most every 0.5 s = 32 steps (steps 1, 33, ..., 993) and always the last one
    assert text.count("\r") == 32 + 1
    rep.close()
    text = out.getvalue()
    assert text.endswith("\n") and text.rstrip().endswith("step 1000")   # padded over a longer line


def test_progress_close_shows_unprinted_last_state():
    clock, out = FakeClock(), io.StringIO()
    rep = ProgressReporter(1.0, out, clock=clock)
    drive(rep, clock, 10)                           # stopped early (e.g. NaN): step 10 not yet shown
    assert out.getvalue().splitlines()[-1].endswith("step 1")
    rep.close()
    assert out.getvalue().splitlines()[-1].endswith("step 10")
