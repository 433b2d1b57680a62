"""The IMU: body rates and specific force at the sensor, with its grade's errors.

An IMU fixed in the payload at ``position_m`` (payload frame, REP-103 axes: x forward,
z toward the nose) with its axes along the payload's reads

    omega_m = omega + e_gyro                 (rad/s, payload frame)
    f_m     = f_cm + alpha x r + omega x (omega x r) + e_accel      (m/s^2)

where f_cm is the specific force at the payload CM (what an accelerometer there reads:
+g up the axis in steady descent), alpha the angular acceleration and r = ``position_m``
(rigid-body kinematics). The message is a raw IMU's sensor_msgs/Imu in frame ``imu``:
no orientation (its covariance element 0 is -1, as Imu.msg asks of a sensor without an
orientation estimate: the true attitude is on /chute/payload/odom and /tf), each
covariance the diagonal of the errors' variance about the truth (white noise at the rate,
bias instability, turn-on bias).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute_common import messages as M
from chute_common.cdr_rows import split_rows

from chute_sim.sensors.kinematics import imu_rows, specific_force_rows
from chute_sim.sensors.noise import ErrorModel, ErrorProcess, sensor_generator
from chute_sim.sensors.readings import imu_messages

__all__ = ["ImuSpec", "Imu", "FRAME", "TOPIC", "specific_force_at"]

FRAME = "imu"
TOPIC = "/chute/payload/imu"


@dataclass(frozen=True)
class ImuSpec:
    """An IMU: rate (Hz), place on the payload (m, payload frame), the two error models
    (rad/s and m/s^2 per axis) and the grade they came from."""

    grade: str
    rate_hz: float
    position_m: tuple
    gyro: ErrorModel
    accel: ErrorModel

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz


def specific_force_at(f_cm, omega, alpha, r):
    """Specific force (n, 3) at the point r (3,) of a rigid body whose CM has specific force
    f_cm (n, 3), with angular velocity omega and angular acceleration alpha (n, 3), all in
    body axes (m/s^2, rad/s, rad/s^2, m)."""
    return specific_force_rows(np.asarray(f_cm, dtype=float).reshape(-1, 3),
                               np.asarray(omega, dtype=float).reshape(-1, 3),
                               np.asarray(alpha, dtype=float).reshape(-1, 3),
                               np.asarray(r, dtype=float))


class Imu:
    """An IMU of a run: its error processes, and its readings and messages."""

    name = "imu"
    topic = TOPIC
    frame = FRAME

    def __init__(self, spec: ImuSpec, seed: int):
        self.spec = spec
        self.gyro = ErrorProcess(spec.gyro, spec.period_s, sensor_generator(seed, "imu.gyro"))
        self.accel = ErrorProcess(spec.accel, spec.period_s, sensor_generator(seed, "imu.accel"))
        self._gyro_cov = tuple(np.diag(spec.gyro.variance(spec.period_s)).reshape(-1).tolist())
        self._accel_cov = tuple(np.diag(spec.accel.variance(spec.period_s)).reshape(-1).tolist())
        self._r = np.array(spec.position_m, dtype=float)
        template, self._at = M.sensor_layout("imu_cov", FRAME, self._gyro_cov,
                                             self._accel_cov)
        self._template = np.frombuffer(template, dtype=np.uint8)

    def measure(self, omega, f_cm, alpha):
        """Readings (rates (n, 3) rad/s, specific forces (n, 3) m/s^2) of the true body
        rates, CM specific forces and angular accelerations (n, 3), payload frame."""
        truth = np.column_stack([np.asarray(v, dtype=float).reshape(-1, 3)
                                 for v in (omega, alpha, f_cm)])
        out = self._readings(truth)
        return out[:, 0:3], out[:, 3:6]

    def _readings(self, truth):
        n = len(truth)
        return imu_rows(truth, self._r, self.gyro.draw(n), self.accel.draw(n),
                         self.gyro.limit, self.accel.limit)

    def messages(self, t_s, omega_m, f_m) -> list:
        """The sensor_msgs/Imu bytes of readings at times t_s (n,)."""
        return self.pack(M.stamps_ns(np.asarray(t_s, dtype=float).reshape(-1)), omega_m, f_m)

    def pack(self, ns, omega_m, f_m) -> list:
        """The sensor_msgs/Imu bytes of readings stamped ns (n,) int64."""
        return M.imu_cov_bytes_many(ns, FRAME, omega_m, f_m, self._gyro_cov, self._accel_cov)

    def items(self, bit: int, truth, mask, t, ns) -> list:
        """(topic, publication ns, stamp ns, bit, bytes) of the samples whose ``mask``
        (n,) has ``bit`` set, of a :class:`~chute_sim.sensors.truth.PayloadTruth` stamped
        ns (n,) (SensorSuite.messages): one compiled call, the bytes of :meth:`pack`."""
        n = len(ns)
        rows, out = imu_messages(truth.table, mask, bit, ns, self._r, self.gyro.ahead(n),
                                 self.accel.ahead(n), self.gyro.limit, self.accel.limit,
                                 self._template, self._at)
        self.gyro.served(len(rows))
        self.accel.served(len(rows))
        return [(TOPIC, k, k, bit, b) for k, b in zip(ns[rows].tolist(), split_rows(out))]
