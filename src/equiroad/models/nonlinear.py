"""Nonlinear quarter car, compiled: progressive spring, asymmetric damper, stops, lift-off.

Coordinates as the linear quarter car (up-positive, from static equilibrium). With the
suspension deflection x = z_M - z_m (positive in rebound) and its rate v:

    M z_M'' = -F_s(x) - F_d(v) + F_bump - F_rebound
    m z_m'' =  F_s(x) + F_d(v) - F_bump + F_rebound + F_t
    F_t     =  k_m (h - z_m) + c_m (h' - z_m'),  with lift-off: F_t >= -(m + M) g

F_s is a table (deflection m, force N; linear between points, extrapolated with the end
slopes) or a polynomial F_s = c1 x + c2 x^2 + c3 x^3 + ... (tabulated over +-0.3 m),
else k_M x; F_d is a table of
velocity (m/s, positive in rebound) and force (N), else c_M v. The bump stop pushes the
masses apart by k_b (-x - clearance) once the compression -x exceeds its clearance, the
rebound stop pulls them together by k_r (x - clearance) beyond its clearance. With
lift-off the total tyre force (static load plus F_t) cannot become tensile: the wheel
leaves the ground. Integration: semi-implicit (symplectic) Euler at the internal step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from equiroad.constants import STANDARD_GRAVITY_M_S2
from equiroad.errors import ConfigError
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "NONLINEAR_KEYS",
    "POLYNOMIAL_RANGE_M",
    "NonlinearQuarterCar",
    "load_nonlinear",
    "nonlinear_simulate",
    "nonlinear_vrpc_chunk",
]

#: Deflection range (m) over which a spring polynomial is tabulated.
POLYNOMIAL_RANGE_M = 0.3

#: Keys of a model file's [nonlinear] table.
NONLINEAR_KEYS = (
    "spring_table",
    "spring_polynomial",
    "damper_table",
    "bump_stop_clearance",
    "bump_stop_stiffness",
    "rebound_stop_clearance",
    "rebound_stop_stiffness",
    "tyre_lift_off",
)


@dataclass(frozen=True)
class NonlinearQuarterCar:
    """A quarter car with nonlinear suspension elements and tyre lift-off.

    Parameters
    ----------
    base : QuarterCar
        Masses and tyre; its suspension stiffness and damping are used where no
        table or polynomial replaces them.
    spring_table : sequence of (deflection_m, force_N), optional
    spring_polynomial : sequence of float, optional
        c1, c2, ...: F_s = c1 x + c2 x^2 + ... (N, x in m).
    damper_table : sequence of (velocity_m_s, force_N), optional
    bump_stop_clearance, rebound_stop_clearance : float
        Travel (m) before the stop engages (inf: no stop).
    bump_stop_stiffness, rebound_stop_stiffness : float
        Stop stiffness (N/m).
    tyre_lift_off : bool
        Forbid tensile total tyre force.
    arrays : dict, optional
        Derived: the compiled kernels' parameter arrays (made on construction).
    """

    base: QuarterCar
    spring_table: tuple | None = None
    spring_polynomial: tuple | None = None
    damper_table: tuple | None = None
    bump_stop_clearance: float = math.inf
    bump_stop_stiffness: float = 0.0
    rebound_stop_clearance: float = math.inf
    rebound_stop_stiffness: float = 0.0
    tyre_lift_off: bool = False
    arrays: dict | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.spring_table is not None and self.spring_polynomial is not None:
            raise ConfigError("[nonlinear]: give spring_table or spring_polynomial, not both")
        p = self.base
        spring_x, spring_f = _table(self.spring_table, "spring_table")
        damper_v, damper_f = _table(self.damper_table, "damper_table")
        poly = np.array(self.spring_polynomial or (), dtype=float)
        for key in ("bump_stop_clearance", "rebound_stop_clearance"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and value > 0):
                raise ConfigError(
                    f"[nonlinear]: key {key!r} must be a positive length, got {value!r}"
                )
        for key in ("bump_stop_stiffness", "rebound_stop_stiffness"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ConfigError(f"[nonlinear]: key {key!r} must be >= 0, got {value!r}")
        if poly.size:
            # the polynomial is tabulated (0.5 mm steps over +-0.3 m, extrapolated with
            # the end slopes): one table path in the compiled loop keeps it fast
            spring_x = np.linspace(-POLYNOMIAL_RANGE_M, POLYNOMIAL_RANGE_M, 1201)
            spring_f = np.polynomial.polynomial.polyval(spring_x, np.concatenate([[0.0], poly]))
        mode_spring = 1 if spring_x.size else 0
        static_load = (p.sprung_mass + p.unsprung_mass) * STANDARD_GRAVITY_M_S2
        params = np.array(
            [
                p.sprung_mass, p.unsprung_mass, p.tyre_stiffness, p.tyre_damping,
                p.suspension_stiffness, p.suspension_damping,
                min(self.bump_stop_clearance, 1e30), self.bump_stop_stiffness,
                min(self.rebound_stop_clearance, 1e30), self.rebound_stop_stiffness,
                static_load if self.tyre_lift_off else 1e300,
                float(mode_spring), 1.0 if damper_v.size else 0.0,
            ]
        )  # fmt: skip
        object.__setattr__(
            self,
            "arrays",
            {
                "params": params,
                "spring_x": spring_x if spring_x.size else np.zeros(2),
                "spring_f": spring_f if spring_f.size else np.zeros(2),
                "poly": poly if poly.size else np.zeros(1),
                "damper_v": damper_v if damper_v.size else np.zeros(2),
                "damper_f": damper_f if damper_f.size else np.zeros(2),
            },
        )

    @classmethod
    def from_mapping(cls, base: QuarterCar, table: dict, source: str = "[nonlinear]"):
        """Build from a model file's ``[nonlinear]`` table (keys: :data:`NONLINEAR_KEYS`)."""
        unknown = [k for k in table if k not in NONLINEAR_KEYS]
        if unknown:
            raise ConfigError(
                f"{source}: unknown key {unknown[0]!r} (allowed: {', '.join(NONLINEAR_KEYS)})"
            )
        kwargs: dict = {}
        for key, value in table.items():
            if key in ("spring_table", "damper_table"):
                rows = value if isinstance(value, list) else None
                if rows is None or not all(isinstance(row, list) for row in rows):
                    raise ConfigError(f"{source}: key {key!r} must be a list of [x, force] "
                                      f"pairs, got {str(value)[:40]}")  # fmt: skip
                kwargs[key] = tuple(tuple(row) for row in rows)
            elif key == "spring_polynomial":
                if not isinstance(value, list) or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
                ):
                    raise ConfigError(
                        f"{source}: key 'spring_polynomial' must be a list of numbers"
                    )
                kwargs[key] = tuple(float(v) for v in value)
            elif key == "tyre_lift_off":
                if not isinstance(value, bool):
                    raise ConfigError(f"{source}: key 'tyre_lift_off' must be true or false")
                kwargs[key] = value
            else:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ConfigError(f"{source}: key {key!r} must be a number, got {value!r}")
                kwargs[key] = float(value)
        try:
            return cls(base, **kwargs)
        except ConfigError as exc:
            raise ConfigError(str(exc).replace("[nonlinear]", source)) from None


