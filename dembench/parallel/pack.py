"""Halo refresh buffers: the state of halo rows packed into, and unpacked from, one contiguous (m, 13)
float64 message per face (x, v, w: m/s, rad/s; q: unit quaternions). numba, so a refresh of a thousand
rows costs microseconds instead of the tens numpy's fancy indexing takes per array."""
from numba import njit


@njit(cache=True)
def pack_state(x, v, w, q, rows, buf):
    """buf[k] = (x, v, w, q)[rows[k]] for every k; buf (len(rows), 13)."""
    for k in range(rows.shape[0]):
        i = rows[k]
        for a in range(3):
            buf[k, a] = x[i, a]
            buf[k, 3 + a] = v[i, a]
            buf[k, 6 + a] = w[i, a]
        for a in range(4):
            buf[k, 9 + a] = q[i, a]


@njit(cache=True)
def unpack_state(buf, start, x, v, w, q):
    """Rows start .. start + len(buf) of (x, v, w, q) = buf."""
    for k in range(buf.shape[0]):
        i = start + k
        for a in range(3):
            x[i, a] = buf[k, a]
            v[i, a] = buf[k, 3 + a]
            w[i, a] = buf[k, 6 + a]
        for a in range(4):
            q[i, a] = buf[k, 9 + a]
