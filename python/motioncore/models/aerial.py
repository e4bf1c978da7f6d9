"""6-DOF vehicles: :class:`RigidBody`, :class:`Quadrotor`, :class:`FixedWing`.

Conventions (docs/conventions.md, "Frames" and "Quaternions"): NED world, FRD body, gravity
``+m g`` along down, rotor thrust along body ``-z``. Quaternions are unit Hamilton, stored
scalar-last ``[x, y, z, w]`` (as scipy and RotorPy), rotating body to world; the integrators
renormalize the quaternion after every step. Euler angles are ZYX ``(roll, pitch, yaw)``; the
Euler-rate matrix is singular at ``pitch = +-90 deg`` (states within ``|cos theta| < 1e-6``
are rejected). States whose quaternion norm differs from 1 by more than ``1e-6`` are
rejected (``ValueError``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from motioncore import config as _cfg
from motioncore.errors import InvalidArgumentError, NonFiniteError, ShapeError
from motioncore.models.base import MotionModel

__all__ = ["FixedWing", "Quadrotor", "RigidBody", "euler_from_quat", "quat_from_euler",
           "rotation_from_quat"]

Array = NDArray[np.float64]


def quat_from_euler(roll: float, pitch: float, yaw: float) -> Array:
    """Unit quaternion ``[x, y, z, w]`` of ZYX Euler angles (rad)."""
    sf, cf = np.sin(roll / 2), np.cos(roll / 2)
    st, ct = np.sin(pitch / 2), np.cos(pitch / 2)
    sp, cp = np.sin(yaw / 2), np.cos(yaw / 2)
    return np.array([
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
        cf * ct * cp + sf * st * sp,
    ])


def euler_from_quat(q: ArrayLike) -> Array:
    """ZYX Euler angles ``(roll, pitch, yaw)`` (rad) of quaternions ``[..., 4]``."""
    q = np.asarray(q, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def rotation_from_quat(q: ArrayLike) -> Array:
    """Rotation matrices ``[..., 3, 3]`` (body to world) of unit quaternions ``[..., 4]``
    stored ``[x, y, z, w]``; the quaternions are normalized first (a zero one is a
    ``ValueError``). The Hamilton convention of Siciliano et al. (2009), eq. 2.33."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (4,):
        raise InvalidArgumentError(
            f"q: expected quaternions of shape (..., 4), got shape {q.shape}")
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(n)) or np.any(n == 0.0):
        raise NonFiniteError("q: expected finite quaternions of non-zero norm")
    x, y, z, w = np.moveaxis(q / n, -1, 0)
    r = np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    ], axis=-1)
    return r.reshape(q.shape[:-1] + (3, 3))


class _Vehicle(MotionModel):
    @property
    def mass(self) -> float:
        """Mass (kg)."""
        return float(self._config.mass)  # type: ignore[attr-defined]

    @property
    def inertia(self) -> Array:
        """Inertia tensor (3, 3) about the centre of mass, body FRD (kg m^2)."""
        return np.array(self._config.inertia, dtype=np.float64)  # type: ignore[attr-defined]


class RigidBody(_Vehicle):
    """6-DOF rigid body in one of three standard forms (docs/models/aerial.md, "Rigid body";
    Beard & McLain 2012, ch. 3).

    ``RigidBody(mass=..., inertia=3x3, form="mixed", attitude="quaternion", gravity=0)``.

    State ``[p (3), v (3), attitude (4: [x, y, z, w] or 3: roll, pitch, yaw), omega (3)]``
    with ``p`` in NED and, by form: ``"inertial"``: ``v`` and ``omega`` in NED
    (``v_I``, ``omega_I``, with ``d/dt(J_I omega_I) = M_I``); ``"mixed"`` (default): ``v`` in
    NED, ``omega`` in body FRD; ``"body"``: ``v`` and ``omega`` in body FRD
    (``m v_B' + omega x m v_B = F_B``). Inputs ``[F (3), M (3)]``: force and moment in the
    body frame (N, N m); gravity ``m g`` along down is added (``gravity`` default 0).
    Disturbance: a body-frame wrench ``[F_e, M_e]`` added to the input.
    """

    config_class = _cfg.RigidBodyConfig

    @property
    def form(self) -> str:
        """"inertial", "mixed" or "body"."""
        return str(self._config.form)  # type: ignore[attr-defined]

    @property
    def attitude(self) -> str:
        """"quaternion" or "euler"."""
        return str(self._config.attitude)  # type: ignore[attr-defined]


