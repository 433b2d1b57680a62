"""A sensor channel's errors: white noise, bias instability, bias random walk, turn-on bias.

Each axis of a sensor reads truth + e(t) with (IEEE Std 952-1997's error terms)

    e(t) = b0 + b_gm(t) + b_rw(t) + w(t)

* ``b0``, the turn-on bias: drawn once at power-on from N(0, ``turn_on_bias``^2) and held
  (the datasheets' bias repeatability).
* ``b_gm``, the bias instability: a first-order Gauss-Markov process of correlation time
  T = ``bias_correlation_time_s``, started stationary, advanced exactly between samples
  (b' = phi b + sqrt(1 - phi^2) sigma xi, phi = exp(-dt / T)). Its Allan deviation rises to
  a maximum of :data:`GM_ADEV_PEAK` sigma at tau = :data:`GM_ADEV_PEAK_TAU` T and falls
  off beyond: ``bias_instability`` is that maximum (read as the datasheets' "in-run
  bias stability"), so sigma = bias_instability / GM_ADEV_PEAK. A real sensor's curve
  has a flat floor there (flicker noise) and rises later (rate random walk); this one
  falls again as 1/sqrt(tau) beyond the hump unless ``random_walk`` is set, so the
  minimum of an hours-long Allan curve lies below bias_instability (bench/sensors.py:
  2.3-3.2 deg/h at 44 min for the ADIS16470 grade's 8 deg/h).
* ``b_rw``, the bias random walk (rate random walk), density K: b' = b + K sqrt(dt) xi,
  Allan deviation K sqrt(tau / 3); starts at 0.
* ``w``, white noise of density N (unit/sqrt(Hz)): sigma = N / sqrt(dt) per sample of
  period dt, Allan deviation N / sqrt(tau) (angle or velocity random walk).

Every sample draws one row of 3 x axes standard normals (white, Gauss-Markov, random
walk) from the sensor's own generator, so a run gives the same errors whether its samples
are drawn one at a time (the node) or many at once (a batch run); numpy's generators fill
a block row by row as successive draws would.
"""
from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from chute_common.jit import jit

__all__ = ["ErrorModel", "ErrorProcess", "GM_ADEV_PEAK", "GM_ADEV_PEAK_TAU",
           "sensor_generator", "gauss_markov_adev"]

# max over x = tau / T of sqrt((2x - 3 + 4 e^-x - e^-2x) / x^2), the Gauss-Markov process'
# Allan deviation per unit sigma (see gauss_markov_adev), found numerically
GM_ADEV_PEAK = 0.6173642831444409
GM_ADEV_PEAK_TAU = 1.8926177072189478


@dataclass(frozen=True)
class ErrorModel:
    """The error parameters of one sensor quantity, per axis (arrays of the axes' count),
    in the quantity's unit u: ``noise_density`` u/sqrt(Hz), ``bias_instability`` u,
    ``bias_correlation_time_s`` s, ``random_walk`` u sqrt(Hz)/s... i.e. u/sqrt(s) per
    second (u/s/sqrt(Hz)), ``turn_on_bias`` u (1 sigma), ``range`` u (readings saturate at
    +-range; inf: none)."""

    noise_density: np.ndarray
    bias_instability: np.ndarray
    bias_correlation_time_s: float
    random_walk: np.ndarray
    turn_on_bias: np.ndarray
    range: np.ndarray

    @property
    def axes(self) -> int:
        return len(self.noise_density)

    @property
    def gauss_markov_sigma(self) -> np.ndarray:
        """Steady-state standard deviation of the Gauss-Markov bias, u."""
        return np.asarray(self.bias_instability) / GM_ADEV_PEAK

    def white_sigma(self, period_s: float) -> np.ndarray:
        """Standard deviation of the white noise of one sample of period ``period_s``, u."""
        return np.asarray(self.noise_density) / math.sqrt(period_s)

    def variance(self, period_s: float) -> np.ndarray:
        """Variance of one reading's error about the truth at the sensor's start, per
        axis, u^2: white + Gauss-Markov + turn-on (the random walk starts at 0)."""
        return (self.white_sigma(period_s) ** 2 + self.gauss_markov_sigma ** 2
                + np.asarray(self.turn_on_bias) ** 2)


def gauss_markov_adev(tau_s, sigma, correlation_time_s):
    """Allan deviation of a stationary first-order Gauss-Markov process (standard
    deviation sigma, correlation time T) at averaging times tau (s):
    sigma sqrt((2x - 3 + 4 e^-x - e^-2x)) / x, x = tau / T (from its autocorrelation
    sigma^2 e^(-|t|/T): Var of a tau-average minus the covariance of neighbours)."""
    x = np.asarray(tau_s, dtype=float) / correlation_time_s
    return sigma * np.sqrt(np.maximum(2 * x - 3 + 4 * np.exp(-x) - np.exp(-2 * x), 0.0)) / x


