"""The linear assignment problem: pair the rows of a cost matrix with distinct columns at
the least total cost (the Hungarian method, Kuhn 1955 and Munkres 1957, in its O(n^3)
shortest-augmenting-path form with row and column potentials).

The mode tables pair each eigenvalue of a perturbed Jacobian with the nearest one of the
reference (:func:`chute_analysis.stability.modes.analyze`'s error estimate): matrices of
at most a chart's 24 coordinates. This replaces ``scipy.optimize.linear_sum_assignment``,
whose import (all of scipy.optimize, ~0.35 s of CPU here) the analysis node paid inside
every launched run. Where the optimum is unique both return the same pairs; where several
pairings cost the same, either may come back (tests/test_assignment.py compares them).
"""
from __future__ import annotations

import numpy as np

from chute_common.jit import jit

__all__ = ["linear_sum_assignment"]


@jit
def _columns_of_rows(cost):
    """col[i], the column of row i in a least-cost assignment of the n x m matrix
    ``cost`` (n <= m, finite). Rows enter one at a time; each is joined by the shortest
    augmenting path in the reduced costs cost[i, j] - u[i] - v[j] >= 0 (Dijkstra over
    the columns), after which the potentials keep every reduced cost non-negative and
    zero along the assignment."""
    n, m = cost.shape
    inf = np.inf
    u = np.zeros(n + 1)                 # row potentials, u[0] unused (1-based rows)
    v = np.zeros(m + 1)                 # column potentials; column 0 is the entry row's
    row_of = np.zeros(m + 1, np.int64)  # row assigned to column j (1-based), 0: none
    way = np.zeros(m + 1, np.int64)     # previous column on the shortest path
    dist = np.empty(m + 1)
    used = np.empty(m + 1, np.bool_)
    for i in range(1, n + 1):
        row_of[0] = i
        j0 = 0
        dist[:] = inf
        used[:] = False
        while True:
            used[j0] = True
            i0 = row_of[j0]
            delta, j1 = inf, -1
            for j in range(1, m + 1):
                if not used[j]:
                    r = cost[i0 - 1, j - 1] - u[i0] - v[j]
                    if r < dist[j]:
                        dist[j] = r
                        way[j] = j0
                    if dist[j] < delta:
                        delta, j1 = dist[j], j
            for j in range(m + 1):
                if used[j]:
                    u[row_of[j]] += delta
                    v[j] -= delta
                else:
                    dist[j] -= delta
            j0 = j1
            if row_of[j0] == 0:
                break
        while j0 != 0:                  # flip the path back to the entry row
            j1 = way[j0]
            row_of[j0] = row_of[j1]
            j0 = j1
    col = np.empty(n, np.int64)
    for j in range(1, m + 1):
        if row_of[j] != 0:
            col[row_of[j] - 1] = j - 1
    return col


def linear_sum_assignment(cost):
    """(rows, columns) of a least-cost assignment of the finite 2-D ``cost``: min(n, m)
    pairs, rows increasing (scipy.optimize.linear_sum_assignment's form). Raises
    ValueError for a matrix with a NaN or an infinity."""
    cost = np.asarray(cost, dtype=float)
    if cost.ndim != 2:
        raise ValueError(f"cost has shape {cost.shape} (must be 2-D)")
    if not np.isfinite(cost).all():
        raise ValueError("cost must be finite (a NaN or an infinity was given)")
    n, m = cost.shape
    if n == 0 or m == 0:
        empty = np.zeros(0, np.int64)
        return empty, empty.copy()
    if n <= m:
        return np.arange(n), _columns_of_rows(np.ascontiguousarray(cost))
    # more rows than columns: assign the columns, then list by row
    rows = _columns_of_rows(np.ascontiguousarray(cost.T))
    order = np.argsort(rows, kind="stable")
    return rows[order], order.astype(np.int64)
