"""Eigenvalues, eigenvectors and named modes of a linear system z' = A z.

The report's EIGEN (Hessenberg reduction, double-shift QR) is replaced by LAPACK dgeev
(``scipy.linalg.eig``, left and right vectors). Each real eigenvalue and each conjugate
pair is one :class:`Mode`:

* sigma = Re(lambda) 1/s, omega = |Im(lambda)| rad/s, natural frequency |lambda| rad/s,
  damping ratio zeta = -sigma/|lambda|, period 2 pi/omega s, time to half (sigma < 0) or
  double (sigma > 0) amplitude ln 2/|sigma| s;
* participation factors p_ki = |psi_ik phi_ki| (phi the right, psi the left eigenvector),
  normalised to sum 1 over k per mode. They do not change when a coordinate is rescaled,
  so coordinates of different units can be compared. Summed over the coordinate groups
  of the chart they name the mode after its dominant group;
* structural zeros, the symmetries (horizontal position, heading about the vertical,
  spins of the axisymmetric bodies, and the spin rates they conserve): |lambda| below
  ``zero_tol`` times the spectral radius, or near zero (below) and dominated by one of
  ``symmetry_groups``. At an equilibrium the symmetries give exact zeros; away from one a
  rotational symmetry maps the reference onto a different (moving) state, so its
  eigenvalues are small but not zero (frozen-point values of the order of the rates
  times the mismatch of the chart), hence the second rule;
* resolved: the sign of sigma is known, |sigma| above three times the mode's own
  eigenvalue error estimate (or no estimate was given). An unresolved mode is not a
  structural zero (it may be any mode whose damping is near zero at this point): it
  keeps its name and its numbers, and its ``stable`` is None, "undetermined", which
  :meth:`ModeTable.verdict` reports rather than passing it as stable;
* near-zero: not structural and |lambda| below ``near_zero_tol`` times the spectral
  radius (the altitude mode, slow through the density gradient, is named ``altitude``).

Names: the dominant group, except that an oscillatory mode with a quarter or more of its
participation in ``drift`` (horizontal motion of the payload, which carries most of the
system's mass) is the system ``pendulum`` (it shares the lead with ``canopy swing``, so
the dominant group alone would flip between the two along a locus), and a near-zero
mode led by ``plunge`` is ``altitude``.

With a reflection symmetry S (S orthogonal, S^2 = I, S A = A S; see
:func:`chute_analysis.stability.linearize.planar_symmetry`), A is split into its blocks on the +1
(in-plane) and -1 (out-of-plane) spaces of S before the eigen-decomposition. That keeps
the modes of the two planes apart even where their eigenvalues coincide (at vertical
descent every lateral mode is double), and labels them.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from chute_analysis.stability.assignment import linear_sum_assignment

__all__ = ["Mode", "ModeTable", "analyze", "eigen"]

LN2 = math.log(2.0)
IN_PLANE, OUT_OF_PLANE = "in-plane", "out-of-plane"
# groups whose motion has a plane (the spins and the vertical motion have none)
PLANAR_GROUPS = ("drift", "canopy swing", "payload pitch/yaw", "riser")
# an oscillation with at least this share of horizontal payload motion is the pendulum
PENDULUM_DRIFT_SHARE = 0.25


_GEEV = {}          # (n, vectors) -> (geev, lwork): the LAPACK routine and its workspace


def _geev(a, vectors: bool = True):
    """Eigenvalues (and left, right vectors) of the real square ``a``: the LAPACK dgeev
    call of ``scipy.linalg.eig(a, left=vectors, right=vectors)``, with the same routine,
    workspace and complex-vector assembly, so the same numbers to the last bit, without
    its per-call checks, workspace query and input copy by f2py (together ~0.3 ms of a
    22 x 22 mode table's ~0.6 ms here). Returns w, or (w, vl, vr)."""
    a = np.array(a, dtype=float, order="F")          # LAPACK's own copy, overwritten
    if not np.isfinite(a).all():
        raise ValueError("array must not contain infs or NaNs")
    n = a.shape[0]
    got = _GEEV.get((n, vectors))
    if got is None:
        geev, geev_lwork = scipy.linalg.get_lapack_funcs(("geev", "geev_lwork"), (a,))
        lwork = scipy.linalg.lapack._compute_lwork(geev_lwork, n, compute_vl=vectors,
                                                   compute_vr=vectors)
        got = _GEEV[(n, vectors)] = (geev, lwork)
    geev, lwork = got
    wr, wi, vl, vr, info = geev(a, lwork=lwork, compute_vl=vectors, compute_vr=vectors,
                                overwrite_a=True)
    if info != 0:
        raise scipy.linalg.LinAlgError(f"eig algorithm (geev) did not converge (info {info})")
    w = wr + _I * wi
    if not vectors:
        return w
    pos, neg = (wi > 0.0).tolist(), (wi < 0.0).tolist()
    if not (any(pos) or any(neg)):
        return w, vl, vr
    # dgeev packs a conjugate pair (k, k + 1) as the real and imaginary parts in columns
    # k and k + 1; scipy.linalg.eig's assembly, column by column in its order
    firsts = [k for k in range(n) if pos[k] or (k + 1 < n and neg[k + 1])]
    out = []
    for vin in (vl, vr):
        v = vin.astype(np.complex128)
        vi = v.imag
        for k in firsts:
            vi[:, k] = vin[:, k + 1]
            np.conj(v[:, k], v[:, k + 1])
        out.append(v)
    return w, out[0], out[1]


_I = np.array(1j, dtype="F")


def _blocks(S):
    """Orthonormal bases of the +1 and -1 spaces of the involution S."""
    val, vec = np.linalg.eigh(0.5 * (S + S.T))
    return vec[:, val > 0.0], vec[:, val < 0.0]


def eigen(A, S=None, blocks=None):
    """Eigen-decomposition of A, split by the symmetry S when given.

    ``blocks`` may carry the bases of S's two spaces when already known.

    Returns
    -------
    (eigenvalues, right, left, labels, coupling) : right[:, i] A-eigenvector phi_i,
    left[:, i] with left[:, i]^H A = lambda_i left[:, i]^H, labels[i] the plane
    (``'in-plane'``, ``'out-of-plane'`` or None), and coupling the Frobenius norm of the
    blocks S would have to make zero, relative to |A| (0.0 without S).
    """
    A = np.asarray(A, dtype=float)
    if S is None:
        w, vl, vr = _geev(A)
        return w, vr, vl, [None] * len(w), 0.0
    qp, qm = blocks or _blocks(S)
    ws, vrs, vls, labels = [], [], [], []
    for q, label in ((qp, IN_PLANE), (qm, OUT_OF_PLANE)):
        if q.shape[1] == 0:
            continue
        w, vl, vr = _geev(q.T @ A @ q)
        ws.append(w)
        vrs.append(q @ vr)
        vls.append(q @ vl)
        labels += [label] * len(w)
    coupling = (np.linalg.norm(qp.T @ A @ qm) + np.linalg.norm(qm.T @ A @ qp)) / max(
        np.linalg.norm(A), 1e-300)
    return (np.concatenate(ws), np.concatenate(vrs, axis=1), np.concatenate(vls, axis=1),
            labels, float(coupling))


def _eigvals(A, blocks):
    """Eigenvalues with the same block split as :func:`eigen`, and their labels."""
    if blocks is None:
        w = _geev(A, vectors=False)
        return w, [None] * len(w)
    out, labels = [], []
    for q, label in zip(blocks, (IN_PLANE, OUT_OF_PLANE)):
        if q.shape[1]:
            out.append(_geev(q.T @ A @ q, vectors=False))
            labels += [label] * q.shape[1]
    return np.concatenate(out), labels


def _match(ref, labels, other, other_labels):
    """other's eigenvalues reordered to pair with ref's (same plane, nearest)."""
    out = np.empty_like(ref)
    for label in set(labels):
        i = [k for k, l in enumerate(labels) if l == label]
        j = [k for k, l in enumerate(other_labels) if l == label]
        cost = np.abs(ref[i][:, None] - other[j][None, :])
        r, c = linear_sum_assignment(cost)
        out[np.array(i)[r]] = other[np.array(j)[c]]
    # The copies of a repeated eigenvalue are one cost row twice, so the pairing may give
    # either copy either partner (a tie). Their partners go in sorted order (real part,
    # then imaginary): the two perturbed sets are then paired with each other the same
    # way whichever way each tie went, and a repeated real eigenvalue's split partners
    # are paired in order, the pairing of least difference.
    copies = {}
    for k, key in enumerate(zip(ref.tolist(), labels)):
        copies.setdefault(key, []).append(k)
    for ks in copies.values():
        if len(ks) > 1:
            vals = out[ks]
            out[ks] = vals[np.lexsort((vals.imag, vals.real))]
    return out


@dataclass
class Mode:
    """One real eigenvalue or one conjugate pair (SI: 1/s, rad/s, s).

    Attributes
    ----------
    name : dominant group, with the plane when the reference is planar.
    eigenvalue : lambda (the one with Im >= 0 of a pair).
    sigma, omega : Re(lambda) 1/s and Im(lambda) >= 0 rad/s.
    natural_frequency : |lambda|, rad/s.
    zeta : damping ratio -sigma/|lambda| (None for lambda = 0).
    period_s : 2 pi/omega (None for a real mode).
    time_to_half_s, time_to_double_s : ln 2/|sigma| for sigma < 0 or > 0 (else None).
    participation : share of each group, summing to 1, largest first.
    plane : 'in-plane', 'out-of-plane' or None.
    structural, near_zero : see the module docstring.
    stable : sigma < 0; None for a structural zero (neutral by symmetry) and for an
        unresolved mode (undetermined).
    error_estimate : |lambda(A_delta) - lambda(A_2delta)|/3, 1/s (None if not known).
    vector : the right eigenvector phi (chart coordinates).
    resolved : |sigma| > 3 error_estimate (True without an estimate, and for a structural
        zero, which is neutral by symmetry).
    frozen_sigma : sigma of the same mode at the instantaneous (unfiltered) state, 1/s,
        when the table was linearized about a ripple-filtered reference (else None; see
        :mod:`chute_analysis.stability.ripple`).
    """

    name: str
    eigenvalue: complex
    sigma: float
    omega: float
    natural_frequency: float
    zeta: float | None
    period_s: float | None
    time_to_half_s: float | None
    time_to_double_s: float | None
    participation: dict
    plane: str | None
    structural: bool
    near_zero: bool
    stable: bool | None
    error_estimate: float | None
    vector: np.ndarray = field(repr=False)
    resolved: bool = True
    frozen_sigma: float | None = None

    def to_dict(self) -> dict:
        d = {"name": self.name, "sigma": self.sigma, "omega": self.omega, "zeta": self.zeta,
             "natural_frequency_rad_s": self.natural_frequency, "period_s": self.period_s}
        if self.time_to_half_s is not None:
            d["time_to_half_s"] = self.time_to_half_s
        if self.time_to_double_s is not None:
            d["time_to_double_s"] = self.time_to_double_s
        d.update(participation={k: round(v, 4) for k, v in self.participation.items()},
                 plane=self.plane, structural=self.structural, near_zero=self.near_zero,
                 stable=self.stable, resolved=self.resolved, error_estimate=self.error_estimate)
        if self.frozen_sigma is not None:
            d["frozen_sigma"] = self.frozen_sigma
        return d


@dataclass
class ModeTable:
    """The modes of one linearization (report Fig. A3, with periods, damping and names).

    Attributes
    ----------
    t : time of the reference state, s.
    eigenvalues : all eigenvalues (complex), in the order of ``modes`` with conjugates.
    modes : list of :class:`Mode`, oscillatory and real, fastest first, structural last.
    plane : {'normal_E': [..], 'axisymmetric': bool} when split by a reflection, else None.
    coupling : relative size of the blocks the reflection says are zero (0 without it).
    perturbation : the step rule of the Jacobian, if one.
    parameter : {key: value} of a parameter study, if one.
    reference : what the Jacobian was taken about: ``'instantaneous'`` (the state as the
        run left it) or ``'ripple-filtered'`` (see :mod:`chute_analysis.stability.ripple`).
    reference_note : how the reference was built (window, ripple amplitude), if filtered.
    """

    t: float
    eigenvalues: np.ndarray
    modes: list
    plane: dict | None = None
    coupling: float = 0.0
    perturbation: str | None = None
    parameter: dict | None = None
    reference: str = "instantaneous"
    reference_note: dict | None = None

    def named(self, prefix: str) -> list:
        """The modes whose name starts with ``prefix``."""
        return [m for m in self.modes if m.name.startswith(prefix)]

    def unstable(self) -> list:
        """Non-structural modes whose sigma is resolved and positive."""
        return [m for m in self.modes if not m.structural and m.stable is False]

    def undetermined(self) -> list:
        """Non-structural modes whose sign of sigma the error estimate does not resolve."""
        return [m for m in self.modes if not m.structural and not m.resolved]

    def planes_equal(self, rel: float = 1e-9) -> bool:
        """Every mode named in-plane has an out-of-plane twin with the same eigenvalue
        (to ``rel`` of its size): the two planes of an axisymmetric reference."""
        inplane = [m for m in self.modes if m.name.endswith(", in-plane")]
        return bool(inplane) and all(
            any(o.name == m.name.replace(", in-plane", ", out-of-plane")
                and abs(o.eigenvalue - m.eigenvalue) <= rel * max(1.0, abs(m.eigenvalue))
                for o in self.modes) for m in inplane)

    def verdict(self) -> tuple:
        """(level, text): ``'OK'`` when every non-structural mode decays, else ``'WARN'``
        naming the unstable modes and those whose stability is undetermined."""
        bad, unsure = self.unstable(), self.undetermined()
        if not bad and not unsure:
            return "OK", "all modes stable"
        parts = []
        if bad:
            parts.append("unstable: " + ", ".join(
                f"{m.name} (sigma {m.sigma:+.3g} 1/s, omega {m.omega:.3g} rad/s)" for m in bad))
        if unsure:
            parts.append("undetermined: " + ", ".join(
                f"{m.name} (sigma {m.sigma:+.2g} +- {3.0 * m.error_estimate:.2g} 1/s)"
                for m in unsure))
        return "WARN", "; ".join(parts)

    def to_dict(self) -> dict:
        d = {"t": self.t,
             "eigenvalues": [[float(v.real), float(v.imag)] for v in self.eigenvalues],
             "modes": [m.to_dict() for m in self.modes]}
        if self.plane is not None:
            d["plane"] = self.plane
            d["plane_coupling"] = self.coupling
        if self.perturbation is not None:
            d["perturbation"] = self.perturbation
        if self.parameter is not None:
            d["parameter"] = self.parameter
        d["reference"] = self.reference
        if self.reference_note is not None:
            d["reference_note"] = self.reference_note
        return d

    def format_table(self) -> str:
        """A text table, one line per mode: the eigenvalue, damping, period, the time to
        half or double amplitude, the eigenvalue error estimate and the two largest
        participation shares."""
        head = f"t = {self.t:.3f} s  reference: {self.reference}"
        if self.reference_note and "ripple_amplitude_rad" in self.reference_note:
            head += (f" (riser ripple {math.degrees(self.reference_note['ripple_amplitude_rad']):.2f}"
                     " deg removed)")
        if self.parameter:
            head += "  " + ", ".join(f"{k} = {v:g}" for k, v in self.parameter.items())
        if self.plane is not None:
            n = self.plane["normal_E"]
            head += (f"  planar, plane normal (E) = ({n[0]:.3f}, {n[1]:.3f}, {n[2]:.3f})"
                     + (" [axisymmetric: E x-z plane taken]" if self.plane["axisymmetric"] else ""))
        frozen = any(m.frozen_sigma is not None for m in self.modes)
        lines = [head,
                 f"{'mode':<32} {'sigma 1/s':>11} {'omega rad/s':>11} {'zeta':>7} "
                 f"{'period s':>9} {'half|double s':>14} {'error 1/s':>9}"
                 + (f" {'instant. 1/s':>12}" if frozen else "") + "  share"]
        for m in self.modes:
            per = "-" if m.period_s is None else f"{m.period_s:.3f}"
            zeta = "-" if m.zeta is None else f"{m.zeta:.4f}"
            if m.time_to_half_s is not None:
                th = f"half {m.time_to_half_s:.4g}"
            elif m.time_to_double_s is not None:
                th = f"double {m.time_to_double_s:.4g}"
            else:
                th = "-"
            err = "-" if m.error_estimate is None else f"{m.error_estimate:.1e}"
            flag = (" [structural]" if m.structural else " [undetermined]" if not m.resolved
                    else " [near zero]" if m.near_zero else "")
            share = ", ".join(f"{k} {v:.2f}" for k, v in list(m.participation.items())[:2])
            inst = ("" if not frozen else f" {'-':>12}" if m.frozen_sigma is None
                    else f" {m.frozen_sigma:>12.4e}")
            lines.append(f"{m.name + flag:<32} {m.sigma:>11.4e} {m.omega:>11.4f} {zeta:>7} "
                         f"{per:>9} {th:>14} {err:>9}{inst}  {share}")
        return "\n".join(lines)


@functools.lru_cache(maxsize=16)
def _group_matrix(groups: tuple) -> tuple:
    """(group names in first-seen order, membership matrix [group, coordinate] of 0/1)."""
    names = sorted(set(groups), key=groups.index)
    member = np.array([[g == h for h in groups] for g in names], dtype=float)
    member.flags.writeable = False
    return names, member


def analyze(A, *, t: float = 0.0, groups=None, symmetry=None, perturbed=None, plane=None,
            perturbation=None, parameter=None, symmetry_groups=(), zero_tol: float = 1e-6,
            near_zero_tol: float = 1e-3) -> ModeTable:
    """The modes of z' = A z.

    Parameters
    ----------
    A : (n, n) real matrix.
    t : time the matrix belongs to, s.
    groups : group name of each coordinate (default: ``x0``, ``x1``, ...).
    symmetry : reflection S commuting with A (optional), see the module docstring.
    perturbed : (A_delta, A_2delta), the two finite-difference matrices, for the
        eigenvalue error estimates (optional).
    plane, perturbation, parameter : recorded in the table.
    symmetry_groups : groups whose near-zero modes are structural.
    zero_tol, near_zero_tol : relative to the spectral radius, see the module docstring.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    groups = tuple(groups) if groups is not None else tuple(f"x{k}" for k in range(n))
    blocks = None if symmetry is None else _blocks(symmetry)
    w, vr, vl, labels, coupling = eigen(A, symmetry, blocks)
    err = None
    if perturbed is not None:
        w1, l1 = _eigvals(perturbed[0], blocks)
        w2, l2 = _eigvals(perturbed[1], blocks)
        err = np.abs(_match(w, labels, w1, l1) - _match(w, labels, w2, l2)) / 3.0
    radius = float(np.max(np.abs(w))) if n else 0.0
    names, member = _group_matrix(groups)
    P = np.abs(np.conj(vl) * vr)                    # P[k, i] = |psi_ik phi_ki|
    total = P.sum(axis=0)
    P = np.where(total > 0.0, P / np.where(total > 0.0, total, 1.0), 1.0 / n)
    shares = (member @ P).T                         # [mode][group]
    # each mode's groups, largest share first (a stable sort: ties in group order)
    ranks = np.argsort(-shares, axis=1, kind="stable").tolist()
    shares = shares.tolist()
    modes = []
    for i, lam in enumerate(w.tolist()):
        if lam.imag < 0.0:
            continue
        row = shares[i]
        share = {names[j]: row[j] for j in ranks[i]}
        top = names[ranks[i][0]]
        mag = abs(lam)           # scalar abs: np.abs of the array differs in the last bit
        e_i = None if err is None else float(err[i])
        near_zero = mag <= near_zero_tol * radius
        structural = mag <= zero_tol * radius or (near_zero and top in symmetry_groups)
        near_zero = near_zero and not structural
        resolved = e_i is None or abs(lam.real) > 3.0 * e_i
        name = top
        if top == "plunge" and near_zero:
            name = "altitude"
        elif lam.imag > 0.0 and share.get("drift", 0.0) >= PENDULUM_DRIFT_SHARE:
            name = "pendulum"
        if labels[i] is not None and (top in PLANAR_GROUPS or name == "pendulum"):
            name = f"{name}, {labels[i]}"
        sigma, omega = float(lam.real), float(lam.imag)
        modes.append(Mode(
            name=name, eigenvalue=complex(lam), sigma=sigma, omega=omega,
            natural_frequency=float(mag), zeta=(-sigma / mag if mag > 0.0 else None),
            period_s=(2.0 * math.pi / omega if omega > 0.0 else None),
            time_to_half_s=(LN2 / -sigma if sigma < 0.0 else None),
            time_to_double_s=(LN2 / sigma if sigma > 0.0 else None),
            participation=share, plane=labels[i], structural=bool(structural),
            near_zero=bool(near_zero),
            stable=(None if structural or not resolved else sigma < 0.0),
            error_estimate=e_i, vector=vr[:, i], resolved=bool(resolved or structural)))
    modes.sort(key=lambda m: (m.structural, -m.natural_frequency))
    order = []
    for m in modes:
        order.append(m.eigenvalue)
        if m.omega > 0.0:
            order.append(m.eigenvalue.conjugate())
    return ModeTable(t=float(t), eigenvalues=np.array(order), modes=modes, plane=plane,
                     coupling=coupling, perturbation=perturbation, parameter=parameter)
