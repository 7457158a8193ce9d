"""The sample of a densely sampled curve nearest to each of given points, for many curves at once.

The paper's path error of a position is its distance from the coupler curve
(Sec. 6). :class:`linkage_lab.circuits.CircuitBatch` samples each circuit
densely, finds the nearest sample here and refines it by Newton's method:
:func:`nearest_samples` searches blocks of samples bounded by circles, so that
few distances are computed, and :func:`other_passes` finds the stretches of a
curve that passes a point twice whose samples could come nearer than the
nearest one found.
"""

from __future__ import annotations

import numpy as np

from ._kernels import max_last

__all__ = ["nearest_samples", "other_passes"]


def nearest_samples(X: np.ndarray, Y: np.ndarray, z: np.ndarray, block: int = 24, bounds: bool = False):
    """Index of the sample X + jY (curves, count) nearest to each point of ``z`` (curves, N): (curves, N).

    The same as ``argmin |point[:, None, :] - z[None, :, None]|`` (first index on
    ties), found without computing every distance: the samples are grouped in
    blocks of ``block``, each bounded by a circle about its middle sample, and
    only blocks whose circle comes as close as the nearest middle sample are searched.
    With ``bounds``, also the blocks searched: their flat indices into (curves, N,
    blocks) and a lower bound of their samples' distances (None where count is not
    a multiple of ``block``: every sample is searched then).

    Parameters
    ----------
    X, Y : ndarray (curves, count)
        The samples' coordinates.
    z : ndarray of complex (curves, N)
        The points.
    block : int
        Samples per block.
    bounds : bool
        Also return the blocks searched.

    Returns
    -------
    index : ndarray of int (curves, N)
    blocks : (ndarray, ndarray) or None
        With ``bounds`` only: the blocks searched.

    Examples
    --------
    >>> s = np.exp(2j * np.pi * np.arange(48) / 48)[None]
    >>> z = np.array([[1.1 + 0j, -1j]])
    >>> nearest_samples(s.real, s.imag, z).tolist(), np.argmin(np.abs(s[0][:, None] - z[0]), axis=0).tolist()
    ([[0, 36]], [0, 36])
    """
    C, count = X.shape
    N = z.shape[-1]
    zx, zy = np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag)
    if count % block:
        dx = X[:, None, :] - zx[:, :, None]
        dy = Y[:, None, :] - zy[:, :, None]
        index = np.argmin(dx * dx + dy * dy, axis=2)
        return (index, None) if bounds else index
    nb = count // block
    Xb, Yb = X.reshape(C, nb, block), Y.reshape(C, nb, block)
    cx, cy = Xb[:, :, block // 2], Yb[:, :, block // 2]  # each block's middle sample
    ex = Xb - cx[..., None]
    ey = Yb - cy[..., None]
    ex *= ex
    ey *= ey
    ex += ey
    r = np.sqrt(max_last(ex))  # block radii: ex.max(axis=-1)
    ex, ey = cx[:, None, :] - zx[:, :, None], cy[:, None, :] - zy[:, :, None]
    D = np.sqrt(ex * ex + ey * ey)  # (C, N, nb)
    upper = D.min(axis=2)  # the middle samples are samples: the nearest is no farther
    slack = 1e-9 * (1.0 + D.max(initial=0.0))  # round-off: only ever adds candidates
    D -= r[:, None, :]  # no sample of a block is nearer than this
    f = np.flatnonzero(D <= upper[..., None] + slack)  # (curve, point, block), in order
    group = f // nb  # curve * N + point: sorted, and every (curve, point) has a candidate
    bi = f - group * nb
    rows = (group // N) * nb + bi  # candidate blocks as rows of (curves * blocks, block): whole-row gathers
    dx = np.take(X.reshape(-1, block), rows, axis=0)
    dx -= np.take(zx.reshape(-1), group)[:, None]
    dy = np.take(Y.reshape(-1, block), rows, axis=0)
    dy -= np.take(zy.reshape(-1), group)[:, None]
    d = dx * dx + dy * dy  # (candidates, block)
    k = np.argmin(d, axis=1)
    dmin = d[np.arange(len(k)), k]
    sizes = np.bincount(group, minlength=C * N)
    starts = np.cumsum(sizes) - sizes
    best = np.minimum.reduceat(dmin, starts)
    index = np.where(dmin == np.repeat(best, sizes), bi * block + k, count)
    index = np.minimum.reduceat(index, starts).reshape(C, N)
    return (index, (f, np.take(D, f))) if bounds else index


def other_passes(X: np.ndarray, Y: np.ndarray, z: np.ndarray, index: np.ndarray, reach: np.ndarray,
                  blocks, block: int = 24) -> np.ndarray:
    """For each point of ``z`` (curves, N), a sample of another pass of the curve that could come
    nearer than ``reach`` (curves, N), the distance found from the nearest sample ``index``;
    -1 where there is none.

    The samples X + jY (curves, count) are taken in blocks of ``block``
    (:func:`nearest_samples`, whose ``blocks`` are those it searched, with a lower
    bound of their samples' distances: only they can hold a nearer sample). In the
    blocks whose bound is below ``reach``, a curve point between two samples lies
    within about half their chord of one of them, so a sample at distance d with
    chords c to its neighbours bounds the curve near it by d - max(c) / 2 (with a
    margin for the arc's bulge). Blocks next to the nearest sample's block are the
    same pass.

    Parameters
    ----------
    X, Y : ndarray (curves, count)
        The samples' coordinates.
    z : ndarray of complex (curves, N)
        The points.
    index : ndarray of int (curves, N)
        The nearest sample of each point (:func:`nearest_samples`).
    reach : ndarray (curves, N)
        The distance found from it.
    blocks : (ndarray, ndarray) or None
        The blocks :func:`nearest_samples` searched (``bounds=True``).
    block : int
        Samples per block, as there.

    Returns
    -------
    ndarray of int (curves, N)
        A sample index of another pass, or -1.

    Examples
    --------
    A figure-eight passes its centre twice: from the nearest sample on one pass,
    a sample of the other pass could come as near.

    >>> t = 2 * np.pi * np.arange(96) / 96
    >>> curve = (np.sin(t) + 0.5j * np.sin(2 * t))[None]
    >>> z = np.array([[0.01 + 0j]])
    >>> index, blocks = nearest_samples(curve.real, curve.imag, z, bounds=True)
    >>> reach = np.abs(curve[0, index[0]] - z[0])[None]
    >>> int(index[0, 0]), int(other_passes(curve.real, curve.imag, z, index, reach, blocks)[0, 0])
    (48, 0)
    """
    C, count = X.shape
    N = z.shape[-1]
    out = np.full((C, N), -1)
    if blocks is None or count < 4 * block:
        return out
    nb = count // block
    f, lower = blocks
    cn, b = np.divmod(f, nb)
    keep = lower < np.take(reach, cn)
    cn, b = cn[keep], b[keep]
    c, n = np.divmod(cn, N)
    gap = np.abs((b - index[c, n] // block + nb // 2) % nb - nb // 2)  # blocks apart, cyclic
    keep = gap > 1
    if not keep.any():
        return out
    c, n, b = c[keep], n[keep], b[keep]
    # chords to both neighbours of every sample of the candidate blocks (cyclic in s)
    j = (c * count)[:, None] + (b * block)[:, None] + np.arange(-1, block + 1)
    j[:, 0] += np.where(b == 0, count, 0)  # the neighbours across s = 0 and s = 1
    j[:, -1] -= np.where(b == nb - 1, count, 0)
    px, py = np.take(X, j), np.take(Y, j)
    ex, ey = np.diff(px, axis=1), np.diff(py, axis=1)
    chord = np.sqrt(ex * ex + ey * ey)
    half = 0.6 * np.maximum(chord[:, 1:], chord[:, :-1])  # half a chord, and a margin for the bulge
    ex, ey = px[:, 1:-1] - np.take(z.real, c * N + n)[:, None], py[:, 1:-1] - np.take(z.imag, c * N + n)[:, None]
    d = np.sqrt(ex * ex + ey * ey) - half
    k = np.argmin(d, axis=1)
    dk = d[np.arange(len(k)), k]
    keep = dk < reach[c, n]
    if not keep.any():
        return out
    c, n, b, k, dk = c[keep], n[keep], b[keep], k[keep], dk[keep]
    order = np.lexsort((dk, n, c))  # per (curve, point), the most promising candidate first
    c, n, b, k = c[order], n[order], b[order], k[order]
    first = np.ones(len(c), dtype=bool)
    first[1:] = (c[1:] != c[:-1]) | (n[1:] != n[:-1])
    out[c[first], n[first]] = b[first] * block + k[first]
    return out
