"""ParaView output of the DLM/FD solver.

* ``write_fluid_vtr``      VTK XML RectilinearGrid (.vtr): cell-centred velocity, pressure, indicator.
* ``write_particles_vtp``  VTK XML PolyData (.vtp): one point per sphere, wrapped into the box for display,
                           with the unwrapped centre, radius, velocity, angular velocity and id as point data.
* ``PvdCollection``        a ParaView .pvd time series, rewritten atomically on every change; reopening with
                           ``resume_time`` keeps the entries with time <= resume_time.

VTK data arrays are written inline as base64 ("binary" format; the file stays valid XML) with a UInt64 header,
little-endian, optionally zlib-compressed in blocks (VTK's vtkZLibDataCompressor layout).  VTK orders points and
cells with x fastest, so (nx, ny, nz) C-ordered arrays are written in Fortran order.
Per-particle states for analysis go through ``slugflow.runio.write_particles``, not through these files.
"""
from __future__ import annotations

import base64
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np

from slugflow.runio import atomic_write_bytes

_VTK_TYPES = {
    np.dtype("float32"): "Float32", np.dtype("float64"): "Float64",
    np.dtype("int8"): "Int8", np.dtype("uint8"): "UInt8",
    np.dtype("int32"): "Int32", np.dtype("uint32"): "UInt32",
    np.dtype("int64"): "Int64", np.dtype("uint64"): "UInt64",
}
_ZLIB_BLOCK = 32768       # uncompressed bytes per compression block (VTK's default)


# ----------------------------------------------------------------------------------------------
# VTK XML encoding
# ----------------------------------------------------------------------------------------------
def _encode_vtk(data: np.ndarray, compress: bool, level: int) -> str:
    """base64 text of one DataArray in VTK's inline binary format (header_type UInt64)."""
    raw = np.ascontiguousarray(data).tobytes()
    if not compress:
        # header (byte count) and data form one base64 stream
        return base64.b64encode(np.array([len(raw)], "<u8").tobytes() + raw).decode("ascii")
    blocks = [zlib.compress(raw[i:i + _ZLIB_BLOCK], level) for i in range(0, len(raw), _ZLIB_BLOCK)]
    last = len(raw) % _ZLIB_BLOCK                        # 0 when the last block is full
    header = np.array([len(blocks), _ZLIB_BLOCK, last] + [len(b) for b in blocks], "<u8")
    # compressed: the header and the blocks are two separate base64 streams
    return (base64.b64encode(header.tobytes()) + base64.b64encode(b"".join(blocks))).decode("ascii")


def _data_array(parent, name, values, ncomp, compress, level):
    values = np.asarray(values)
    native = values.dtype.newbyteorder("=")
    if native not in _VTK_TYPES:
        raise TypeError(f"VTK array '{name}': unsupported dtype {values.dtype}")
    el = ET.SubElement(parent, "DataArray", type=_VTK_TYPES[native], Name=name,
                       NumberOfComponents=str(ncomp), format="binary")
    el.text = _encode_vtk(values.astype(native.newbyteorder("<"), copy=False), compress, level)
    return el


def _vtk_root(kind, compress):
    attrs = {"type": kind, "version": "1.0", "byte_order": "LittleEndian", "header_type": "UInt64"}
    if compress:
        attrs["compressor"] = "vtkZLibDataCompressor"
    return ET.Element("VTKFile", attrs)


def _time_field(parent, t):
    fd = ET.SubElement(parent, "FieldData")
    el = ET.SubElement(fd, "DataArray", type="Float64", Name="TimeValue", NumberOfTuples="1", format="ascii")
    el.text = repr(float(t))


