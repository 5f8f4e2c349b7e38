"""The method's equations for :func:`invpose.camera.selfcalib.calibrate` (step 2).

Each builds the residual function of the ``K`` model's normalised parameters and the starts of its
Levenberg-Marquardt search: the Pascal-theorem method (Rosenhahn (1999), Sec. 4.5,
:mod:`invpose.camera.selfcalib.pascal`; the closed-form solution of its equivalent linear equations and a
focal-length sweep) and Kruppa's equations in Hartley's form (Hartley (1997); :mod:`invpose.camera.selfcalib.kruppa`,
started from Bougnoux's focal length, Bougnoux (1998)).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np

from ._ml import KModel
from ._problem import Prepared, Problem
from ..epipolar import epipoles
from .kruppa import bougnoux_focal, kruppa_hartley_residuals
from .pascal import motion_invariants, pascal_residuals, transfer_residuals

#: A residual function of the model's parameters and its starts.
Equations = tuple[Callable[[np.ndarray], np.ndarray], list[np.ndarray]]


def _focal_starts(model: KModel, extra: Iterable[np.ndarray] = ()) -> list[np.ndarray]:
    starts = [model.from_K(model.default_K(f * model.s)) for f in np.geomspace(0.3, 5.0, 9)]
    return list(extra) + starts


def _pascal_linear(prep: Sequence[Prepared], model: KModel, both: bool, N: np.ndarray) -> np.ndarray | None:
    """Solve the linear equations equivalent to Pascal's (``N p ~ (N K) s`` per epipole)."""
    rows, rhs = [], []
    idx = {n: i for i, n in enumerate(model.names)}
    for pr in prep:
        e1, e2 = epipoles(pr.F)
        pairs = [(N @ e1, -pr.R.T @ pr.t)]
        if both:
            pairs.append((N @ e2, pr.t))
        for p, s in pairs:
            if abs(p[2]) < 1e-9 * np.linalg.norm(p) or abs(s[2]) < 1e-9 * np.linalg.norm(s):
                continue
            u, v = s[0] / s[2], s[1] / s[2]
            rx = np.zeros(model.n)
            rx[idx["k11"]] = u
            if "k12" in idx:
                rx[idx["k12"]] = v
            rx[idx["k13"]] = 1.0
            ry = np.zeros(model.n)
            if "k22" in idx:
                ry[idx["k22"]] = v
            else:
                rx_a = model.aspect  # k22 = aspect * k11
                ry[idx["k11"]] = v * rx_a
            ry[idx["k23"]] = 1.0
            rows += [rx, ry]
            rhs += [p[0] / p[2], p[1] / p[2]]
    if len(rows) < model.n:
        return None
    A = np.array(rows)
    if np.linalg.matrix_rank(A, tol=1e-9 * np.abs(A).max()) < model.n:
        return None
    sol = np.linalg.lstsq(A, np.array(rhs), rcond=None)[0]
    # the unknowns are the entries of N K, which are the model's normalised parameters
    return sol if sol[idx["k11"]] > 0 else None


def pascal_equations(pb: Problem, both: bool, transfer: bool) -> Equations:
    """Step 2 (Pascal): the residual function of the model's parameters and its starts (the closed-form
    solution of the equivalent linear equations, :func:`_pascal_linear`, then a focal sweep)."""
    Ni = np.linalg.inv(pb.N)
    inv = [(motion_invariants(-pr.R.T @ pr.t), motion_invariants(pr.t)) for pr in pb.prep]
    eps = [tuple(pb.N @ e for e in epipoles(pr.F)) for pr in pb.prep]
    Fs = [Ni.T @ pr.F @ Ni for pr in pb.prep]
    transfer = transfer and both

    def fun(p: np.ndarray) -> np.ndarray:
        K = pb.N @ pb.model.to_K(p)
        out = []
        for (e1, e2), (i1, i2), F in zip(eps, inv, Fs):
            out.append(pascal_residuals(e1, K, i1))
            if both:
                out.append(pascal_residuals(e2, K, i2))
            if transfer:
                out += [transfer_residuals(F, K, i2), transfer_residuals(F.T, K, i1)]
        return np.concatenate(out)

    lin = _pascal_linear(pb.prep, pb.model, both, pb.N)
    return fun, _focal_starts(pb.model, [lin] if lin is not None else [])


def kruppa_equations(pb: Problem) -> Equations:
    """Step 2 (Kruppa): Hartley's residuals in normalised units; starts from Bougnoux's focal length."""
    Ni = np.linalg.inv(pb.N)
    Fn = [Ni.T @ pr.F @ Ni for pr in pb.prep]

    def fun(p: np.ndarray) -> np.ndarray:
        K = pb.N @ pb.model.to_K(p)
        W = K @ K.T
        return np.concatenate([kruppa_hartley_residuals(F, W) for F in Fn])

    model = pb.model
    fb = [bougnoux_focal(pr.F, model.c, model.c) for pr in pb.prep]
    fb = [f for f in fb if np.isfinite(f) and 0.05 * model.s < f < 50 * model.s]
    extra = [model.from_K(model.default_K(float(np.median(fb))))] if fb else []
    return fun, _focal_starts(model, extra)
