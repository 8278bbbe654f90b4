"""The body kinds: the integer codes a Particles' `kind` column holds (int64), their names, and the largest
clump (a leaf module: particles, the shapes and the scene parser all read it)."""

SPHERE, ELLIPSOID, POLY_ELLIPSOID, CLUMP = 0, 1, 2, 3
MAX_MEMBERS = 64      # spheres per clump: history keys hold a member pair in 12 bits (physics/history.py)
KIND_NAMES = {SPHERE: "sphere", ELLIPSOID: "ellipsoid", POLY_ELLIPSOID: "poly-ellipsoid", CLUMP: "clump"}
