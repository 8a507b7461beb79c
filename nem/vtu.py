"""VTK XML UnstructuredGrid (.vtu) of triangles and point data, written with numpy alone.

The format is VTK's "XML File Formats" (UnstructuredGrid, version 1.0): each DataArray holds
its values inline in binary form, base64 of an 8-byte little-endian length followed by the raw
little-endian bytes (``header_type="UInt64"``). Floats are written as Float64, integers as
Int64 (Int32 for the cell types), so a field reads back bit for bit; meshio and ParaView read
the files (``tests/test_io.py`` reads them back with meshio). A run's output thus needs no
meshio import, which costs a short run more than its solve.
"""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

TRIANGLE = 5  # VTK_TRIANGLE


def vtu_text(points: NDArray, triangles: NDArray, point_data: dict[str, NDArray]) -> str:
    """The .vtu of ``points`` (n, 3), ``triangles`` (m, 3) and (n,) or (n, c) point arrays."""
    n, m = len(points), len(triangles)
    fields = "".join(_array(name, values) for name, values in point_data.items())
    cells = (
        _array("connectivity", np.asarray(triangles, dtype=np.int64).reshape(-1))
        + _array("offsets", np.arange(3, 3 * m + 1, 3, dtype=np.int64))
        + _array("types", np.full(m, TRIANGLE, dtype=np.int32))
    )
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64">\n<UnstructuredGrid>\n'
        f'<Piece NumberOfPoints="{n}" NumberOfCells="{m}">\n'
        f"<Points>\n{_array('Points', np.asarray(points, dtype=float))}</Points>\n"
        f"<Cells>\n{cells}</Cells>\n"
        f"<PointData>\n{fields}</PointData>\n"
        "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )


def write_vtu(
    path: Path, points: NDArray, triangles: NDArray, point_data: dict[str, NDArray]
) -> None:
    """Write :func:`vtu_text` to ``path``."""
    Path(path).write_text(vtu_text(points, triangles, point_data), encoding="ascii")


def _array(name: str, values: NDArray) -> str:
    values = np.asarray(values)
    if values.dtype == bool or np.issubdtype(values.dtype, np.integer):
        kind = "Int32" if values.dtype == np.int32 else "Int64"
        values = values.astype("<i4" if kind == "Int32" else "<i8")
    else:
        kind, values = "Float64", values.astype("<f8")
    # a scalar field has no NumberOfComponents (VTK's default, 1): readers give it back as (n,)
    components = (
        "" if values.ndim == 1 else f' NumberOfComponents="{int(np.prod(values.shape[1:]))}"'
    )
    raw = np.ascontiguousarray(values).tobytes()
    data = base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")
    return (
        f'<DataArray type="{kind}" Name="{name}"{components} format="binary">\n'
        f"{data}\n</DataArray>\n"
    )
