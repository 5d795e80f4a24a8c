"""CLEAR-MOT and identity counts of motmetrics 1.4.0, counted in one compiled pass.

:func:`count_mot` returns exactly what
``mot_counts(mot_accumulator(gt_ids, gt_xy, hyp_ids, hyp_xy, match_m=m))`` of
:mod:`crowdkit.perception.evaluation` returns (every key of ``COUNTS`` and ``sum_distance_m``,
the same floats), without motmetrics' per-frame pandas tables. Per frame it follows
``MOTAccumulator.update`` (``max_switch_time`` = inf, its default; a pair counts only within
``match_m`` of Euclidean distance): (1) a ground-truth object (in the frame's order) keeps the
hypothesis it was last paired with if that one is present, unclaimed and within reach (MATCH);
(2) the rest are paired by motmetrics' assignment: its ``lap.linear_sum_assignment`` with the
scipy solver (unreachable pairs cost ``2 r c + 1``, ``add_expensive_edges``; scipy's shortest
augmenting path, same ties; pairs out of reach dropped); a pair is a SWITCH if the object was
last paired with another hypothesis, else a MATCH; (3) unpaired objects are MISSes, unpaired
hypotheses FPs. The counts follow ``motmetrics.metrics``: ``num_fragmentations`` (MATCH/SWITCH
-> MISS changes between an object's first and last non-miss), ``mostly_tracked`` / ``mostly_lost``
(share of an object's frames not missed >= 0.8 / < 0.2), ``idtp`` / ``idfp`` / ``idfn`` from the
global one-to-one id assignment maximising the frames a pair is within reach (Ristani et al. 2016;
``id_global_assignment``), and ``sum_distance_m`` = motp x num_matches as ``mot_counts`` forms it
(motp = sum of MATCH and SWITCH distances / their number, summed in event order as pandas does).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.optimize import linear_sum_assignment

from crowdkit.errors import InputError
from crowdkit.perception.evaluation import COUNTS

# per sequence, the event counters of the kernel
_MATCHES, _SWITCHES, _MISSES, _FPS, _FRAGMENTATIONS = range(5)


@njit(cache=True)
def _scipy_lsap(cost):
    """Column of each row (-1: none) that scipy's ``linear_sum_assignment`` chooses (finite costs).

    Crouse's (2016) shortest augmenting path with scipy's order (the facts that decide ties): a
    tall matrix is transposed; rows are added in order; the free columns are scanned from a list
    filled in reverse and compacted by moving its last entry into the slot taken; among columns
    at the same reduced distance the last unassigned one scanned wins, else the first scanned.
    """
    n_rows, n_cols = cost.shape
    transpose = n_cols < n_rows
    if transpose:
        cost = cost.T.copy()
        n_rows, n_cols = n_cols, n_rows
    u, v = np.zeros(n_rows), np.zeros(n_cols)              # dual variables
    col_of_row = np.full(n_rows, -1)
    row_of_col = np.full(n_cols, -1)
    came_from = np.full(n_cols, -1)                        # the path's row before each column
    dist = np.empty(n_cols)
    scan = np.empty(n_cols, np.int64)
    row_seen = np.empty(n_rows, np.bool_)
    col_seen = np.empty(n_cols, np.bool_)
    for start in range(n_rows):
        for k in range(n_cols):
            scan[k] = n_cols - 1 - k
        n_scan = n_cols
        row_seen[:] = False
        col_seen[:] = False
        dist[:] = np.inf
        reached = 0.0
        i, sink = start, -1
        while sink == -1:                                  # Dijkstra to an unassigned column
            row_seen[i] = True
            best, best_k = np.inf, -1
            for k in range(n_scan):
                j = scan[k]
                r = reached + cost[i, j] - u[i] - v[j]
                if r < dist[j]:
                    came_from[j] = i
                    dist[j] = r
                if dist[j] < best or (dist[j] == best and row_of_col[j] == -1):
                    best, best_k = dist[j], k
            reached = best
            j = scan[best_k]
            if row_of_col[j] == -1:
                sink = j
            else:
                i = row_of_col[j]
            col_seen[j] = True
            n_scan -= 1
            scan[best_k] = scan[n_scan]
        u[start] += reached
        for i in range(n_rows):
            if row_seen[i] and i != start:
                u[i] += reached - dist[col_of_row[i]]
        for j in range(n_cols):
            if col_seen[j]:
                v[j] -= reached - dist[j]
        j = sink                                           # flip the path
        while True:
            i = came_from[j]
            row_of_col[j] = i
            col_of_row[i], j = j, col_of_row[i]
            if i == start:
                break
    if not transpose:
        return col_of_row
    out = np.full(n_cols, -1)
    for c in range(n_rows):
        out[col_of_row[c]] = c
    return out


@njit(cache=True)
def _assign_rest(no, nh, pi, pj, pd, matched, taken):
    """motmetrics' assignment of the pairs left after step 1 (``lap.linear_sum_assignment`` with
    ``lsa_solve_scipy``, then ``_exclude_missing_edges``): the chosen pair per row, -1 if none.

    The frame's pairs within reach are (pi, pj, pd); a pair is free if neither end is matched.
    Where every free pair is the only one of its row and of its column, the solver's optimum is
    those pairs (an expensive edge costs more than any free one), so it is not called.
    """
    per_row = np.zeros(no, np.int64)
    per_col = np.zeros(nh, np.int64)
    c = 0.0
    for p in range(pi.size):
        if not (matched[pi[p]] or taken[pj[p]]):
            per_row[pi[p]] += 1
            per_col[pj[p]] += 1
            c = max(c, abs(pd[p]))
    chosen = np.full(no, -1)
    forced = True
    for p in range(pi.size):
        if not (matched[pi[p]] or taken[pj[p]]):
            chosen[pi[p]] = p
            forced = forced and per_row[pi[p]] == 1 and per_col[pj[p]] == 1
    if forced:                                    # also: no free pair (zeros, all excluded)
        return chosen
    large = 2 * min(no, nh) * (c + 1) + 1         # add_expensive_edges' constant
    cost = np.full((no, nh), large)
    pair_at = np.full((no, nh), -1)
    for p in range(pi.size):
        if not (matched[pi[p]] or taken[pj[p]]):
            cost[pi[p], pj[p]] = pd[p]
            pair_at[pi[p], pj[p]] = p
    cols = _scipy_lsap(cost)
    for i in range(no):
        chosen[i] = pair_at[i, cols[i]] if cols[i] >= 0 else -1
    return chosen


@njit(cache=True)
def _update(s, oids, hids, hyp_at, pi, pj, pd, last_hyp, counts, present, tracked,
            was_tracked, miss_pending, ev_seq, ev_d, n_ev):
    """``MOTAccumulator.update`` of one frame in sequence ``s``; returns the new event count.

    (pi, pj, pd): the frame's pairs within reach, row by row; ``hyp_at[h]``: column of
    hypothesis h in this frame (-1: absent); ``last_hyp[s, o]``: motmetrics' ``m`` (-1: none).
    The MATCH/SWITCH distances and a 0 per MISS and FP go to ``ev_d`` in motmetrics' event
    order (for the pandas-ordered sum of motp).
    """
    no, nh = oids.size, hids.size
    matched = np.zeros(no, np.bool_)
    taken = np.zeros(nh, np.bool_)
    for i in range(no):
        present[s, oids[i]] += 1
    if no * nh > 0:
        row_start = np.zeros(no + 1, np.int64)   # the pairs of row i: row_start[i:i + 2]
        for p in range(pi.size):
            row_start[pi[p] + 1] = p + 1
        for i in range(no):
            row_start[i + 1] = max(row_start[i + 1], row_start[i])
        for i in range(no):                       # 1. re-establish previous correspondences
            hp = last_hyp[s, oids[i]]
            j = hyp_at[hp] if hp >= 0 else -1
            if j < 0 or taken[j]:
                continue
            for p in range(row_start[i], row_start[i + 1]):
                if pj[p] == j:
                    matched[i] = taken[j] = True
                    counts[s, _MATCHES] += 1
                    _tracked_event(s, oids[i], tracked, was_tracked, miss_pending, counts)
                    ev_seq[n_ev], ev_d[n_ev] = s, pd[p]
                    n_ev += 1
                    break
        chosen = _assign_rest(no, nh, pi, pj, pd, matched, taken)   # 2. the rest
        for i in range(no):                       # scipy returns rows ascending
            p = chosen[i]
            if p < 0:
                continue
            o, h = oids[i], hids[pj[p]]
            if last_hyp[s, o] >= 0 and last_hyp[s, o] != h:
                counts[s, _SWITCHES] += 1
            else:
                counts[s, _MATCHES] += 1
            _tracked_event(s, o, tracked, was_tracked, miss_pending, counts)
            ev_seq[n_ev], ev_d[n_ev] = s, pd[p]
            n_ev += 1
            matched[i] = taken[pj[p]] = True
            last_hyp[s, o] = h
    for i in range(no):                           # 3. misses
        if not matched[i]:
            counts[s, _MISSES] += 1
            if was_tracked[s, oids[i]]:
                miss_pending[s, oids[i]] = True
            ev_seq[n_ev], ev_d[n_ev] = s, 0.0
            n_ev += 1
    for j in range(nh):                           # 4. false positives
        if not taken[j]:
            counts[s, _FPS] += 1
            ev_seq[n_ev], ev_d[n_ev] = s, 0.0
            n_ev += 1
    return n_ev


@njit(cache=True)
def _tracked_event(s, o, tracked, was_tracked, miss_pending, counts):
    """A MATCH or SWITCH of object ``o``: metrics' track ratio and ``num_fragmentations`` (a run
    of misses counts once an object is tracked again after it)."""
    tracked[s, o] += 1
    if miss_pending[s, o]:
        counts[s, _FRAGMENTATIONS] += 1
        miss_pending[s, o] = False
    was_tracked[s, o] = True


@njit(cache=True)
def _pairs_within(g_off, g_xy, h_off, h_xy, match_m):
    """Per frame the (row, column, distance) of every pair within ``match_m`` (distances as
    ``evaluation.distances``: np.hypot of the differences), row by row; offsets (F + 1)."""
    n_frames = g_off.size - 1
    off = np.zeros(n_frames + 1, np.int64)
    cap = max(16, g_off[-1])
    pi, pj, pd = np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap)
    n = 0
    for f in range(n_frames):
        gx = g_xy[g_off[f]:g_off[f + 1]]
        hx = h_xy[h_off[f]:h_off[f + 1]]
        need = n + gx.shape[0] * hx.shape[0]
        if need > pi.size:
            pi, pj, pd = _grown(pi, need), _grown(pj, need), _grown(pd, need)
        for i in range(gx.shape[0]):
            for j in range(hx.shape[0]):
                dx, dy = gx[i, 0] - hx[j, 0], gx[i, 1] - hx[j, 1]
                if abs(dx) > match_m or abs(dy) > match_m:
                    continue                      # hypot >= max(|dx|, |dy|)
                d = math.hypot(dx, dy)
                if d <= match_m:
                    pi[n], pj[n], pd[n] = i, j, d
                    n += 1
        off[f + 1] = n
    return off, pi[:n], pj[:n], pd[:n]


@njit(cache=True)
def _grown(a, need):
    out = np.empty(max(need, 2 * a.size), a.dtype)
    out[:a.size] = a
    return out


@njit(cache=True)
def _count(g_off, g_code, h_off, h_code, p_off, pi, pj, pd, group_seq, n_seq, n_obj, n_hyp):
    """Every frame through sequence 0 (all frames) and, where ``group_seq[f] > 0``, through that
    sequence too. Returns per sequence the event counters and per object its tracked and present
    frames, and the event distances with their sequence."""
    last_hyp = np.full((n_seq, n_obj), -1)
    counts = np.zeros((n_seq, 5), np.int64)
    present = np.zeros((n_seq, n_obj), np.int64)
    tracked = np.zeros((n_seq, n_obj), np.int64)
    was_tracked = np.zeros((n_seq, n_obj), np.bool_)
    miss_pending = np.zeros((n_seq, n_obj), np.bool_)
    n_max = 2 * (g_code.size + h_code.size)
    ev_seq = np.empty(n_max, np.int64)
    ev_d = np.empty(n_max)
    n_ev = 0
    hyp_at = np.full(n_hyp, -1)
    for f in range(g_off.size - 1):
        oids = g_code[g_off[f]:g_off[f + 1]]
        hids = h_code[h_off[f]:h_off[f + 1]]
        fi, fj, fd = pi[p_off[f]:p_off[f + 1]], pj[p_off[f]:p_off[f + 1]], pd[p_off[f]:p_off[f + 1]]
        for j in range(hids.size):
            hyp_at[hids[j]] = j
        n_ev = _update(0, oids, hids, hyp_at, fi, fj, fd, last_hyp, counts, present, tracked,
                       was_tracked, miss_pending, ev_seq, ev_d, n_ev)
        if group_seq[f] > 0:
            n_ev = _update(group_seq[f], oids, hids, hyp_at, fi, fj, fd, last_hyp, counts,
                           present, tracked, was_tracked, miss_pending, ev_seq, ev_d, n_ev)
        for j in range(hids.size):
            hyp_at[hids[j]] = -1
    return counts, tracked, present, ev_seq[:n_ev], ev_d[:n_ev]


def _frames(ids, xy, what: str, n_frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Offsets (F + 1), ids and positions (n, 2) of per-frame lists, checked."""
    try:                                 # the usual input: (k,) int ids and (k, 2) positions
        n = np.fromiter(map(len, ids), np.int64, n_frames)
        ok = (np.fromiter(map(len, xy), np.int64, n_frames) == n).all()
        flat, pos = np.concatenate(ids), np.concatenate(xy)
        ok = ok and flat.ndim == 1 and pos.ndim == 2 and pos.shape[1] == 2 \
            and np.issubdtype(flat.dtype, np.integer)
    except (TypeError, ValueError):
        ok = False
    if not ok:                           # any other shapes, read as evaluation.distances reads them
        n = np.fromiter(map(np.size, ids), np.int64, n_frames)
        bad = np.flatnonzero(np.fromiter(map(np.size, xy), np.int64, n_frames) != 2 * n)
        if bad.size:
            f = int(bad[0])
            raise InputError(f"{what}_xy[{f}] must be ({n[f]}, 2) positions, got shape "
                             f"{np.shape(xy[f])}", argument=f"{what}_xy")
        for f, a in enumerate(ids):
            if np.size(a) and not np.issubdtype(np.asarray(a).dtype, np.integer):
                raise InputError(f"{what}_ids[{f}] must be integers, got {np.asarray(a).dtype}",
                                 argument=f"{what}_ids")
        flat = np.concatenate([np.ravel(a) for a in ids if np.size(a)] + [np.zeros(0, np.int64)])
        pos = np.concatenate([np.reshape(a, (-1, 2)) for a in xy] + [np.zeros((0, 2))])
    off = np.zeros(n_frames + 1, np.int64)
    off[1:] = np.cumsum(n)
    flat, pos = flat.astype(np.int64), np.ascontiguousarray(pos, dtype=float)
    if not np.isfinite(pos).all():
        f = int(np.repeat(np.arange(n_frames), n)[~np.isfinite(pos).all(1)][0])
        raise InputError(f"{what}_xy[{f}] has a non-finite position", argument=f"{what}_xy")
    return off, flat, pos


