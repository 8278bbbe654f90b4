"""An XDMF (version 3) index of a run's snapshot series, which ParaView opens as a time series.

One Uniform grid per snapshot file (Polyvertex topology: one vertex per body at its centre of mass), in a
Temporal collection ordered by time; attributes point into each file's /particles datasets: velocity and
angular velocity (vectors), the quaternion and the six semi-axes (matrices), kind, id and contact count
(scalars), and the orientation tensor R diag(a, b, c) R^T (a tensor: ParaView's Tensor Glyph filter draws
each body as its ellipsoid). Written atomically; paths are relative to the .xmf file.
"""
from __future__ import annotations

from pathlib import Path

import h5py

from .atomic import atomic_write_text

ATTRIBUTES = (("v", "Vector"), ("w", "Vector"), ("q", "Matrix"), ("axes", "Matrix"), ("kind", "Scalar"),
              ("id", "Scalar"), ("contacts", "Scalar"), ("orientation_tensor", "Tensor"))


def _item(path: str, dataset: str, shape, dtype) -> str:
    kind = "Int" if dtype.kind in "iu" else "Float"
    dims = " ".join(str(d) for d in shape)
    return (f'<DataItem Dimensions="{dims}" NumberType="{kind}" Precision="{dtype.itemsize}" Format="HDF">'
            f"{path}:{dataset}</DataItem>")


def write_xdmf(path, snapshots) -> Path:
    """The .xmf at `path` indexing the snapshot files `snapshots` (paths; each with a `time` attribute)."""
    import json

    path = Path(path)
    grids = []
    for snap in snapshots:
        snap = Path(snap)
        rel = snap.relative_to(path.parent) if snap.is_relative_to(path.parent) else snap
        with h5py.File(snap, "r") as h:
            g = h["particles"]
            n = g["x"].shape[0]
            time = float(json.loads(h.attrs["time"])) if "time" in h.attrs else 0.0
            lines = [f'   <Grid Name="{snap.stem}" GridType="Uniform">', f'    <Time Value="{time!r}"/>',
                     f'    <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1"/>',
                     '    <Geometry GeometryType="XYZ">',
                     f"     {_item(str(rel), '/particles/x', g['x'].shape, g['x'].dtype)}", "    </Geometry>"]
            for name, kind in ATTRIBUTES:
                if name in g:
                    d = g[name]
                    lines += [f'    <Attribute Name="{name}" AttributeType="{kind}" Center="Node">',
                              f"     {_item(str(rel), '/particles/' + name, d.shape, d.dtype)}", "    </Attribute>"]
            lines.append("   </Grid>")
            grids.append((time, lines))
    body = [line for _, lines in sorted(grids, key=lambda t: t[0]) for line in lines]
    text = "\n".join(['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', " <Domain>",
                      f'  <Grid Name="{path.stem}" GridType="Collection" CollectionType="Temporal">', *body,
                      "  </Grid>", " </Domain>", "</Xdmf>"]) + "\n"
    atomic_write_text(path, text)
    return path
