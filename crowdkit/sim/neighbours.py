"""Fixed-radius neighbour search on a uniform grid (cell list), compiled with numba.

Cells are at least ``radius`` wide, so the neighbours of an agent lie in its 3 × 3 block of cells:
O(n · density · r²) work instead of all pairs. In a toric world the grid covers
[−w/2, w/2) × [−h/2, h/2) and wraps; relative positions use the minimal image
(x_j − x_i − w·round((x_j − x_i)/w)), which equals UMANS's displaced queries while the range is
below half the world size. The result is CSR (indptr, nbr, rel), ordered by cell then index,
hence deterministic; with ``by_distance`` each agent's list is nearest first instead (ties by
index), as UMANS's k-d tree returns it (a sorted radius search; see ``simulation``). When the
agents' bounding box is huge, cells grow so their number stays ≤ 4n + 16.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from crowdkit.errors import InputError
from crowdkit.sim import _jit


@njit(cache=True)
def _cells(pos, radius, toric, width, height):
    n = pos.shape[0]
    if toric:
        x0 = -0.5 * width
        y0 = -0.5 * height
        ncx = max(1, int(width / radius))
        ncy = max(1, int(height / radius))
        cw = width / ncx
        ch = height / ncy
    else:
        x0 = pos[:, 0].min()
        y0 = pos[:, 1].min()
        ex = pos[:, 0].max() - x0
        ey = pos[:, 1].max() - y0
        cw = radius
        while (int(ex / cw) + 1) * (int(ey / cw) + 1) > 4 * n + 16:
            cw *= 2.0
        ch = cw
        ncx = int(ex / cw) + 1
        ncy = int(ey / ch) + 1
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = int(math.floor((pos[i, 0] - x0) / cw))
        cy = int(math.floor((pos[i, 1] - y0) / ch))
        if toric:
            cx %= ncx
            cy %= ncy
        else:
            cx = min(max(cx, 0), ncx - 1)
            cy = min(max(cy, 0), ncy - 1)
        cell[i] = cy * ncx + cx
    start = np.zeros(ncx * ncy + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    # counting sort by cell, stable (ascending index within a cell), as a mergesort would give
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return cell, order, start, ncx, ncy


@njit(cache=True)
def _offsets(nc, toric):
    """Distinct neighbouring cell offsets along one axis (all columns when the grid is narrow)."""
    if toric and nc < 3:
        return np.arange(nc)  # absolute offsets 0..nc-1 cover every column once
    return np.array([-1, 0, 1])


@njit(cache=True)
def _grid(pos, radius, toric, width, height):
    """The cell list of :func:`neighbour_csr` → (order, start, each agent's 3 × 3 block of cells
    (n, 9) and its size (n,), positions in cell order (each cell's agents contiguous in memory),
    slot offsets sized by the block populations (n + 1,))."""
    n = pos.shape[0]
    cell, order, start, ncx, ncy = _cells(pos, radius, toric, width, height)
    blocks, nblock = _blocks(cell, ncx, ncy, toric)
    upper = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        cnt = 0
        for b in range(nblock[i]):
            cnt += start[blocks[i, b] + 1] - start[blocks[i, b]]
        upper[i + 1] = upper[i] + cnt
    spos = np.empty((n, 2))
    for q in range(n):
        spos[q, 0] = pos[order[q], 0]
        spos[q, 1] = pos[order[q], 1]
    return order, start, blocks, nblock, spos, upper


@njit(cache=True)
def _blocks(cell, ncx, ncy, toric):
    """Each agent's 3 × 3 block of cells, row by row (distinct cells; wrapped on the torus,
    cut at the edges otherwise) → (cells (n, 9), their number (n,))."""
    offx = _offsets(ncx, toric)
    offy = _offsets(ncy, toric)
    n = cell.shape[0]
    blocks = np.empty((n, 9), dtype=np.int64)
    nblock = np.zeros(n, dtype=np.int64)
    for i in range(n):
        cx = cell[i] % ncx
        cy = cell[i] // ncx
        m = 0
        for oy in offy:
            yy = oy if (toric and ncy < 3) else cy + oy
            if toric:
                yy %= ncy
            elif yy < 0 or yy >= ncy:
                continue
            for ox in offx:
                xx = ox if (toric and ncx < 3) else cx + ox
                if toric:
                    xx %= ncx
                elif xx < 0 or xx >= ncx:
                    continue
                blocks[i, m] = yy * ncx + xx
                m += 1
        nblock[i] = m
    return blocks, nblock


@njit(cache=True, inline="always")
def _row(i, pos, spos, order, start, blocks, nblock, toric, width, height, r2, nbr, rel, w):
    """Agent i's neighbours within √r2 (cell order, then index), written to nbr, rel from slot
    w on; → their number. Every candidate is written and the slot advances only for a neighbour
    (no branch to mispredict), so slot w + (candidates examined) must exist: it does, as agent i
    itself is among them."""
    xi = pos[i, 0]
    yi = pos[i, 1]
    w0 = w
    for b in range(nblock[i]):
        c = blocks[i, b]
        for q in range(start[c], start[c + 1]):
            j = order[q]
            dx = spos[q, 0] - xi
            dy = spos[q, 1] - yi
            if toric:
                dx -= width * np.round(dx / width)
                dy -= height * np.round(dy / height)
            nbr[w] = j
            rel[w, 0] = dx
            rel[w, 1] = dy
            w += (dx * dx + dy * dy <= r2) & (j != i)
    return w - w0


@njit(cache=True)
def _finish(indptr, nbr, rel, by_distance):
    """The filled rows of nbr, rel (up to indptr[-1]), each agent's nearest first with
    ``by_distance``."""
    m = indptr[indptr.shape[0] - 1]
    nbr = nbr[:m]
    rel = rel[:m]
    if by_distance:
        _sort_by_distance(indptr, nbr, rel)
    return indptr, nbr, rel


@njit(cache=True)
def _csr_serial(pos, radius, toric, width, height, by_distance):
    """:func:`neighbour_csr` in one compiled call (n ≥ 2), serial: the agents' lists written one
    after the other."""
    n = pos.shape[0]
    order, start, blocks, nblock, spos, upper = _grid(pos, radius, toric, width, height)
    nbr = np.empty(upper[n], dtype=np.int64)
    rel = np.empty((upper[n], 2))
    indptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        indptr[i + 1] = indptr[i] + _row(i, pos, spos, order, start, blocks, nblock, toric,
                                         width, height, radius * radius, nbr, rel, indptr[i])
    return _finish(indptr, nbr, rel, by_distance)


@njit(cache=True, parallel=True)
def _csr_parallel(pos, radius, toric, width, height, by_distance):
    """:func:`neighbour_csr` in one compiled call (n ≥ 2), agents in parallel: each writes into
    its slot, then the slots are compacted (the same result as :func:`_csr_serial`)."""
    n = pos.shape[0]
    order, start, blocks, nblock, spos, upper = _grid(pos, radius, toric, width, height)
    nbr_u = np.empty(upper[n], dtype=np.int64)
    rel_u = np.empty((upper[n], 2))
    counts = np.empty(n, dtype=np.int64)
    for i in prange(n):
        counts[i] = _row(i, pos, spos, order, start, blocks, nblock, toric, width, height,
                         radius * radius, nbr_u, rel_u, upper[i])
    return _finish(_compact(upper, counts, nbr_u, rel_u), nbr_u, rel_u, by_distance)


@njit(cache=True)
def _compact(upper, counts, nbr, rel):
    """Close the gaps between the agents' slots in place (slots only move left); → indptr."""
    n = counts.shape[0]
    indptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        indptr[i + 1] = indptr[i] + counts[i]
        src = upper[i]
        dst = indptr[i]
        if src != dst:
            for k in range(counts[i]):
                nbr[dst + k] = nbr[src + k]
                rel[dst + k, 0] = rel[src + k, 0]
                rel[dst + k, 1] = rel[src + k, 1]
    return indptr