def sensor_generator(seed: int, sensor: str) -> np.random.Generator:
    """The random generator of one sensor of a run: seeded by the run's sensor seed and
    the sensor's name, so each sensor has its own stream and adding or removing one
    changes no other."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), zlib.crc32(sensor.encode())]))


@jit
def _recursion(start, phi, increments, out):
    """out[k] = phi out[k-1] + increments[k], out[-1] = start, per column."""
    for j in range(increments.shape[1]):
        b = start[j]
        for k in range(increments.shape[0]):
            b = phi * b + increments[k, j]
            out[k, j] = b


@jit
def readings_rows(truth, errors, limit, out):
    """out = truth + errors, saturated at +-limit per column (``np.clip``: NaN stays NaN)."""
    for k in range(truth.shape[0]):
        for j in range(truth.shape[1]):
            v = truth[k, j] + errors[k, j]
            if v < -limit[j]:
                v = -limit[j]
            elif v > limit[j]:
                v = limit[j]
            out[k, j] = v


class ErrorProcess:
    """The errors of one sensor quantity sampled every ``period_s`` (s), stateful: each
    :meth:`draw` continues where the last one stopped."""

    def __init__(self, model: ErrorModel, period_s: float, rng: np.random.Generator):
        if not period_s > 0:
            raise ValueError(f"period_s = {period_s!r} (must be > 0)")
        self.model, self.period_s, self.rng = model, float(period_s), rng
        n = model.axes
        self._white = model.white_sigma(period_s)
        sigma = model.gauss_markov_sigma
        self._phi = math.exp(-self.period_s / model.bias_correlation_time_s)
        self._gm_step = sigma * math.sqrt(1.0 - self._phi ** 2)
        self._rw_step = np.asarray(model.random_walk) * math.sqrt(self.period_s)
        start = rng.standard_normal(2 * n)
        self.turn_on = start[:n] * np.asarray(model.turn_on_bias)
        self.gm = start[n:] * sigma                      # stationary from the start
        self.rw = np.zeros(n)
        self._ahead = np.empty((0, n))   # errors drawn, served from row _next on
        self._next = 0
        self.limit = np.array(model.range, dtype=float).reshape(n)   # saturation, u

    AHEAD = 256
    """Samples drawn at a time: a run takes a step's few samples at a time, and each draw
    costs the generator call and two compiled recursions (~30 us) whatever its size."""

    def draw(self, count: int) -> np.ndarray:
        """The errors of the next ``count`` samples, (count, axes), u. The biases of a
        sample are those after its own step (the first sample's Gauss-Markov bias is one
        step from the stationary start). Served from errors drawn :attr:`AHEAD` samples
        at a time: the same values however the samples are chunked."""
        out = self.ahead(count)[:count]
        self.served(count)
        return out

    def ahead(self, count: int) -> np.ndarray:
        """The errors of at least the next ``count`` samples (rows, axes), not yet served:
        a kernel takes the rows it uses and :meth:`served` says how many."""
        left = len(self._ahead) - self._next
        if left < count:
            more = self._generate(max(self.AHEAD, count - left))
            self._ahead = np.vstack([self._ahead[self._next:], more])
            self._next = 0
        return self._ahead[self._next:]

    def served(self, count: int) -> None:
        """The next ``count`` samples' errors (of :meth:`ahead`) are used."""
        self._next += count

    def _generate(self, count: int) -> np.ndarray:
        """The next ``count`` samples' errors from the generator and the held biases."""
        n = self.model.axes
        z = self.rng.standard_normal((count, 3 * n))
        # the recursions b_k = phi b_(k-1) + g z_k from the held biases: the same
        # operations in the same order however the samples are chunked
        gm = np.empty((count, n))
        rw = np.empty((count, n))
        _recursion(self.gm, self._phi, self._gm_step * z[:, n:2 * n], gm)
        _recursion(self.rw, 1.0, self._rw_step * z[:, 2 * n:], rw)
        if count:
            self.gm, self.rw = gm[-1].copy(), rw[-1].copy()
        return gm + rw + self.turn_on + self._white * z[:, :n]

    def apply(self, truth) -> np.ndarray:
        """Readings (count, axes) of the true values (count, axes): truth + errors,
        saturated at +-range."""
        truth = np.ascontiguousarray(truth, dtype=float).reshape(-1, self.model.axes)
        out = np.empty(truth.shape)
        readings_rows(truth, self.draw(len(truth)), self.limit, out)
        return out