def _table(rows, name: str) -> tuple[np.ndarray, np.ndarray]:
    if rows is None:
        return np.zeros(0), np.zeros(0)
    try:
        data = np.array(rows, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"[nonlinear]: key {name!r} must be a list of [x, force] pairs") from None
    if data.ndim != 2 or data.shape[1] != 2 or data.shape[0] < 2:
        raise ConfigError(f"[nonlinear]: key {name!r} needs at least two [x, force] pairs")
    if not np.all(np.isfinite(data)):
        raise ConfigError(f"[nonlinear]: key {name!r} holds a non-finite value")
    if np.any(np.diff(data[:, 0]) <= 0):
        raise ConfigError(f"[nonlinear]: key {name!r} must have strictly increasing x")
    return np.ascontiguousarray(data[:, 0]), np.ascontiguousarray(data[:, 1])


@njit(cache=True, inline="always")
def _constants(p):  # pragma: no cover - compiled
    return (
        int(p[11]), int(p[12]), p[4], p[5], p[2], p[3], 1.0 / p[0], 1.0 / p[1],
        p[6], p[7], p[8], p[9], -p[10],
    )  # fmt: skip


@njit(cache=True, nogil=True)
def nonlinear_vrpc_chunk(
    p,
    sx,
    sf,
    poly,
    dv,
    df,
    accel,
    z_pre,
    v_pre,
    sample_dt,
    n_sub,
    kp,
    ki,
    kd,
    implicit,
    state,
    k_start,
    k_stop,
    out_h,
    out_accel,
    accel_limit,
):  # pragma: no cover - compiled
    """Virtual RPC through the nonlinear quarter car; the loop of ``vrpc_chunk``.

    ``state`` = [z_M, z_M', z_m, z_m', int e, e(n-1), e''(n-1)]. The implicit loop uses
    the tyre damper's c_m/m as the slope of a_S in h' (exact unless the tyre has lifted
    off, when a_S does not depend on h').
    """
    n_samples = accel.shape[0]
    dt = sample_dt / n_sub
    half_dt = 0.5 * dt
    dd = p[3] / p[1]
    ms, md, k_lin, c_lin, km, cm, inv_big_m, inv_m, bump_c, bump_k, reb_c, reb_k, ft_min = (
        _constants(p)
    )
    zs, vs, zu, vu = state[0], state[1], state[2], state[3]
    ei, e_prev, edd_prev = state[4], state[5], state[6]
    i_s = 0
    i_d = 0
    diverged = -1
    for k in range(k_start, k_stop):
        a0 = accel[k]
        z0 = z_pre[k]
        v0 = v_pre[k]
        last = k == n_samples - 1
        slope = 0.0 if last else (accel[k + 1] - a0) / sample_dt
        for j in range(n_sub):
            tau = j * dt
            a_meas = a0 + slope * tau
            zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0))
            vp = v0 + tau * (a0 + 0.5 * tau * slope)
            e = zp - zu
            ed = vp - vu
            ei += half_dt * (e_prev + e)
            h = zp + kp * e + ki * ei + kd * ed
            # the force law written out here: as a call it was not inlined and cost 3.5x
            # (numba kept reference counting of the table arrays in the loop)
            x = zs - zu
            v = vs - vu
            if ms == 1:
                while i_s < sx.size - 2 and x >= sx[i_s + 1]:
                    i_s += 1
                while i_s > 0 and x < sx[i_s]:
                    i_s -= 1
                fs_ = sf[i_s] + (sf[i_s + 1] - sf[i_s]) / (sx[i_s + 1] - sx[i_s]) * (x - sx[i_s])
            else:
                fs_ = k_lin * x
            if md == 1:
                while i_d < dv.size - 2 and v >= dv[i_d + 1]:
                    i_d += 1
                while i_d > 0 and v < dv[i_d]:
                    i_d -= 1
                fd = df[i_d] + (df[i_d + 1] - df[i_d]) / (dv[i_d + 1] - dv[i_d]) * (v - dv[i_d])
            else:
                fd = c_lin * v
            f_stop = 0.0
            if -x > bump_c:
                f_stop += bump_k * (-x - bump_c)
            if x > reb_c:
                f_stop -= reb_k * (x - reb_c)
            if implicit:
                # a_S = a_rest + (c_m/m)(h' - z_m') while the tyre is on the ground, a_rest
                # being a_S at h' = z_m'
                ft_rest = km * (h - zu)
                if ft_rest < ft_min:
                    ft_rest = ft_min
                a_rest = (fs_ + fd - f_stop + ft_rest) * inv_m
                hd = (vp + kp * ed + ki * e + kd * (a_meas - a_rest + dd * vu)) / (1.0 + kd * dd)
            else:
                hd = vp + kp * ed + ki * e + kd * edd_prev
            ft = km * (h - zu) + cm * (hd - vu)
            if ft < ft_min:
                ft = ft_min
            a_s = (-fs_ - fd + f_stop) * inv_big_m
            a_sim = (fs_ + fd - f_stop + ft) * inv_m
            edd = a_meas - a_sim
            if j == 0:
                out_h[k] = h
                out_accel[k] = a_sim
                if not (abs(edd) <= accel_limit):
                    diverged = k
                    break
                if last:
                    break
            vs += a_s * dt
            vu += a_sim * dt
            zs += vs * dt
            zu += vu * dt
            e_prev = e
            edd_prev = edd
        if diverged >= 0:
            break
    state[0], state[1], state[2], state[3] = zs, vs, zu, vu
    state[4], state[5], state[6] = ei, e_prev, edd_prev
    return diverged