@njit(cache=True)
def _sort_by_distance(indptr, nbr, rel):
    """Order each agent's slice of (nbr, rel) by ‖rel‖², ties by neighbour index (in place).

    Rank sort: an entry's place is the number of entries of its slice that come before it,
    counted without branches (the slices are short; ties by index only where a distance repeats);
    each slice is copied out first."""
    n = indptr.shape[0] - 1
    longest = 0
    for i in range(n):
        longest = max(longest, indptr[i + 1] - indptr[i])
    key = np.empty(longest)
    jj = np.empty(longest, dtype=np.int64)
    rr = np.empty((longest, 2))
    for i in range(n):
        lo = indptr[i]
        m = indptr[i + 1] - lo
        if m < 2:
            continue
        for e in range(m):
            rr[e, 0] = rel[lo + e, 0]
            rr[e, 1] = rel[lo + e, 1]
            key[e] = rr[e, 0] * rr[e, 0] + rr[e, 1] * rr[e, 1]
            jj[e] = nbr[lo + e]
        for e in range(m):
            ke = key[e]
            before = 0
            same = 0
            for f in range(m):
                before += key[f] < ke
                same += key[f] == ke
            je = jj[e]
            if same > 1:
                for f in range(m):
                    before += (key[f] == ke) & (jj[f] < je)
            nbr[lo + before] = je
            rel[lo + before, 0] = rr[e, 0]
            rel[lo + before, 1] = rr[e, 1]