@njit(cache=True)
def _first_repeat(off, code, n_codes):
    """The first frame that lists a code twice, -1 if none."""
    last_frame = np.full(n_codes, -1)
    for f in range(off.size - 1):
        for k in range(off[f], off[f + 1]):
            if last_frame[code[k]] == f:
                return f
            last_frame[code[k]] = f
    return -1


def _id_true_positives(obj, hyp, seq, n_seq: int, n_obj: int, n_hyp: int) -> np.ndarray:
    """IDTP per sequence of the pairs within reach (object, hypothesis, sequence per frame and
    pair): the frames summed over the one-to-one assignment that maximises them (motmetrics'
    ``id_global_assignment``, whose optimum is unique in value: it minimises IDFP + IDFN =
    objects + predictions - 2 IDTP)."""
    key, frames = np.unique((seq * n_obj + obj) * n_hyp + hyp, return_counts=True)
    cut = np.searchsorted(key, np.arange(n_seq + 1) * n_obj * n_hyp)
    out = np.zeros(n_seq, np.int64)
    for s in range(n_seq):
        pair = key[cut[s]:cut[s + 1]] % (n_obj * n_hyp)
        if not pair.size:
            continue
        objects, row = np.unique(pair // n_hyp, return_inverse=True)
        hyps, col = np.unique(pair % n_hyp, return_inverse=True)
        table = np.zeros((objects.size, hyps.size))
        table[row, col] = frames[cut[s]:cut[s + 1]]
        r, c = linear_sum_assignment(table, maximize=True)
        out[s] = int(table[r, c].sum())
    return out


def _finish(counts, tracked, present, ev_d, idtp: int, *, n_frames: int,
            n_predictions: int) -> dict[str, float]:
    """One sequence's ``mot_counts`` dict from the kernel's counters (``motmetrics.metrics``)."""
    seen = present > 0
    ratio = tracked[seen] / present[seen]                    # track_ratios
    n_obj = int(present.sum())
    nm, ns = int(counts[_MATCHES]), int(counts[_SWITCHES])
    out = {"num_frames": n_frames, "num_objects": n_obj, "num_predictions": n_predictions,
           "num_matches": nm, "num_misses": counts[_MISSES],
           "num_false_positives": counts[_FPS], "num_switches": ns,
           "num_fragmentations": counts[_FRAGMENTATIONS], "idtp": idtp,
           "idfp": n_predictions - idtp, "idfn": n_obj - idtp,
           "mostly_tracked": int((ratio >= 0.8).sum()), "mostly_lost": int((ratio < 0.2).sum()),
           "num_unique_objects": int(seen.sum())}
    out = {k: float(out[k]) for k in COUNTS}
    # motp = the pandas sum of the MATCH/SWITCH distances (0 per MISS/FP) / (nm + ns)
    out["sum_distance_m"] = float(np.sum(ev_d)) / (nm + ns) * nm if nm else 0.0
    return out


def count_mot(gt_ids, gt_xy, hyp_ids, hyp_xy, *, match_m: float, frame_groups=None):
    """motmetrics' counts of one sequence (module docstring): per-frame lists of ground-truth ids
    (k,) int and positions (k, 2) m, and of hypothesis ids and positions; a pair counts within
    ``match_m`` m. Returns the dict of ``mot_counts`` (``COUNTS`` + ``sum_distance_m``).

    ``frame_groups`` (an int label per frame): also ``{label: counts}``, where a label's frames,
    in order, form their own sequence (as ``mot_counts`` of an accumulator fed only those
    frames); then returns ``(counts, per_label)``. Both come from one pass over the frames.
    """
    if not (np.isfinite(match_m) and match_m > 0):
        raise InputError(f"match_m must be a distance > 0 in m, got {match_m!r}",
                         argument="match_m")
    n_frames = len(gt_ids)
    for name, lists in (("gt_xy", gt_xy), ("hyp_ids", hyp_ids), ("hyp_xy", hyp_xy)):
        if len(lists) != n_frames:
            raise InputError(f"{name} must have one entry per frame of gt_ids ({n_frames}), "
                             f"got {len(lists)}", argument=name)
    g_off, g_id, g_xy = _frames(gt_ids, gt_xy, "gt", n_frames)
    h_off, h_id, h_xy = _frames(hyp_ids, hyp_xy, "hyp", n_frames)
    objects, g_code = np.unique(g_id, return_inverse=True)
    hyps, h_code = np.unique(h_id, return_inverse=True)
    g_code, h_code = g_code.astype(np.int64), h_code.astype(np.int64)
    for what, off, code, n_codes in (("gt", g_off, g_code, objects.size),
                                     ("hyp", h_off, h_code, hyps.size)):
        f = _first_repeat(off, code, n_codes)
        if f >= 0:
            raise InputError(f"{what}_ids[{f}] lists an id twice", argument=f"{what}_ids")
    if frame_groups is None:
        labels, group_seq = np.zeros(0, np.int64), np.zeros(n_frames, np.int64)
    else:
        groups = np.asarray(frame_groups).reshape(-1)
        if groups.size != n_frames or (groups.size and not np.issubdtype(groups.dtype, np.integer)):
            raise InputError(f"frame_groups must be one integer label per frame ({n_frames}), "
                             f"got {groups.size} of {groups.dtype}", argument="frame_groups")
        labels, group_seq = np.unique(groups, return_inverse=True)
        group_seq = group_seq.astype(np.int64) + 1
    n_seq = labels.size + 1                     # 0: all frames; 1 + k: the frames of labels[k]
    p_off, pi, pj, pd = _pairs_within(g_off, g_xy, h_off, h_xy, float(match_m))
    counts, tracked, present, ev_seq, ev_d = _count(
        g_off, g_code, h_off, h_code, p_off, pi, pj, pd, group_seq, n_seq, objects.size,
        hyps.size)
    p_frame = np.repeat(np.arange(n_frames), np.diff(p_off))
    p_obj, p_hyp = g_code[g_off[p_frame] + pi], h_code[h_off[p_frame] + pj]
    grouped = group_seq[p_frame] > 0
    idtp = _id_true_positives(np.r_[p_obj, p_obj[grouped]], np.r_[p_hyp, p_hyp[grouped]],
                              np.r_[np.zeros(p_obj.size, np.int64), group_seq[p_frame][grouped]],
                              n_seq, objects.size, hyps.size)
    n_h = np.diff(h_off)
    out = []
    for s in range(n_seq):
        in_seq = np.ones(n_frames, bool) if s == 0 else group_seq == s
        out.append(_finish(counts[s], tracked[s], present[s], ev_d[ev_seq == s], int(idtp[s]),
                           n_frames=int(in_seq.sum()), n_predictions=int(n_h[in_seq].sum())))
    if frame_groups is None:
        return out[0]
    return out[0], {int(lab): c for lab, c in zip(labels, out[1:])}
