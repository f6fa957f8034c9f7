"""Neighbour search: cell-linked list built by counting sort, then a compact neighbour list.

Every step the particles are binned into square cells of side ``support / CELLS_PER_SUPPORT``
(= h for the support 2h) by a counting sort (count per cell, exclusive prefix sum, scatter),
so that all neighbours of a particle lie within ``CELLS_PER_SUPPORT`` cells of its own: a
5 x 5 block of cells of side h holds 25 h^2 of candidates against 36 h^2 for the 3 x 3
block of side 2h (the search is 13 % faster at 20k particles). From the cell list a
compressed (CSR) neighbour list is built in one parallel pass into fixed-capacity rows,
then compacted (searched again with wider rows if one overflows): ``start[i] .. start[i+1]``
index into ``index`` the particles j != i with |x_i - x_j| < support. All the interaction
loops of the scheme (wall condition, correction matrix, rates, probes) read that one list,
so the pair search is written once. Each particle only writes its own rows, so the
``prange`` loops are race-free and the result does not depend on the thread count.

Particles outside the bounding box passed in are clamped into the edge cells; clamping is
monotone and moves no two particles further apart by cell index, so no pair is lost.

Verlet list with a skin (Verlet 1967; Allen & Tildesley 1987, sec. 5.3.1). The cell search
above is the costly part of finding neighbours; :class:`VerletList` runs it with the radius
``support + skin`` and keeps that wider list while no particle has moved more than
``skin / 2`` since it was built: then every pair now closer than ``support`` was closer than
``support + skin`` at the build, so it is in the list. Each step the wide list is only
filtered (one pass over its rows, distances against ``support``) in place, each row where the
wide list had it, into a :class:`PairList` (rows ``start[i] .. end[i]``), which every
interaction loop reads. The filtered rows keep the order of the build, which differs from a
fresh search's only in the order of summation (round-off). Writing in place into buffers that
last as long as the wide list costs no allocation and no gather pass per step.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba import prange

CELLS_PER_SUPPORT = 2  # cell side = support / 2; a particle's neighbours lie within 2 cells


@numba.njit(cache=True)
def cell_list(x, z, xmin, zmin, cell, ncx, ncz):
    """Counting sort of particles into cells.

    Returns ``(cell_of, cell_start, order)``: the cell of each particle, the first position
    of each cell in ``order`` (length ncx*ncz + 1) and the particle indices sorted by cell.
    """
    n = x.size
    ncell = ncx * ncz
    cell_of = np.empty(n, dtype=np.int64)
    counts = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        cx = int((x[i] - xmin) / cell)
        cz = int((z[i] - zmin) / cell)
        cx = min(max(cx, 0), ncx - 1)
        cz = min(max(cz, 0), ncz - 1)
        c = cz * ncx + cx
        cell_of[i] = c
        counts[c + 1] += 1
    for c in range(ncell):
        counts[c + 1] += counts[c]
    cell_start = counts.copy()
    fill = counts[:ncell].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell_of[i]
        order[fill[c]] = i
        fill[c] += 1
    return cell_of, cell_start, order


ROW_CAPACITY = 64  # neighbours kept per particle in the one-pass build (2-D: ~21 at rest)


@numba.njit(cache=True, parallel=True)
def _fill_rows(x, z, xs, zs, support, ncx, ncz, cell_of, cell_start, order, rows, counts):
    """One search pass into fixed-capacity rows; ``counts`` may exceed the capacity (then the
    caller searches again with rows wide enough). ``xs, zs`` are the positions in cell
    order, so the candidate scan reads contiguous memory."""
    s2 = support * support
    cap = rows.shape[1]
    for i in prange(x.size):
        c = cell_of[i]
        cx = c % ncx
        cz = c // ncx
        k = 0
        xi = x[i]
        zi = z[i]
        x0 = max(cx - CELLS_PER_SUPPORT, 0)
        x1 = min(cx + CELLS_PER_SUPPORT + 1, ncx)
        for jz in range(max(cz - CELLS_PER_SUPPORT, 0), min(cz + CELLS_PER_SUPPORT + 1, ncz)):
            # the cells of one row are contiguous in cell order: one range per row
            for p in range(cell_start[jz * ncx + x0], cell_start[jz * ncx + x1]):
                dx = xi - xs[p]
                dz = zi - zs[p]
                if dx * dx + dz * dz < s2:
                    j = order[p]
                    if j == i:
                        continue
                    if k < cap:
                        rows[i, k] = j
                    k += 1
        counts[i] = k


@numba.njit(cache=True, parallel=True)
def _compact(rows, start, index):
    for i in prange(rows.shape[0]):
        s = start[i]
        for k in range(start[i + 1] - s):
            index[s + k] = rows[i, k]


@numba.njit(cache=True)
def neighbour_list(x, z, support):
    """CSR neighbour list ``(start, index)`` of all pairs closer than ``support`` (m).

    The bounding box is taken from the particles themselves; cells have side
    ``support / CELLS_PER_SUPPORT``.
    One search pass into rows of ``ROW_CAPACITY``, then compaction; if a particle has more
    neighbours than that (strong compression) the search is repeated with wider rows.
    """
    n = x.size
    cell = support / CELLS_PER_SUPPORT
    xmin = x.min()
    zmin = z.min()
    ncx = max(int((x.max() - xmin) / cell) + 1, 1)
    ncz = max(int((z.max() - zmin) / cell) + 1, 1)
    cell_of, cell_start, order = cell_list(x, z, xmin, zmin, cell, ncx, ncz)
    xs = x[order]
    zs = z[order]
    counts = np.empty(n, dtype=np.int64)
    rows = np.empty((n, ROW_CAPACITY), dtype=np.int32)
    _fill_rows(x, z, xs, zs, support, ncx, ncz, cell_of, cell_start, order, rows, counts)
    most = counts.max()
    if most > ROW_CAPACITY:  # strong compression: search again with rows wide enough
        rows = np.empty((n, most), dtype=np.int32)
        _fill_rows(x, z, xs, zs, support, ncx, ncz, cell_of, cell_start, order, rows, counts)
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        start[i + 1] = start[i] + counts[i]
    index = np.empty(start[n], dtype=np.int32)
    _compact(rows, start, index)
    return start, index


class PairList(NamedTuple):
    """Neighbour pairs as the interaction kernels read them: the neighbours of particle i are
    ``index[start[i]:end[i]]``, at distances ``distance[start[i]:end[i]]`` (m).

    Rows may have gaps between them (``end[i] <= start[i + 1]``): a list filtered from a wider
    Verlet list keeps each row where the wide list had it, so the filter writes in place and
    gathers nothing. ``start`` has n + 1 entries, so a compact CSR list ``(start, index)`` is
    the PairList with ``end = start[1:]``.
    """

    start: np.ndarray  # int64 (n + 1,)
    end: np.ndarray  # int64 (n,)
    index: np.ndarray  # int32, neighbour j of each entry
    distance: np.ndarray  # float64 (m), |x_i - x_j| of each entry


@numba.njit(cache=True, parallel=True)
def _filter_rows(vstart, vindex, x, z, support, index, distance, end):
    """The pairs of row i of the wide list closer than ``support``, with their distance, written
    at the start of the same row of ``index, distance``; ``end[i]`` is one past the last."""
    s2 = support * support
    for i in prange(x.size):
        k = vstart[i]
        xi = x[i]
        zi = z[i]
        for q in range(vstart[i], vstart[i + 1]):
            j = vindex[q]
            dx = xi - x[j]
            dz = zi - z[j]
            r2 = dx * dx + dz * dz
            if r2 < s2:
                index[k] = j
                distance[k] = np.sqrt(r2)
                k += 1
        end[i] = k


def filter_list(vstart, vindex, x, z, support, out: PairList | None = None) -> PairList:
    """PairList of the pairs of the CSR list ``(vstart, vindex)`` closer than ``support`` (m),
    in the order of that list and in its rows (:class:`PairList`). ``out``, a PairList over the
    same ``vstart`` (from an earlier call), is written over instead of allocating a new one."""
    if out is None:
        out = PairList(vstart, np.empty(x.size, dtype=np.int64), np.empty(vindex.size, dtype=np.int32),
                       np.empty(vindex.size))
    _filter_rows(vstart, vindex, x, z, support, out.index, out.distance, out.end)
    return out


@numba.njit(cache=True, parallel=True)
def largest_displacement(x, z, x_ref, z_ref):
    """max_i |x_i - x_ref,i| (m)."""
    d2 = 0.0
    for i in prange(x.size):
        dx = x[i] - x_ref[i]
        dz = z[i] - z_ref[i]
        d2 = max(d2, dx * dx + dz * dz)
    return np.sqrt(d2)


class VerletList:
    """Neighbours within ``support`` (m) from a list of radius ``support + skin`` (m) that is
    rebuilt only when some particle has moved ``skin / 2`` since the last build (module
    docstring). ``skin = 0`` searches afresh every call.

    ``builds`` counts the cell searches done. ``reference`` holds the positions of the last
    build: a checkpoint that stores them lets a restarted run rebuild the very same wide list
    (:meth:`restore`) and continue bit-for-bit.
    """

    def __init__(self, support: float, skin: float):
        if not support > 0.0:
            raise ValueError(f"support: expected a positive radius in metres, got {support}")
        if not skin >= 0.0:
            raise ValueError(f"neighbour skin: expected a non-negative distance in metres, got {skin}")
        self.support = float(support)
        self.skin = float(skin)
        self.reference = None
        self._wide = None
        self._pairs = None
        self.builds = 0

    def invalidate(self) -> None:
        """Forget the wide list (the particle arrays were permuted)."""
        self.reference = None
        self._wide = None
        self._pairs = None

    def restore(self, x_ref, z_ref) -> None:
        """Rebuild the wide list from the positions ``x_ref, z_ref`` (m) of an earlier build."""
        self.reference = (np.ascontiguousarray(x_ref, dtype=np.float64),
                          np.ascontiguousarray(z_ref, dtype=np.float64))
        self._wide = neighbour_list(self.reference[0], self.reference[1], self.support + self.skin)
        self._pairs = None  # the filtered rows live in buffers shaped like the wide list
        self.builds += 1

    def neighbours(self, x, z) -> PairList:
        """The pairs closer than ``support`` at ``(x, z)`` (:func:`filter_list`). The list is
        written into the same buffers at every call while the wide list lasts: it holds until
        the next call."""
        if (self._wide is None or self.reference[0].size != x.size
                or 2.0 * largest_displacement(x, z, self.reference[0], self.reference[1]) >= self.skin):
            self.restore(x.copy(), z.copy())
        self._pairs = filter_list(self._wide[0], self._wide[1], x, z, self.support, self._pairs)
        return self._pairs


def find_neighbours(x, z, support: float) -> tuple[np.ndarray, np.ndarray]:
    """Neighbour list of particles at ``(x, z)`` (m) within distance ``support`` (m).

    Returns ``(start, index)``: the neighbours of particle i are
    ``index[start[i]:start[i+1]]`` (self excluded, in cell order).

    Raises
    ------
    ValueError
        If ``support`` is not positive or the coordinates are not finite.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    z = np.ascontiguousarray(z, dtype=np.float64)
    if not support > 0.0:
        raise ValueError(f"support: expected a positive radius in metres, got {support}")
    if x.shape != z.shape or x.ndim != 1:
        raise ValueError("x, z: expected two 1-D arrays of the same length")
    if x.size == 0:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int32)
    if not (np.isfinite(x).all() and np.isfinite(z).all()):
        raise ValueError("x, z: particle positions must be finite")
    return neighbour_list(x, z, float(support))


@numba.njit(cache=True)
def spatial_order(x, z, cell):
    """Permutation that sorts particles by cell (rows of cells bottom to top, each left to
    right), so that neighbours are close in memory; ``cell`` (m) is the cell side."""
    xmin = x.min()
    zmin = z.min()
    ncx = max(int((x.max() - xmin) / cell) + 1, 1)
    ncz = max(int((z.max() - zmin) / cell) + 1, 1)
    _, _, order = cell_list(x, z, xmin, zmin, cell, ncx, ncz)
    return order