@njit(cache=True, nogil=True)
def nonlinear_simulate(
    p, sx, sf, poly, dv, df, h, hd, sample_dt, n_sub, out, state
):  # pragma: no cover - compiled
    """Forward simulation from ``state`` (``[z_M, z_M', z_m, z_m']``, zeros: from rest;
    left as the run ends it); ``out`` (N, 4): accel_unsprung, accel_sprung,
    suspension_deflection, tyre_force (dynamic) at the samples. Inputs are interpolated
    linearly onto the internal steps. A block of a longer record: ``h`` and ``hd`` hold
    one sample more than ``out`` (the next block's first, which the last sample's steps
    go to); the record's last block holds as many."""
    dt = sample_dt / n_sub
    ms, md, k_lin, c_lin, km, cm, inv_big_m, inv_m, bump_c, bump_k, reb_c, reb_k, ft_min = (
        _constants(p)
    )
    zs, vs, zu, vu = state[0], state[1], state[2], state[3]
    i_s = 0
    i_d = 0
    n = h.size
    for k in range(out.shape[0]):
        for j in range(n_sub):
            w = j / n_sub
            hk = h[k] if k == n - 1 else (1 - w) * h[k] + w * h[k + 1]
            hdk = hd[k] if k == n - 1 else (1 - w) * hd[k] + w * hd[k + 1]
            # the force law written out, as in nonlinear_vrpc_chunk: through a helper
            # call numba kept reference counting of the table arrays in this loop (4.6x)
            x = zs - zu
            v = vs - vu
            if ms == 1:
                while i_s < sx.size - 2 and x >= sx[i_s + 1]:
                    i_s += 1
                while i_s > 0 and x < sx[i_s]:
                    i_s -= 1
                fs_ = sf[i_s] + (sf[i_s + 1] - sf[i_s]) / (sx[i_s + 1] - sx[i_s]) * (x - sx[i_s])
            else:
                fs_ = k_lin * x
            if md == 1:
                while i_d < dv.size - 2 and v >= dv[i_d + 1]:
                    i_d += 1
                while i_d > 0 and v < dv[i_d]:
                    i_d -= 1
                fd = df[i_d] + (df[i_d + 1] - df[i_d]) / (dv[i_d + 1] - dv[i_d]) * (v - dv[i_d])
            else:
                fd = c_lin * v
            f_stop = 0.0
            if -x > bump_c:
                f_stop += bump_k * (-x - bump_c)
            if x > reb_c:
                f_stop -= reb_k * (x - reb_c)
            ft = km * (hk - zu) + cm * (hdk - vu)
            if ft < ft_min:
                ft = ft_min
            a_s = (-fs_ - fd + f_stop) * inv_big_m
            a_u = (fs_ + fd - f_stop + ft) * inv_m
            if j == 0:
                out[k, 0] = a_u
                out[k, 1] = a_s
                out[k, 2] = zs - zu
                out[k, 3] = ft
                if k == n - 1:
                    break
            vs += a_s * dt
            vu += a_u * dt
            zs += vs * dt
            zu += vu * dt
    state[0], state[1], state[2], state[3] = zs, vs, zu, vu


def load_nonlinear(path: str | Path, base: QuarterCar, table: dict) -> NonlinearQuarterCar:
    """The model of a file's ``[nonlinear]`` table (used by the model-file loader).

    Parameters
    ----------
    path : str or Path
        The model file, for messages.
    base : QuarterCar
        The linear base model (masses and tyre).
    table : dict
        Its ``[nonlinear]`` table.
    """
    return NonlinearQuarterCar.from_mapping(base, table, source=f"{path}: [nonlinear]")