def neighbour_csr(pos: np.ndarray, radius_m: float, *, toric: bool = False,
                  width_m: float = 0.0, height_m: float = 0.0, by_distance: bool = False):
    """CSR neighbours within ``radius_m``: (indptr (n+1,), nbr (m,), rel (m, 2) = x_j − x_i);
    each agent's neighbours in cell order, or nearest first with ``by_distance``."""
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    n = pos.shape[0]
    if n < 2 or radius_m <= 0:
        return np.zeros(n + 1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 2))
    csr = _csr_parallel if _jit.is_parallel() else _csr_serial
    return csr(pos, float(radius_m), bool(toric), float(width_m), float(height_m),
               bool(by_distance))


@njit(cache=True)
def _nearest(indptr, nbr, rel, r2, k):
    n = indptr.shape[0] - 1
    out_ptr = np.zeros(n + 1, dtype=np.int64)
    out_nbr = np.empty(min(n * k, nbr.shape[0]), dtype=np.int64)
    out_rel = np.empty((out_nbr.shape[0], 2))
    key = np.empty(k)
    slot = np.empty(k, dtype=np.int64)
    w = 0
    for i in range(n):
        cnt = 0
        for q in range(indptr[i], indptr[i + 1]):
            d = rel[q, 0] * rel[q, 0] + rel[q, 1] * rel[q, 1]
            j = nbr[q]
            if d > r2 or (cnt == k and (key[k - 1] < d or (key[k - 1] == d
                                                             and nbr[slot[k - 1]] < j))):
                continue
            if cnt < k:
                cnt += 1
            b = cnt - 1  # insertion into the sorted list (the last one drops out when full)
            while b > 0 and (key[b - 1] > d or (key[b - 1] == d and nbr[slot[b - 1]] > j)):
                key[b] = key[b - 1]
                slot[b] = slot[b - 1]
                b -= 1
            key[b] = d
            slot[b] = q
        for b in range(cnt):
            out_nbr[w] = nbr[slot[b]]
            out_rel[w, 0] = rel[slot[b], 0]
            out_rel[w, 1] = rel[slot[b], 1]
            w += 1
        out_ptr[i + 1] = w
    return out_ptr, out_nbr[:w], out_rel[:w]


def nearest_neighbours(indptr: np.ndarray, nbr: np.ndarray, rel: np.ndarray, radius_m: float,
                       k: int):
    """Each agent's ``k`` nearest neighbours within ``radius_m`` of a :func:`neighbour_csr`
    result, as a CSR of the same form, nearest first (ties by index): RVO2's ``maxNeighbors``
    query (its k-d tree keeps the k nearest within ``neighborDist``)."""
    if not (isinstance(k, (int, np.integer)) and k >= 1):
        raise InputError(f"k must be an integer ≥ 1, got {k!r}")
    return _nearest(indptr, nbr, rel, float(radius_m) ** 2, int(k))
