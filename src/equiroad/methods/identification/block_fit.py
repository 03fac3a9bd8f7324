"""Nonlinear least squares over a long record, its residual summed a block at a time.

A time-domain fit over an hour's responses has millions of residuals; held whole, with
their Jacobian (one column per parameter) and an optimiser's copies of both, it took 3.5
GB at 1 h for a known excitation. Here each pass over the record gives the residual's
blocks at the current parameters and at one forward-difference step of each, and what
the step needs is reduced as it goes: the triangular factor R of ``[J | r]``
(a QR of R stacked on each block), so ``R^T R = [J r]^T [J r]`` and J's singular values
are R's. The step is Levenberg-Marquardt's, scaled by J's column norms (least_squares'
``x_scale="jac"``), in a box: a parameter on a bound whose gradient points out of the
box is held there, and its flag is set as least_squares' ``active_mask`` sets it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["BlockFit", "fit_in_blocks", "least_squares_in_blocks"]

#: Rows of ``[J | r]`` reduced by one QR.
_ROWS = 1 << 15
#: The relative forward-difference step (least_squares' "2-point": the root of eps).
_STEP = float(np.sqrt(np.finfo(float).eps))


@dataclass(frozen=True)
class BlockFit:
    """The end of :func:`least_squares_in_blocks`.

    Attributes
    ----------
    x : ndarray
        The parameters.
    active_mask : ndarray of int
        -1 where a parameter ended on its lower bound with the cost falling beyond it, +1
        on its upper bound likewise, 0 elsewhere.
    jacobian_r : ndarray, shape (p, p)
        The triangular factor of the residual's Jacobian at ``x``: ``J^T J = R^T R``.
    cost : float
        The sum of the squared residuals at ``x``.
    size : int
        The number of residuals.
    passes : int
        The passes over the record.
    """

    x: np.ndarray
    active_mask: np.ndarray
    jacobian_r: np.ndarray
    cost: float
    size: int
    passes: int


def _reduced(steps: np.ndarray, blocks: Iterable[Sequence[np.ndarray]]):
    """R of ``[J | r]`` over the blocks (each the residual at a point, then at each
    forward step), and the number of residuals."""
    p = steps.size
    r_aug: np.ndarray = np.zeros((0, p + 1))
    size = 0
    stacked = np.empty((_ROWS, p + 1))
    for block in blocks:
        base = np.asarray(block[0], dtype=float)
        for a in range(0, base.size, _ROWS):  # a few MB at a time through the QR
            rows = min(_ROWS, base.size - a)
            part = stacked[:rows]
            for i in range(p):
                np.subtract(block[i + 1][a : a + rows], base[a : a + rows], out=part[:, i])
                part[:, i] /= steps[i]
            part[:, p] = base[a : a + rows]
            r_aug = np.asarray(np.linalg.qr(np.vstack([r_aug, part]), mode="r"))
        size += base.size
    if r_aug.shape[0] < p + 1:  # fewer residuals than columns: pad with zero rows
        r_aug = np.vstack([r_aug, np.zeros((p + 1 - r_aug.shape[0], p + 1))])
    return r_aug, size


def least_squares_in_blocks(
    residual_blocks: Callable[[Sequence[np.ndarray]], Iterable[Sequence[np.ndarray]]],
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    max_passes: int = 60,
    xtol: float = 1e-10,
    ftol: float = 1e-12,
) -> BlockFit:
    """Minimise the sum of squares of a residual given in blocks, within a box.

    Parameters
    ----------
    residual_blocks : callable
        ``residual_blocks(points)`` yields, block by block, a sequence holding the
        block's residual at each of ``points`` (the same samples for each).
    x0 : ndarray
        The start, within the bounds.
    lower, upper : ndarray
        The bounds.
    max_passes : int
        The passes over the record at most (each evaluates the residual and its
        Jacobian at one point).
    xtol : float
        Stop when the scaled step is this small relative to the scaled parameters.
    ftol : float
        Stop when a step lowers the cost by less than this share of it.

    Returns
    -------
    BlockFit
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    x = np.clip(np.asarray(x0, dtype=float), lower, upper)
    p = x.size

    def evaluate(at: np.ndarray):
        steps = _STEP * np.maximum(1.0, np.abs(at))
        steps = np.where(at + steps > upper, -steps, steps)  # stay in the box
        points = [at] + [at + steps[i] * np.eye(p)[i] for i in range(p)]
        r_aug, size = _reduced(steps, residual_blocks(points))
        r_j, q = r_aug[:p, :p], r_aug[:p, p]
        return r_j, q, float(np.sum(r_aug[:, p] ** 2)), size

    r_j, q, cost, size = evaluate(x)
    passes = 1
    damping = 1e-3
    while passes < max_passes:
        gradient = r_j.T @ q  # J^T r
        scale = np.maximum(np.linalg.norm(r_j, axis=0), 1e-300)
        held = ((x <= lower) & (gradient > 0)) | ((x >= upper) & (gradient < 0))
        free = ~held
        if not np.any(free):
            break
        a = r_j[:, free] / scale[free]
        # min |a z + q|^2 + damping |z|^2, z the scaled step
        system = np.vstack([a, np.sqrt(damping) * np.eye(int(np.sum(free)))])
        z = np.linalg.lstsq(system, np.concatenate([-q, np.zeros(int(np.sum(free)))]),
                            rcond=None)[0]  # fmt: skip
        step = np.zeros(p)
        step[free] = z / scale[free]
        trial = np.clip(x + step, lower, upper)
        if np.linalg.norm((trial - x) * scale) <= xtol * (xtol + np.linalg.norm(x * scale)):
            break
        t_r, t_q, t_cost, _ = evaluate(trial)
        passes += 1
        if t_cost < cost:
            small = cost - t_cost <= ftol * cost
            x, r_j, q, cost = trial, t_r, t_q, t_cost
            damping = max(damping / 10.0, 1e-12)
            if small:
                break
        else:
            damping *= 10.0
            if damping > 1e12:
                break
    gradient = r_j.T @ q
    active = np.zeros(p, dtype=int)
    active[(x <= lower) & (gradient > 0)] = -1
    active[(x >= upper) & (gradient < 0)] = 1
    return BlockFit(x=x, active_mask=active, jacobian_r=r_j, cost=cost, size=size,
                    passes=passes)  # fmt: skip


