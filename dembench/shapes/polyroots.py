"""Roots of a real polynomial of degree <= 6 as eigenvalues of its companion matrix (fixed size, no
allocation): balancing (Parlett & Reinsch 1969) then the Francis double-shift QR iteration on the upper
Hessenberg companion matrix (Golub & Van Loan, Matrix Computations, 7.5), then two Newton steps per
real root on the polynomial itself. This is the "eigenvalue method" Yan et al. (2010) use for the
sextic of ellipsoid contact.
"""
import math

from numba import njit

MAX_DEGREE = 6


@njit(cache=True)
def _balance(a, n):
    """Diagonal similarity scaling by powers of 2 so rows and columns have comparable norms."""
    radix = 2.0
    done = False
    while not done:
        done = True
        for i in range(n):
            r = 0.0
            c = 0.0
            for j in range(n):
                if j != i:
                    c += abs(a[j, i])
                    r += abs(a[i, j])
            if c != 0.0 and r != 0.0:
                g = r / radix
                f = 1.0
                s = c + r
                while c < g:
                    f *= radix
                    c *= radix * radix
                g = r * radix
                while c > g:
                    f /= radix
                    c /= radix * radix
                if (c + r) / f < 0.95 * s:
                    done = False
                    g = 1.0 / f
                    for j in range(n):
                        a[i, j] *= g
                    for j in range(n):
                        a[j, i] *= f


@njit(cache=True)
def _hessenberg_eigenvalues(a, n, wr, wi):
    """Eigenvalues (wr + i wi) of the upper Hessenberg matrix a[:n,:n] (destroyed). Returns False if
    the iteration did not converge (30 iterations for one eigenvalue)."""
    anorm = 0.0
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            anorm += abs(a[i, j])
    nn = n - 1
    t = 0.0
    p = q = r = 0.0
    while nn >= 0:
        its = 0
        while True:
            l = nn
            while l >= 1:
                s = abs(a[l - 1, l - 1]) + abs(a[l, l])
                if s == 0.0:
                    s = anorm
                if abs(a[l, l - 1]) + s == s:
                    a[l, l - 1] = 0.0
                    break
                l -= 1
            x = a[nn, nn]
            if l == nn:                       # one real eigenvalue
                wr[nn] = x + t
                wi[nn] = 0.0
                nn -= 1
                break
            y = a[nn - 1, nn - 1]
            w = a[nn, nn - 1] * a[nn - 1, nn]
            if l == nn - 1:                   # a 2x2 block: two eigenvalues
                p = 0.5 * (y - x)
                q = p * p + w
                z = math.sqrt(abs(q))
                x += t
                if q >= 0.0:
                    z = p + (z if p >= 0.0 else -z)
                    wr[nn - 1] = wr[nn] = x + z
                    if z != 0.0:
                        wr[nn] = x - w / z
                    wi[nn - 1] = wi[nn] = 0.0
                else:
                    wr[nn - 1] = wr[nn] = x + p
                    wi[nn - 1] = -z
                    wi[nn] = z
                nn -= 2
                break
            if its == 30:
                return False
            if its == 10 or its == 20:        # exceptional shift
                t += x
                for i in range(nn + 1):
                    a[i, i] -= x
                s = abs(a[nn, nn - 1]) + abs(a[nn - 1, nn - 2])
                x = y = 0.75 * s
                w = -0.4375 * s * s
            its += 1
            m = nn - 2
            while m >= l:
                z = a[m, m]
                r = x - z
                s = y - z
                p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                q = a[m + 1, m + 1] - z - r - s
                r = a[m + 2, m + 1]
                s = abs(p) + abs(q) + abs(r)
                p /= s
                q /= s
                r /= s
                if m == l:
                    break
                u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                if u + v == v:
                    break
                m -= 1
            for i in range(m + 2, nn + 1):
                a[i, i - 2] = 0.0
                if i != m + 2:
                    a[i, i - 3] = 0.0
            for k in range(m, nn):            # double-shift QR sweep
                if k != m:
                    p = a[k, k - 1]
                    q = a[k + 1, k - 1]
                    r = a[k + 2, k - 1] if k != nn - 1 else 0.0
                    x = abs(p) + abs(q) + abs(r)
                    if x != 0.0:
                        p /= x
                        q /= x
                        r /= x
                s = math.sqrt(p * p + q * q + r * r)
                if p < 0.0:
                    s = -s
                if s != 0.0:
                    if k == m:
                        if l != m:
                            a[k, k - 1] = -a[k, k - 1]
                    else:
                        a[k, k - 1] = -s * x
                    p += s
                    x = p / s
                    y = q / s
                    z = r / s
                    q /= p
                    r /= p
                    for j in range(k, nn + 1):
                        p = a[k, j] + q * a[k + 1, j]
                        if k != nn - 1:
                            p += r * a[k + 2, j]
                            a[k + 2, j] -= p * z
                        a[k + 1, j] -= p * y
                        a[k, j] -= p * x
                    mmin = nn if nn < k + 3 else k + 3
                    for i in range(l, mmin + 1):
                        p = x * a[i, k] + y * a[i, k + 1]
                        if k != nn - 1:
                            p += z * a[i, k + 2]
                            a[i, k + 2] -= p * r
                        a[i, k + 1] -= p * q
                        a[i, k] -= p
            if l >= nn - 1:
                break
    return True


@njit(cache=True)
def poly_eval(c, deg, x):
    """(p(x), p'(x)) of p = sum c[k] x^k, k <= deg (Horner)."""
    p = c[deg]
    dp = 0.0
    for k in range(deg - 1, -1, -1):
        dp = dp * x + p
        p = p * x + c[k]
    return p, dp


@njit(cache=True)
def real_roots(c, out, work, wr, wi, imag_tol=1e-7):
    """Real roots of p(x) = sum_{k<=6} c[k] x^k into out[:count]; returns count (-1: QR failed).

    The degree is the highest k with |c[k]| > 1e-13 max|c| (a relative test: c may be in any units).
    Eigenvalues with |Im| <= imag_tol (1 + |Re|) count as real (a near-double root splits into a
    complex pair in floating point); each is polished by two Newton steps. work (6,6), wr, wi (6,)."""
    cmax = 0.0
    for k in range(MAX_DEGREE + 1):
        cmax = max(cmax, abs(c[k]))
    if cmax == 0.0:
        return 0
    deg = MAX_DEGREE
    while deg > 0 and abs(c[deg]) <= 1e-13 * cmax:
        deg -= 1
    if deg == 0:
        return 0
    for i in range(deg):
        for j in range(deg):
            work[i, j] = 0.0
    for j in range(deg):
        work[0, j] = -c[deg - 1 - j] / c[deg]
    for i in range(1, deg):
        work[i, i - 1] = 1.0
    _balance(work, deg)
    if not _hessenberg_eigenvalues(work, deg, wr, wi):
        return -1
    count = 0
    for k in range(deg):
        if abs(wi[k]) <= imag_tol * (1.0 + abs(wr[k])):
            x = wr[k]
            for _ in range(2):
                p, dp = poly_eval(c, deg, x)
                if dp == 0.0:
                    break
                step = p / dp
                if not abs(step) <= 1e-3 * (1.0 + abs(x)):   # a wild step: keep the QR value
                    break
                x -= step
            out[count] = x
            count += 1
    return count
