"""A linear model from data: a stable state-space system from the excitation to the
responses measured (a black box, for a car that is not a passive quarter car).

x' = A x + B h,  y = C x + D h + E h', continuous time, SI: h in m, each output in its
response's unit (:data:`~equiroad.models.quarter_car.RESPONSE_UNITS`). It is valid in
the band it was fitted in (``band_hz``), and carries its held-out error there
(``error_pct``), which is what is known of its uncertainty. ``identify --form
black-box`` fits one (:mod:`equiroad.methods.identification.black_box`); a ``[state_space]`` model
file holds it (:mod:`equiroad.io.model_file`).

It answers what the estimators ask of a linear model: its frequency responses
(:meth:`StateSpaceModel.frequency_response`, the spectral inverse's), and
:meth:`StateSpaceModel.state_space` in the quarter car's layout (inputs h and h', the
outputs in :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`' order, a response it does
not map a zero row, refused by name where it is asked for:
:meth:`StateSpaceModel.row`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.models.quarter_car import RESPONSE_NAMES

__all__ = ["StateSpaceModel"]

#: The largest order a model from data may have.
MAX_ORDER = 24


@dataclass(frozen=True)
class StateSpaceModel:
    """A stable linear system from the excitation h to measured responses.

    Attributes
    ----------
    a : ndarray, shape (n, n)
        State matrix (1/s); every eigenvalue's real part below 0.
    b : ndarray, shape (n,)
        Input vector (per m of h).
    c : ndarray, shape (p, n)
        Output rows, one per response.
    d : ndarray, shape (p,)
        Feed-through (each response's unit per m).
    responses : tuple of str
        The responses the rows give, names of
        :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`.
    band_hz : (float, float)
        The band it was fitted in and is valid in (Hz).
    error_pct : dict
        Response -> its held-out in-band error (%), the model's known uncertainty.
    e : ndarray, shape (p,)
        Feed-through of the excitation's rate h' (each response's unit per m/s): a tyre
        damper's c_t h' / m in the wheel's acceleration; zeros by default.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    responses: tuple[str, ...]
    band_hz: tuple[float, float]
    error_pct: dict[str, float] = field(default_factory=dict)
    e: Any = None

    def __post_init__(self) -> None:
        a = np.atleast_2d(np.asarray(self.a, dtype=float))
        n = a.shape[0]
        b = np.asarray(self.b, dtype=float).reshape(-1)
        c = np.atleast_2d(np.asarray(self.c, dtype=float))
        d = np.asarray(self.d, dtype=float).reshape(-1)
        responses = tuple(self.responses)
        given_e = np.zeros(len(responses)) if self.e is None else self.e
        e = np.asarray(given_e, dtype=float).reshape(-1)
        if a.shape != (n, n) or not 1 <= n <= MAX_ORDER:
            raise InputError(f"must be square, of order 1 to {MAX_ORDER}, got shape {a.shape}", "A")
        if b.shape != (n,):
            raise InputError(f"must have {n} entries (the order of A), got {b.size}", "B")
        p = len(responses)
        if c.shape != (p, n):
            raise InputError(f"must be {p} x {n} (responses x order), got {c.shape}", "C")
        if d.shape != (p,):
            raise InputError(f"must have {p} entries (one per response), got {d.size}", "D")
        if e.shape != (p,):
            raise InputError(f"must have {p} entries (one per response), got {e.size}", "E")
        unknown = [r for r in responses if r not in RESPONSE_NAMES]
        if unknown or len(set(responses)) != p or p == 0:
            raise InputError(f"must be distinct names of {', '.join(RESPONSE_NAMES)}, got "
                             f"{list(responses)}", "responses")  # fmt: skip
        for name, value in (("A", a), ("B", b), ("C", c), ("D", d), ("E", e)):
            if not np.all(np.isfinite(value)):
                raise InputError("has a value that is not a finite number", name)
        poles = np.linalg.eigvals(a)
        if np.max(poles.real) >= 0:
            worst = poles[np.argmax(poles.real)]
            raise InputError(f"is not stable: an eigenvalue {worst:.4g} has a real part of 0 "
                             f"or more", "A")  # fmt: skip
        low, high = (float(v) for v in self.band_hz)
        if not (np.isfinite(low) and np.isfinite(high) and 0 <= low < high):
            raise InputError(f"must be 0 <= LO < HI in Hz, got {self.band_hz!r}", "band_hz")
        errors = {str(k): float(v) for k, v in dict(self.error_pct).items()}
        fields: dict[str, Any] = {"a": a, "b": b, "c": c, "d": d, "e": e,
                                  "responses": responses, "band_hz": (low, high),
                                  "error_pct": errors}  # fmt: skip
        for key, value in fields.items():
            object.__setattr__(self, key, value)

    @property
    def order(self) -> int:
        """The number of states."""
        return int(self.a.shape[0])

    def row(self, name: str) -> int:
        """The output row of a response, refused by name where the model has none.

        Parameters
        ----------
        name : str
            A response name.
        """
        if name not in self.responses:
            raise InputError(f"the model from data maps the excitation to "
                             f"{', '.join(self.responses)}, not to {name!r}", "target")  # fmt: skip
        return self.responses.index(name)

    def frequency_response(self, frequency_hz: np.ndarray | float) -> dict[str, np.ndarray]:
        """Complex frequency responses from h to each response the model maps.

        Parameters
        ----------
        frequency_hz : array_like
            Frequencies (Hz).

        Returns
        -------
        dict
            Response -> C (sI - A)^-1 B + D + E s per metre of h; with the wheel's acceleration,
            ``unsprung_displacement`` too (its response over s^2, for the inverse).
        """
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        s = 2j * np.pi * f
        # in the eigenbasis: one solve for every frequency
        values, vectors = np.linalg.eig(self.a)
        left = self.c @ vectors
        right = np.linalg.solve(vectors, self.b.astype(complex))
        out = {}
        with np.errstate(divide="ignore", invalid="ignore"):
            kernel = right[None, :] / (s[:, None] - values[None, :])
            for k, name in enumerate(self.responses):
                out[name] = kernel @ left[k] + self.d[k] + self.e[k] * s
            if "accel_unsprung" in out:
                out["unsprung_displacement"] = out["accel_unsprung"] / s**2
        return out

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) in the quarter car's layout: inputs (h, h'), the outputs in
        :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`' order (a response the model
        does not map: a zero row; :meth:`row` refuses it where it is asked for)."""
        n = self.order
        b = np.zeros((n, 2))
        b[:, 0] = self.b
        c = np.zeros((len(RESPONSE_NAMES), n))
        d = np.zeros((len(RESPONSE_NAMES), 2))
        for k, name in enumerate(self.responses):
            i = RESPONSE_NAMES.index(name)
            c[i], d[i, 0], d[i, 1] = self.c[k], self.d[k], self.e[k]
        return self.a.copy(), b, c, d

    def to_dict(self) -> dict:
        """Plain data (the model file's ``[state_space]`` table)."""
        return {"A": self.a.tolist(), "B": self.b.tolist(), "C": self.c.tolist(),
                "D": self.d.tolist(), "E": self.e.tolist(), "responses": list(self.responses),
                "band_hz": list(self.band_hz), "error_pct": dict(self.error_pct)}  # fmt: skip
