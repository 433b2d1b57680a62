"""The linear assignment (chute_analysis.stability.assignment) against
scipy.optimize.linear_sum_assignment, the independent implementation it replaces in the
mode tables, and the eigenvalue pairing of the error estimates (modes._match)."""
import itertools

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment as scipy_assignment

from chute_analysis.stability.assignment import linear_sum_assignment
from chute_analysis.stability.modes import _match


def _shapes(rng, count):
    for _ in range(count):
        yield int(rng.integers(1, 15)), int(rng.integers(1, 15))


def test_continuous_costs_give_scipys_pairs():
    """Random real costs have one optimum almost surely: the same pairs as scipy, for
    square, wide and tall matrices up to 14 x 14 (the charts have 22 or 24 coordinates,
    split by plane)."""
    rng = np.random.default_rng(5)
    for n, m in _shapes(rng, 600):
        cost = rng.normal(size=(n, m)) * 10.0 ** rng.integers(-12, 4)
        r, c = linear_sum_assignment(cost)
        rs, cs = scipy_assignment(cost)
        assert np.array_equal(r, rs) and np.array_equal(c, cs), cost


def test_tied_costs_give_an_optimum_of_scipys_total():
    """Small integer costs tie often: a valid assignment (distinct rows and columns,
    min(n, m) pairs) of the optimal total, which scipy's gives independently."""
    rng = np.random.default_rng(6)
    for n, m in _shapes(rng, 600):
        cost = rng.integers(0, 4, size=(n, m)).astype(float)
        r, c = linear_sum_assignment(cost)
        rs, cs = scipy_assignment(cost)
        assert len(r) == len(c) == min(n, m)
        assert len(set(r.tolist())) == len(r) and len(set(c.tolist())) == len(c)
        assert np.all(np.diff(r) > 0)
        assert cost[r, c].sum() == cost[rs, cs].sum()


def test_small_matrices_reach_the_brute_force_optimum():
    """Every permutation tried (independent of both codes), up to 6 x 6."""
    rng = np.random.default_rng(7)
    for n in range(1, 7):
        for _ in range(20):
            cost = rng.random((n, n))
            best = min(sum(cost[i, p[i]] for i in range(n))
                       for p in itertools.permutations(range(n)))
            r, c = linear_sum_assignment(cost)
            assert cost[r, c].sum() == pytest.approx(best, rel=1e-14)


def test_empty_and_bad_costs():
    r, c = linear_sum_assignment(np.zeros((0, 3)))
    assert len(r) == len(c) == 0
    with pytest.raises(ValueError, match="finite"):
        linear_sum_assignment([[0.0, np.nan], [1.0, 2.0]])
    with pytest.raises(ValueError, match="2-D"):
        linear_sum_assignment([1.0, 2.0])


def test_a_repeated_eigenvalues_partners_do_not_depend_on_the_tie():
    """A double eigenvalue is one cost row twice, so its two partners may come back in
    either order; _match puts them in sorted order. Shuffling the perturbed set (which
    changes how the assignment meets the tie) then gives the same pairing, and the
    error estimate pairs the two perturbed sets' split partners in order."""
    ref = np.array([-1.0, -0.5 + 2.0j, -0.5 - 2.0j, -0.5 + 2.0j, -0.5 - 2.0j, -3.0])
    other = np.array([-1.001, -0.49 + 2.01j, -0.49 - 2.01j, -0.52 + 1.98j, -0.52 - 1.98j,
                      -2.999])
    labels = [None] * len(ref)
    want = _match(ref, labels, other, labels)
    assert want[0] == other[0] and want[5] == other[5]
    assert want[1] == -0.52 + 1.98j and want[3] == -0.49 + 2.01j      # sorted by real part
    rng = np.random.default_rng(8)
    for _ in range(50):
        p = rng.permutation(len(other))
        assert np.array_equal(_match(ref, labels, other[p], labels), want)
    # the copies of a plane pair within their plane only
    planes = ["in", "in", "in", "out", "out", "out"]
    got = _match(ref, planes, other, planes)
    assert got[0] == other[0] and got[3] == other[3]
