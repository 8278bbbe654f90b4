"""The kind codes of the shapes the kernels specialise (a Particles' `kind` column, int64) and the largest
clump: a leaf module the kernels, particles and the scene parser read. Every shape's code, name and the
rest of what it is are its module's `SHAPE` (shapes/registry.py lists them)."""

SPHERE, ELLIPSOID, POLY_ELLIPSOID, CLUMP = 0, 1, 2, 3
MAX_MEMBERS = 64      # spheres per clump: history keys hold a member pair in 12 bits (physics/history.py)
