"""A picture of particles from a snapshot (an HDF5 file of `dembench.io.hdf5`: a settled bed, or the state
`dembench run --output` writes): every body drawn as its surface (spheres, ellipsoids, the octants of
poly-ellipsoids, a clump's member spheres), shaded by a fixed light, coloured by its contact count or its
speed.

Surfaces are meshes of the unit sphere mapped onto each body by its shape (shapes/registry.py: octant by
octant onto the semi-axes for spheres, ellipsoids and poly-ellipsoids, radially onto a superquadric),
placed by the body's shape frame; all faces go into one collection, depth-sorted by matplotlib.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

COLOR_BY = ("contacts", "speed")


def unit_mesh(nu: int = 12, nv: int = 7) -> np.ndarray:
    """Points (nv+1, nu+1, 3) of the unit sphere on a latitude-longitude grid (poles included, the seam
    repeated so every quad closes)."""
    theta = np.linspace(0.0, np.pi, nv + 1)[:, None]
    phi = np.linspace(0.0, 2.0 * np.pi, nu + 1)[None, :]
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                     np.cos(theta) * np.ones_like(phi)], axis=-1)


def surface_quads(particles, nu: int = 12, nv: int = 7):
    """World-frame quads (q, 4, 3) in m of every body's surface, and the body (q,) each belongs to: each
    shape maps the unit-sphere mesh onto its bodies (its `surface`, shapes/registry.py; a clump draws its
    member spheres), kind by kind in code order."""
    from ..shapes import body_frames, shape_frames
    from ..shapes.registry import shape_of

    p = particles
    R = body_frames(p.q, p.axes)[0]
    M, o = shape_frames(p.x, R, p.shape_q, p.shape_offset)
    u = unit_mesh(nu, nv)                                                   # (V, U, 3)
    parts = [shape_of(code).surface(p, np.nonzero(p.kind == code)[0], u, M, o) for code in np.unique(p.kind)]
    w = np.concatenate([points for points, _ in parts]) if parts else np.zeros((0,) + u.shape)
    owner = np.concatenate([rows for _, rows in parts]) if parts else np.zeros(0, dtype=np.int64)
    quads = np.stack([w[:, :-1, :-1], w[:, :-1, 1:], w[:, 1:, 1:], w[:, 1:, :-1]], axis=3)
    return quads.reshape(-1, 4, 3), np.repeat(owner, nu * nv)


def contact_counts(particles, scene: dict | None = None) -> np.ndarray:
    """Particle-particle contacts of each body (n,), resolved at the snapshot's positions."""
    from ..config import scene_from_dict
    from ..shapes.contacts import bodies_in_contact
    from ..simulation import Simulation

    data = {"dt": 1e-9, "steps": 0, "allow_unstable": True,     # the placeholder body is never built:
            "particle": [{"axes": [1e-3], "position": [0.0, 0.0, 0.0]}]}  # the snapshot's bodies are given
    if scene:
        data.update({k: scene[k] for k in ("material", "resolver") if k in scene})
    sim = Simulation(scene_from_dict(data), particles.copy())
    sim.run(0)
    con = sim.contacts
    return bodies_in_contact(con.i[:con.count], con.j[:con.count], particles.n)


def render(path, out, color_by: str = "contacts", max_particles: int = 3000, title: str | None = None,
           legacy: bool = False):
    """Draw the snapshot at `path` to the PNG `out` (deterministic: same file, same bytes); `legacy`: a file
    without checksums drawn unchecked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from .palette import RC, png_bytes
    from ..io.atomic import atomic_write_bytes
    from ..io.hdf5 import read_particles
    from ..shapes.registry import NAMES as KIND_NAMES

    if color_by not in COLOR_BY:
        raise ValueError(f"color_by = {color_by!r}: allowed: {', '.join(COLOR_BY)}")
    particles, attrs = read_particles(path, legacy)
    if particles.n > max_particles:         # the top layers: what a camera above the bed sees
        keep = np.sort(np.argsort(-particles.x[:, 2], kind="stable")[:max_particles])
        shown = particles.take(keep)
    else:
        keep, shown = np.arange(particles.n), particles
    scene = attrs.get("scene") if isinstance(attrs.get("scene"), dict) else None
    if color_by == "contacts":
        value, label = contact_counts(particles, scene)[keep], "particle-particle contacts"
    else:
        value, label = np.sqrt((shown.v ** 2).sum(axis=1)), "speed (m/s)"
    nu, nv = 12, 7
    quads, owner = surface_quads(shown, nu, nv)
    cmap = plt.get_cmap("viridis")
    vmax = float(value.max()) if len(value) else 0.0
    norm = matplotlib.colors.Normalize(vmin=0.0, vmax=vmax if vmax > 0.0 else 1.0)   # all zero: a 0-1 scale
    rgb = cmap(norm(value[owner]))
    normal = np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1])
    normal /= np.maximum(np.linalg.norm(normal, axis=1), 1e-300)[:, None]
    light = np.array([-0.4, -0.5, 0.77])
    light /= np.linalg.norm(light)
    shade = 0.45 + 0.55 * np.clip(np.abs(normal @ light), 0.0, 1.0)
    rgb[:, :3] *= shade[:, None]
    with plt.rc_context(RC):
        fig = plt.figure(figsize=(7.0, 5.6))
        ax = fig.add_subplot(projection="3d")
        ax.add_collection3d(Poly3DCollection(quads * 1e3, facecolors=rgb, edgecolors="none", linewidths=0))
        lo, hi = quads.reshape(-1, 3).min(axis=0) * 1e3, quads.reshape(-1, 3).max(axis=0) * 1e3
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo, zoom=1.1)
        ax.view_init(elev=24, azim=-58)
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_zlabel("z (mm)")
        sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=ax, shrink=0.45, pad=0.14, aspect=30, orientation="horizontal", label=label)
        kinds = ", ".join(KIND_NAMES[k] for k in np.unique(particles.kind))
        shown_note = f" (top {shown.n:,} shown)" if shown.n < particles.n else ""
        ax.set_title(title or f"{Path(path).stem}: {particles.n:,} particles ({kinds}){shown_note}", fontsize=9)
        data = png_bytes(fig)
    atomic_write_bytes(Path(out), data)
    return Path(out)


def render_file(snapshot, out=None, color_by: str = "contacts", max_particles: int = 3000, legacy: bool = False) -> str:
    """`dembench render`: the picture of `snapshot` written to `out` (default: the snapshot's name with .png),
    checked first (not the snapshot itself, writable: InputError); returns render's line."""
    from ..io.outputs import guard, require_writable

    label = "-o" if out else "the PNG (the snapshot's name with .png)"
    out = out or str(Path(snapshot).with_suffix(".png"))
    guard({label: out}, {"the snapshot": snapshot})
    require_writable(out, "-o")
    return render(snapshot, out, color_by=color_by, max_particles=max_particles, legacy=legacy)