def fit_in_blocks(
    per_channel_blocks: Callable[[Sequence[np.ndarray]], Iterable[Sequence[Sequence[np.ndarray]]]],
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    max_passes: int = 60,
) -> tuple[BlockFit, float]:
    """A time-domain fit of residuals given per block and per channel
    (:func:`least_squares_in_blocks`), and its residual's correlation factor at the end
    (:func:`~equiroad.analysis.autocorrelation.correlation_factor_of`, one more pass):
    what a fit's standard errors need of a coloured residual.

    Parameters
    ----------
    per_channel_blocks : callable
        ``per_channel_blocks(points)`` yields, block by block, for each point the list of
        each channel's residual over the block.
    x0, lower, upper : ndarray
        The start and the bounds.
    max_passes : int
        The passes over the record at most.
    """
    from equiroad.analysis.autocorrelation import MAX_LAG, LaggedProducts, correlation_factor_of

    def joined(points):
        for per_point in per_channel_blocks(points):
            yield [np.concatenate(channels) for channels in per_point]

    fit = least_squares_in_blocks(joined, x0, lower, upper, max_passes=max_passes)
    sums: list[LaggedProducts] = []
    for (channels,) in per_channel_blocks([fit.x]):
        if not sums:
            sums = [LaggedProducts(max(1, min(MAX_LAG, fit.size // 4))) for _ in channels]
        for lagged, block in zip(sums, channels, strict=True):
            lagged.add(block)
    return fit, correlation_factor_of(sums) if sums else 1.0
