"""VTK XML UnstructuredGrid (.vtu) of triangles and point data, written with numpy alone.

The format is VTK's "XML File Formats" (UnstructuredGrid, version 1.0) with the arrays in one
raw appended block: after ``<AppendedData encoding="raw">`` and its ``_`` marker, each array is
an 8-byte little-endian length followed by its little-endian bytes (``header_type="UInt64"``),
and each DataArray names its offset into the block. Floats are written as Float64, integers as
Int64 (Int32 where they are Int32), so a field reads back bit for bit; meshio and ParaView read
the files (``tests/test_io.py`` reads them back with meshio and with VTK through pyvista). A run's
output thus needs no meshio import, which costs a short run more than its solve.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

TRIANGLE = 5  # VTK_TRIANGLE


def vtu_bytes(points: NDArray, triangles: NDArray, point_data: dict[str, NDArray]) -> bytes:
    """The .vtu of ``points`` (n, 3), ``triangles`` (m, 3) and (n,) or (n, c) point arrays."""
    n, m = len(points), len(triangles)
    block = _Block()
    xyz = block.array("Points", np.asarray(points, dtype=float))
    cells = (
        block.array("connectivity", np.asarray(triangles, dtype=np.int64).reshape(-1))
        + block.array("offsets", np.arange(3, 3 * m + 1, 3, dtype=np.int64))
        + block.array("types", np.full(m, TRIANGLE, dtype=np.int32))
    )
    fields = "".join(block.array(name, values) for name, values in point_data.items())
    head = (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64">\n<UnstructuredGrid>\n'
        f'<Piece NumberOfPoints="{n}" NumberOfCells="{m}">\n'
        f"<Points>\n{xyz}</Points>\n<Cells>\n{cells}</Cells>\n"
        f"<PointData>\n{fields}</PointData>\n"
        '</Piece>\n</UnstructuredGrid>\n<AppendedData encoding="raw">\n_'
    )
    tail = b"\n</AppendedData>\n</VTKFile>\n"
    return b"".join([head.encode("ascii"), *block.parts, tail])


def write_vtu(
    path: Path, points: NDArray, triangles: NDArray, point_data: dict[str, NDArray]
) -> None:
    """Write :func:`vtu_bytes` to ``path``."""
    Path(path).write_bytes(vtu_bytes(points, triangles, point_data))


class _Block:
    """The appended block being built: its parts, and each DataArray's header naming them."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.offset = 0

    def array(self, name: str, values: NDArray) -> str:
        values = np.asarray(values)
        if values.dtype == bool or np.issubdtype(values.dtype, np.integer):
            kind = "Int32" if values.dtype == np.int32 else "Int64"
            values = values.astype("<i4" if kind == "Int32" else "<i8")
        else:
            kind, values = "Float64", values.astype("<f8")
        # a scalar field has no NumberOfComponents (VTK's default, 1): readers give it back (n,)
        components = (
            "" if values.ndim == 1 else f' NumberOfComponents="{int(np.prod(values.shape[1:]))}"'
        )
        raw = np.ascontiguousarray(values).tobytes()
        header = (
            f'<DataArray type="{kind}" Name="{name}"{components} format="appended" '
            f'offset="{self.offset}"/>\n'
        )
        self.parts += [np.uint64(len(raw)).tobytes(), raw]
        self.offset += 8 + len(raw)
        return header
