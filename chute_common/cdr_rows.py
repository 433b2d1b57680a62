"""Fixed-layout CDR messages written by compiled code: exact stamps, and a template's
header stamp and doubles written into a byte row.

A message whose strings and sequence lengths do not change (a sensor's reading, a pose,
an odometry) is a template (:mod:`chute_common.messages` builds it once with its CDR
writer) whose header stamp and doubles change from one message to the next. Kernels that
compute many readings at once (:mod:`chute_sim.sensors`) write them into copies of their
templates here, row by row, instead of one ``struct`` call per message: the same
little-endian IEEE bytes (written in the platform's own order, so this module refuses to
import on a big-endian one), the stamp the same exact nanoseconds as
:func:`chute_common.messages.to_ns`.
"""
from __future__ import annotations

import math
import sys

import numpy as np

from chute_common.jit import jit

__all__ = ["SPLIT", "ns_of", "stamps_rows", "put_stamp", "put_doubles", "split_rows"]

if sys.byteorder != "little":       # put_stamp and put_doubles write native bytes; CDR_LE
    raise ImportError("chute_common.cdr_rows writes little-endian CDR in the platform's "
                      f"byte order, and this platform is {sys.byteorder}-endian")
SPLIT = 134217729.0          # 2**27 + 1: Veltkamp's split of a double into two halves
_NS_PER_S = 1_000_000_000
_INT32_MIN, _INT32_MAX = -2**31, 2**31 - 1


@jit
def ns_of(t):
    """Time t (s) as integer ns, exact (the float's binary value times 1e9, rounded half to
    even) for 0 <= t < 2**31; -1 for any other t (NaN too), which the caller converts by
    :func:`chute_common.messages.to_ns`.

    t = s + f with s = floor(t), f = t - s (both exact); f 1e9 is the rounded product p
    plus its exact error e (Dekker's two-product on Veltkamp halves), so round(f 1e9) half
    to even is rint(p), moved by one only where p is a tie that e breaks."""
    if not (t >= 0.0 and t < 2147483648.0):
        return -1
    sec = math.floor(t)
    frac = t - sec
    p = frac * 1e9
    cf = SPLIT * frac
    a_hi = cf - (cf - frac)
    a_lo = frac - a_hi
    b_hi, b_lo = 1e9, 0.0                # 1e9 < 2**30 splits into itself
    e = ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo
    r = np.rint(p)                       # half to even on p; |p - r| <= 0.5 exactly
    d = p - r
    if d == 0.5 and e > 0.0:
        r += 1.0
    elif d == -0.5 and e < 0.0:
        r -= 1.0
    return np.int64(sec) * _NS_PER_S + np.int64(r)


@jit
def stamps_rows(t):
    """:func:`ns_of` of every time t (n,), s: int64 ns, -1 where the caller converts."""
    out = np.empty(t.shape[0], dtype=np.int64)
    for k in range(t.shape[0]):
        out[k] = ns_of(t[k])
    return out


@jit
def put_stamp(row, ns):
    """Write stamp ``ns`` (int ns) as a header's sec (int32) and nanosec (uint32) at body
    offset 0 of the message ``row`` (uint8, encapsulation first)."""
    sec = ns // _NS_PER_S               # floor, as divmod
    nsec = ns - sec * _NS_PER_S
    if sec < _INT32_MIN or sec > _INT32_MAX:
        raise ValueError("stamps must fit int32 seconds (|t| < 2**31 s)")
    s = sec & 0xFFFFFFFF
    for i in range(4):
        row[4 + i] = (s >> (8 * i)) & 0xFF
        row[8 + i] = (nsec >> (8 * i)) & 0xFF


@jit
def put_doubles(row, at, values):
    """Write the doubles ``values`` (contiguous, (k,)) at byte ``at`` of ``row`` (uint8)."""
    row[at:at + 8 * values.shape[0]] = values.view(np.uint8)


def split_rows(rows) -> list[bytes]:
    """The messages of a (n, size) uint8 array, one bytes object per row."""
    n, size = rows.shape
    flat = rows.tobytes()
    return [flat[i:i + size] for i in range(0, n * size, size)]