def _write_xml(path, root):
    atomic_write_bytes(path, b'<?xml version="1.0"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n")


def _cells_x_fastest(a: np.ndarray) -> np.ndarray:
    """(nx, ny, nz) -> flat with x fastest; (nx, ny, nz, c) -> (ncells, c) likewise."""
    if a.ndim == 3:
        return a.ravel(order="F")
    return a.transpose(2, 1, 0, 3).reshape(-1, a.shape[3])


# ----------------------------------------------------------------------------------------------
# Fluid
# ----------------------------------------------------------------------------------------------
def cell_centred_velocity(grid, u):
    """Velocity at cell centres, shape (nx, ny, nz, 3): the mean of each component's two faces.

    Along a wall axis both wall faces are zero (face 0 is forced to 0, face n is not stored);
    along a periodic axis face n is face 0.
    """
    u = np.asarray(u, dtype=np.float64)
    out = np.empty(tuple(grid.n) + (3,))
    for a in range(3):
        low = u[a]
        if grid.walls[a]:
            low = low.copy()
            idx = [slice(None)] * 3
            idx[a] = 0
            low[tuple(idx)] = 0.0
            high = np.zeros_like(low)
            src = [slice(None)] * 3
            dst = [slice(None)] * 3
            src[a] = slice(1, None)
            dst[a] = slice(0, -1)
            high[tuple(dst)] = low[tuple(src)]
        else:
            high = np.roll(low, -1, axis=a)
        out[..., a] = 0.5 * (low + high)
    return out


def write_fluid_vtr(path, grid, u, p, indicator, t, *, extra_cell_data=None, dtype=np.float32,
                    compress=True, level=1):
    """Write the fluid state as a VTK RectilinearGrid (.vtr) with cell data
    ``velocity`` (face averages, see ``cell_centred_velocity``), ``pressure`` and ``indicator``.

    Point coordinates are the cell edges 0, h, ..., L along each axis.  ``extra_cell_data``: optional
    {name: array of shape (nx, ny, nz) or (nx, ny, nz, c)}.  ``dtype`` of the field arrays (float32 halves
    the file; checkpoints, not these files, carry the exact state).  ``t`` goes into FieldData TimeValue.
    """
    n = tuple(grid.n)
    u = np.asarray(u)
    if u.shape != (3,) + n:
        raise ValueError(f"write_fluid_vtr: u has shape {u.shape}, expected {(3,) + n} (3, nx, ny, nz)")
    fields = {"velocity": cell_centred_velocity(grid, u), "pressure": np.asarray(p),
              "indicator": np.asarray(indicator)}
    fields.update(extra_cell_data or {})
    for name, arr in fields.items():
        if arr.shape[:3] != n or arr.ndim not in (3, 4):
            raise ValueError(f"write_fluid_vtr: '{name}' has shape {arr.shape}, expected {n} (+ components)")

    ext = f"0 {n[0]} 0 {n[1]} 0 {n[2]}"
    root = _vtk_root("RectilinearGrid", compress)
    rg = ET.SubElement(root, "RectilinearGrid", WholeExtent=ext)
    _time_field(rg, t)
    piece = ET.SubElement(rg, "Piece", Extent=ext)
    ET.SubElement(piece, "PointData")
    cd = ET.SubElement(piece, "CellData", Scalars="pressure", Vectors="velocity")
    for name, arr in fields.items():
        ncomp = 1 if arr.ndim == 3 else arr.shape[3]
        _data_array(cd, name, _cells_x_fastest(arr).astype(dtype, copy=False), ncomp, compress, level)
    coords = ET.SubElement(piece, "Coordinates")
    for a, name in enumerate("xyz"):
        _data_array(coords, name, np.arange(n[a] + 1) * float(grid.h), 1, compress, level)
    _write_xml(path, root)


# ----------------------------------------------------------------------------------------------
# Particles
# ----------------------------------------------------------------------------------------------
def wrap_positions(X, grid):
    """Centres folded into [0, L) along the periodic axes of ``grid``; wall axes unchanged."""
    X = np.array(X, dtype=np.float64, copy=True).reshape(-1, 3)
    L = grid.size
    for a in range(3):
        if not grid.walls[a]:
            X[:, a] = np.mod(X[:, a], L[a])
            X[X[:, a] >= L[a], a] = 0.0           # np.mod can round up to L for tiny negatives
    return X


def write_particles_vtp(path, X, R, U, W, ids, t, grid, *, point_data=None, compress=True, level=1):
    """Write the spheres as VTK PolyData (.vtp): one vertex per sphere.

    Points are the centres wrapped into the periodic box (``grid`` gives L and the periodic axes) for
    display; point data: ``unwrapped`` (the centres as given), ``radius``, ``velocity``,
    ``angular_velocity``, ``id`` (Int64) and any optional ``point_data`` {name: (N,) or (N, c) array}.
    In ParaView: Glyph filter, sphere, scale by ``radius`` (scale factor 2: a glyph's default size is a
    diameter of 1).  All float arrays are float64.
    """
    X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
    N = len(X)
    arrays = {"unwrapped": X, "radius": np.asarray(R, np.float64).reshape(N),
              "velocity": np.asarray(U, np.float64).reshape(N, 3),
              "angular_velocity": np.asarray(W, np.float64).reshape(N, 3),
              "id": np.asarray(ids).astype(np.int64).reshape(N)}
    for name, arr in (point_data or {}).items():
        arr = np.asarray(arr)
        if arr.shape[:1] != (N,) or arr.ndim > 2:
            raise ValueError(f"write_particles_vtp: '{name}' has shape {arr.shape}, expected ({N},) or ({N}, c)")
        arrays[name] = arr

    root = _vtk_root("PolyData", compress)
    pd = ET.SubElement(root, "PolyData")
    _time_field(pd, t)
    piece = ET.SubElement(pd, "Piece", NumberOfPoints=str(N), NumberOfVerts=str(N), NumberOfLines="0",
                          NumberOfStrips="0", NumberOfPolys="0")
    pdata = ET.SubElement(piece, "PointData", Scalars="radius", Vectors="velocity")
    for name, arr in arrays.items():
        _data_array(pdata, name, arr, 1 if arr.ndim == 1 else arr.shape[1], compress, level)
    pts = ET.SubElement(piece, "Points")
    _data_array(pts, "Points", wrap_positions(X, grid), 3, compress, level)
    verts = ET.SubElement(piece, "Verts")
    _data_array(verts, "connectivity", np.arange(N, dtype=np.int64), 1, compress, level)
    _data_array(verts, "offsets", np.arange(1, N + 1, dtype=np.int64), 1, compress, level)
    _write_xml(path, root)


# ----------------------------------------------------------------------------------------------
# Time series
# ----------------------------------------------------------------------------------------------
class PvdCollection:
    """A ParaView .pvd time series.  ``add(t, relative_file)`` records a file (path relative to the .pvd)
    and rewrites the .pvd atomically, entries sorted by time; adding the same (t, part) again replaces it.

    ``PvdCollection(path)`` starts an empty series (written at once).  ``PvdCollection(path, resume_time=t)``
    reopens an existing file and keeps its entries with time <= t (later ones belong to the part of a run
    that a resume repeats); a missing file then starts empty.  Times are written with repr(), so they
    read back bitwise.
    """

    def __init__(self, path, resume_time=None):
        self.path = Path(path)
        self.entries = []                    # (t, part, file)
        if resume_time is not None and self.path.exists():
            for ds in ET.parse(self.path).getroot().iter("DataSet"):
                t = float(ds.get("timestep"))
                if t <= resume_time:
                    self.entries.append((t, int(ds.get("part", 0)), ds.get("file")))
        self._write()

    def add(self, t, relative_file, part=0):
        t, part = float(t), int(part)
        self.entries = [e for e in self.entries if (e[0], e[1]) != (t, part)]
        self.entries.append((t, part, str(relative_file)))
        self._write()

    def _write(self):
        self.entries.sort(key=lambda e: (e[0], e[1]))
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        for t, part, f in self.entries:
            ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part=str(part), file=f)
        ET.indent(root)
        _write_xml(self.path, root)