class Quadrotor(_Vehicle):
    """Quadrotor: four rotors on a mixed-form quaternion rigid body (docs/models/aerial.md,
    "Quadrotor"; Mellinger & Kumar 2011).

    State ``[p (3, NED), v (3, NED), q (4, [x, y, z, w]), omega (3, body)]`` (13), plus the
    rotor speeds ``w_1..w_4`` (rad/s) with ``motor_lag = tau > 0`` (17).

    - rotors at ``r_i = L (cos a_i, sin a_i, 0)`` in FRD, ``a_i`` from body x toward body y.
      ``layout="x"``: ``a = (45, -45, -135, 135) deg`` (numbering 1 front-right,
      2 front-left, 3 back-left, 4 back-right); ``"+"``: ``(0, -90, 180, 90) deg``
      (front, left, back, right); or any ``arm_angles`` (rad);
    - ``T_i = k_f w_i^2`` along body ``-z``, drag torque ``Q_i = k_m w_i^2``; ``spin_i = +1``
      for a rotor turning clockwise seen from above, whose reaction yaw moment on the body
      is ``-spin_i Q_i`` (default ``(-1, 1, -1, 1)``, the Crazyflie's);
    - rotor drag ``D_i = -k_d w_i (v_i,x, v_i,y, 0)`` (``rotor_drag = k_d``, local airspeed
      ``v_i = v_air + omega x r_i``) and body drag ``D_B = -c (.) |v_air| v_air``
      (``body_drag = c``), both in body axes, with ``v_air = R^T (v - wind)``;
    - ``inputs="thrusts"`` (default, N), ``"speeds"`` (rad/s) or ``"wrench"``
      ``[T, M_x, M_y, M_z]`` through :attr:`mixing_inverse`;
    - disturbance: the wind (NED, m/s), acting through the drag terms;
    - the dynamics never clip: :meth:`saturate` reports commands beyond
      ``[rotor_speed_min, rotor_speed_max]``.
    """

    config_class = _cfg.QuadrotorConfig

    @property
    def k_f(self) -> float:
        """Thrust coefficient (N s^2/rad^2)."""
        return float(self._config.k_f)  # type: ignore[attr-defined]

    @property
    def k_m(self) -> float:
        """Yaw-moment coefficient (N m s^2/rad^2)."""
        return float(self._config.k_m)  # type: ignore[attr-defined]

    @property
    def arm_angles(self) -> Array:
        """Arm angles (rad) from body x toward body y."""
        c = self._config
        if c.arm_angles is not None:  # type: ignore[attr-defined]
            return np.array(c.arm_angles, dtype=np.float64)  # type: ignore[attr-defined]
        deg = (45.0, -45.0, -135.0, 135.0) if c.layout == "x" else (0.0, -90.0, 180.0, 90.0)  # type: ignore[attr-defined]
        return np.radians(deg)

    @property
    def rotor_positions(self) -> Array:
        """Rotor positions ``r_i`` (4, 3), body FRD (m)."""
        a = self.arm_angles
        arm = float(self._config.arm_length)  # type: ignore[attr-defined]
        return np.stack([arm * np.cos(a), arm * np.sin(a), np.zeros(4)], axis=1)

    @property
    def spin(self) -> Array:
        """Spin directions (+1 clockwise seen from above)."""
        return np.array(self._config.spin, dtype=np.float64)  # type: ignore[attr-defined]

    @property
    def mixing_matrix(self) -> Array:
        """``A`` with ``[T, M_x, M_y, M_z] = A [T_1, ..., T_4]``."""
        r = self.rotor_positions
        return np.array([np.ones(4), -r[:, 1], r[:, 0], -self.spin * self.k_m / self.k_f])

    @property
    def mixing_inverse(self) -> Array:
        """``A^-1``: rotor thrusts of a collective thrust and body moments."""
        return np.asarray(np.linalg.inv(self.mixing_matrix), dtype=np.float64)

    def mix(self, thrusts: ArrayLike) -> Array:
        """Collective thrust and body moments ``[T, M]`` of rotor thrusts ``(..., 4)``."""
        return np.asarray(thrusts, dtype=float) @ self.mixing_matrix.T

    def unmix(self, wrench: ArrayLike) -> Array:
        """Rotor thrusts ``(..., 4)`` of ``[T, M_x, M_y, M_z]``."""
        return np.asarray(wrench, dtype=float) @ self.mixing_inverse.T

    @property
    def hover_thrust(self) -> float:
        """Per-rotor hover thrust ``m g / 4`` (N)."""
        return self.mass * float(self._config.gravity) / 4.0  # type: ignore[attr-defined]

    @property
    def hover_speed(self) -> float:
        """Hover rotor speed ``sqrt(m g / (4 k_f))`` (rad/s)."""
        return float(np.sqrt(self.hover_thrust / self.k_f))

    def hover_input(self) -> Array:
        """The input that holds hover, in this model's input units."""
        inputs = self._config.inputs  # type: ignore[attr-defined]
        if inputs == "speeds":
            return np.full(4, self.hover_speed)
        if inputs == "wrench":
            return np.array([4 * self.hover_thrust, 0.0, 0.0, 0.0])
        return np.full(4, self.hover_thrust)

    def hover_state(self, position: ArrayLike = (0.0, 0.0, 0.0), yaw: float = 0.0) -> Array:
        """A hover state at ``position`` (NED) with heading ``yaw``."""
        x = np.zeros(self.nx)
        x[:3] = np.asarray(position, dtype=float)
        x[6:10] = quat_from_euler(0.0, 0.0, yaw)
        if self.nx == 17:
            x[13:] = self.hover_speed
        return x

    def saturate(self, u: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
        """Clip commands ``(..., 4)`` to the rotor limits: returns the saturated commands
        (same units as the inputs) and a boolean ``(..., 4)`` flag per rotor that is True
        where a rotor command was outside ``[rotor_speed_min, rotor_speed_max]`` (as
        thrusts ``k_f w^2``). Rotor speeds must be finite (``ValueError``)."""
        c = self._config
        u = np.asarray(u, dtype=float)
        if u.shape[-1:] != (4,):
            raise ShapeError(f"u: expected shape (..., 4), got {u.shape}")
        if not np.all(np.isfinite(u)):
            raise NonFiniteError("u: rotor commands must be finite")
        wmin = float(c.rotor_speed_min)  # type: ignore[attr-defined]
        wmax = c.rotor_speed_max  # type: ignore[attr-defined]
        wmax = np.inf if wmax is None else float(wmax)
        if c.inputs == "speeds":  # type: ignore[attr-defined]
            out = np.clip(u, wmin, wmax)
            return out, out != u
        t = self.unmix(u) if c.inputs == "wrench" else u  # type: ignore[attr-defined]
        ts = np.clip(t, self.k_f * wmin**2, self.k_f * wmax**2)
        flags = ts != t
        return (self.mix(ts) if c.inputs == "wrench" else ts), flags  # type: ignore[attr-defined]


class FixedWing(_Vehicle):
    """Fixed-wing aircraft (Beard and McLain 2012, ch. 4; docs/models/aerial.md, "Fixed
    wing"), Aerosonde by default.

    State ``[p (3, NED), (u, v, w) (3, body), q (4, [x, y, z, w]), (p, q, r) (3, body)]``,
    inputs ``[delta_e, delta_a, delta_r, delta_t]`` (rad, rad, rad, throttle 0..1),
    disturbance the wind (NED, m/s). Angle of attack ``alpha = atan2(w_r, u_r)``, sideslip
    ``beta = asin(v_r / V_a)``, dynamic pressure ``rho V_a^2 / 2`` from the air-relative
    body velocity; lift, drag, side force and moments from the stability and control
    derivatives (linear in ``alpha``), propeller thrust ``rho S_prop C_prop ((k_motor
    delta_t)^2 - V_a^2) / 2``, inertia with ``J_xz``.
    """

    config_class = _cfg.FixedWingConfig

    @property
    def inertia(self) -> Array:
        c: Any = self._config
        return np.array([[c.J_x, 0.0, -c.J_xz], [0.0, c.J_y, 0.0], [-c.J_xz, 0.0, c.J_z]])

    @staticmethod
    def air_data(x: ArrayLike, wind: ArrayLike = (0.0, 0.0, 0.0)) -> tuple[Array, Array, Array]:
        """``(V_a, alpha, beta)`` of states ``(..., 13)`` in a constant NED wind."""
        x = np.asarray(x, dtype=float)
        q = x[..., 6:10]
        xq, yq, zq, wq = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
        r = np.stack([
            np.stack([1 - 2 * (yq**2 + zq**2), 2 * (xq * yq - zq * wq),
                      2 * (xq * zq + yq * wq)], -1),
            np.stack([2 * (xq * yq + zq * wq), 1 - 2 * (xq**2 + zq**2),
                      2 * (yq * zq - xq * wq)], -1),
            np.stack([2 * (xq * zq - yq * wq), 2 * (yq * zq + xq * wq),
                      1 - 2 * (xq**2 + yq**2)], -1),
        ], -2)
        vr = x[..., 3:6] - np.einsum("...ji,j->...i", r, np.asarray(wind, dtype=float))
        va = np.linalg.norm(vr, axis=-1)
        return va, np.arctan2(vr[..., 2], vr[..., 0]), np.arcsin(vr[..., 1] / va)

    def trim(self, airspeed: float, altitude: float = 0.0, tol: float = 1e-12,
             max_iter: int = 50) -> tuple[Array, Array]:
        """Steady wings-level flight at ``airspeed`` (m/s) and ``altitude`` (m, ``p_d =
        -altitude``): solves ``u' = w' = q' = 0`` for ``(alpha, delta_e, delta_t)`` by
        Newton's method with exact Jacobians (``beta = phi = 0``, pitch ``theta = alpha``,
        zero rates and lateral inputs; exact for a symmetric aircraft). Returns the trim
        state and input; ``ValueError`` when it does not converge."""
        if not (np.isfinite(airspeed) and airspeed > 0):
            raise InvalidArgumentError(f"airspeed: expected a finite value > 0, got {airspeed}")
        if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) \
                or max_iter < 1:
            raise InvalidArgumentError(f"max_iter: expected an integer >= 1, got {max_iter!r}")
        if not (np.isfinite(altitude) and np.isfinite(tol) and tol > 0):
            raise InvalidArgumentError(
                f"altitude, tol: expected a finite altitude and a finite tol > 0, got "
                f"altitude = {altitude}, tol = {tol}")
        va = float(airspeed)

        def state(a: float) -> Array:
            x = np.zeros(13)
            x[2] = -altitude
            x[3], x[5] = va * np.cos(a), va * np.sin(a)
            x[6:10] = quat_from_euler(0.0, a, 0.0)
            return x

        z = np.array([0.05, -0.1, 0.5])  # alpha, delta_e, delta_t
        idx = [3, 5, 11]
        for _ in range(max_iter):
            x = state(z[0])
            u = np.array([z[1], 0.0, 0.0, z[2]])
            res = np.asarray(self.deriv(x, u))[idx]
            if np.max(np.abs(res)) < tol:
                return x, u
            a_mat, b_mat, _ = self.deriv_jacobians(x, u)
            dxda = (state(z[0] + 1e-7) - state(z[0] - 1e-7)) / 2e-7
            jac = np.column_stack([
                (np.asarray(a_mat) @ dxda)[idx],
                np.asarray(b_mat)[idx, 0],
                np.asarray(b_mat)[idx, 3],
            ])
            try:
                z = z - np.linalg.solve(jac, res)
            except np.linalg.LinAlgError:
                raise InvalidArgumentError(f"trim: singular Newton step at airspeed {airspeed} m/s "
                                 f"(no trim found)") from None
        raise InvalidArgumentError(
            f"trim: no convergence at airspeed {airspeed} m/s (residual {res})")
