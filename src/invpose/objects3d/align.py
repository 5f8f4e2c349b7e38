"""Align two objects without correspondences: ``x_b = R x_a + t`` from their moments.

Steps (each its own function):

1. ``_prepare_pair``: both inputs as densities measured alike: one mesh density mode decided
   jointly, the background model for scanner volumes (:mod:`invpose.background`), masks.
2. Closed forms: both objects into normal position by the same closed form (the one both are well
   conditioned for, :func:`~invpose.objects3d._methods.choose_method`), ``R0 = R_b R_a^T``, plus the
   candidates of every method in :data:`~invpose.objects3d._methods.METHODS`
   (:mod:`~invpose.objects3d._hypotheses`).
3. ``refine="moments"`` (the default but for point sets, see ``"auto"``): scale-free,
   consistency-weighted least squares over the spherical moments of orders 2 and 3, moved by the
   action of Canterakis (1995), eq. (23) (:mod:`~invpose.objects3d.refine`); ``"intensity"`` adds a rigid
   mutual-information finish with SimpleITK (:mod:`~invpose.objects3d.intensity`); ``"icp"``
   (meshes, point sets; the default for point sets without weights) candidate poses checked by ICP
   and the trimmed surface distance (:mod:`~invpose.objects3d._clouds`); ``"none"``.
4. ``t = c_b - R c_a`` from the centroids; an uncertainty from the residual and its conditioning.

Rigid by default (a patient is never mirrored by a scanner): ``det(R) = +1`` unless
``allow_reflection=True``; a warning says so when the mirrored fit is much better (a flipped header).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..density import (Density, MeasureOptions, Mesh, Volume, as_density, density_kind, joint_mode,
                       measure_options)
from .._accel import blas_threads
from ..errors import InputError
from ..moments.geometric import moments_about_centroid
from ..moments.spherical import invariant_norm
from ._hypotheses import best_hypothesis, by_parity, candidates
from .invariants import distance_between, invariants_from_moments
from ._moments_of import ObjectMoments, _from_central, check_order, measured_density, read_density
from ._methods import Hypothesis, check_method, choose_method, fallback_order
from .pose import Method, pose_from_moments
from .refine import MomentMismatch
from ._init import grids_of, init_pose, with_init
from .alignment import Alignment
from ._volume_check import checked_by_images, intensity_from_starts, verifiable

#: Residual ratio (best / best distinct alternative) above which align warns, and above which it
#: reports the alignment as degenerate.
AMBIGUITY_WARN = 0.3
AMBIGUITY_DEGENERATE = 0.8
#: Invariant distance (scale-invariant, order 4) above which the objects are not congruent copies.
CONGRUENT_TOL = 0.05
#: A congruent pair whose rotation uncertainty exceeds this (degrees) is reported as undetermined.
UNDETERMINED_DEG = 3.0
#: The mirrored fit is "much better" when its residual is below this fraction of the rigid one's.
MIRROR_WARN = 0.5
#: Below this moment residual the rigid fit is exact (rounding) and the mirrored one is not tried.
MIRROR_FLOOR = 1e-9
#: The mirrored candidates are refined only when the best of their closed-form starts is within this
#: multiple of the rigid fit's residual: a refinement would have to cut the start's residual 40-fold to
#: reach MIRROR_WARN. Measured: on the MNI pairs (flipped or not) the starts are 0.98-1.5x the rigid
#: residual and refining changes them by <= 1.4x; rigid fits of chiral objects (noisy points, a re-meshed
#: bunny, resampled volumes) put the mirrored starts at 190-10^14x, a mirrored bunny at 2e-16x.
MIRROR_GATE = 20.0
#: Calibration of the reported uncertainty (true error / linearized sigma, measured on the realistic
#: pairs of benchmarks/bench_real.py; see docs/objects3d.md).
UNCERTAINTY_GAIN = 1.0
TRANSLATION_GAIN = 0.65
REFINE_METHODS = ("auto", "moments", "intensity", "icp", "none")


def _pair(value: Any, what: str) -> tuple[Any, Any]:
    """One value for both inputs, or a pair (a, b)."""
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise InputError(f"{what} takes one value or two (for a and b), got {len(value)}")
        return value[0], value[1]
    return value, value


def _prepare_pair(a: Any, b: Any, opts: MeasureOptions
                  ) -> tuple[tuple[Density, Density], tuple[dict[str, Any], dict[str, Any]]]:
    """Both inputs read once, in one mesh mode (:func:`invpose.density.joint_mode`), then measured."""
    bg_a, bg_b = _pair(opts.background, "background")
    mask_a, mask_b = opts.mask if isinstance(opts.mask, (tuple, list)) else (opts.mask, None)
    opts_a, opts_b = opts.merged(background=bg_a, mask=mask_a), opts.merged(background=bg_b, mask=mask_b)
    (da, ia), (db, ib) = read_density(a, opts_a), read_density(b, opts_b)
    joint = joint_mode(da, db) if opts.mode == "auto" else None
    if joint is not None:
        da, db = (as_density(d, mode=joint) if isinstance(d, Mesh) else d for d in (da, db))
        ia["mode"], ib["mode"] = density_kind(da), density_kind(db)
    (da, ia), (db, ib) = measured_density(da, ia, opts_a), measured_density(db, ib, opts_b)
    return (da, db), (ia, ib)


def _moments(d: Density, info: dict[str, Any], order: int, exact: bool) -> ObjectMoments:
    Mc, c = moments_about_centroid(d, order, exact=exact)
    return _from_central(Mc, c, info)


def align(
    a: Any,
    b: Any,
    *,
    allow_reflection: bool = False,
    proper_only: bool | None = None,
    refine: str | bool = "auto",
    method: Method = "auto",
    order: int = 4,
    refine_orders: tuple[int, ...] = (2, 3),
    options: MeasureOptions | None = None,
    init: Any = None,
    **measure: Any,
) -> Alignment:
    """The rigid motion ``x_b = R x_a + t`` between two objects, without correspondences.

    Parameters
    ----------
    a, b : path, ndarray volume (I, J, K), ndarray points (N, 3), trimesh mesh, or an invpose density
    allow_reflection : bool
        Allow ``det(R) = -1`` (a rotoreflection). Default: a proper rotation.
    proper_only : bool, optional
        Accepted for one release as a no-op alias of the default (``allow_reflection=False``).
    refine : {"auto", "moments", "intensity", "icp", "none"} or bool
        ``"auto"`` (default): ``"icp"`` where a point set without weights (a scan, a sampled surface)
        meets a point set or a mesh; for two meshes the moments, finished by ICP unless the two are
        copies (exact moments) or their surfaces confirm no ICP pose (two different shapes: the moments'
        best fit, with a warning); ``"moments"`` otherwise (``docs/clouds.md`` says why).
        ``True`` is ``"moments"``, ``False`` is ``"none"``; ``"intensity"`` needs two volumes and
        SimpleITK (extra ``[medical]``); ``"icp"`` needs meshes or point sets: candidate poses checked
        by ICP and the trimmed surface distance, the best finished (:mod:`~invpose.objects3d._clouds`;
        small_gicp from the extra ``[points]``, else a scipy loop).
    method : {"auto", "principal", "canterakis"} or another key of :data:`~invpose.objects3d._methods.METHODS`
        Closed form for the start.
    order : int
        Highest moment order computed (>= 3); the invariant distance uses all of them.
    refine_orders : tuple of int
        Orders the moment refinement fits. Default (2, 3): the interpolation kernel of resampled
        volumes biases order 4 (``docs/objects3d.md``).
    options : MeasureOptions, optional
        How both inputs are measured (:class:`~invpose.density.MeasureOptions`). ``mode`` is one mesh
        density for both (``"auto"``: solid only when both meshes are watertight, surface against a
        point set); ``background`` may be a pair (a, b), ``mask`` a pair (mask_a, mask_b) (one mask
        applies to ``a``).
    init : path, ndarray of shape (4, 4), (R, t) or Alignment, optional
        A start pose ``x_b = R x_a + t`` (a transform file in any format
        :func:`~invpose.io._transforms.read_transform` reads, a as its reference, b as its moving image).
        With two volumes and ``refine="intensity"`` it is a start of the intensity finish beside the
        moment pose, and the images choose; in every case ``refine["init"]`` says how far the result is
        from it (a warning beyond 10 degrees). See :mod:`invpose.objects3d._init`.
    **measure
        The same options as keywords, over ``options``; an unknown name is an
        :class:`~invpose.errors.UnknownOptionError` (an ``InputError`` and a ``TypeError``).

    Returns
    -------
    Alignment


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       eq. (23) (the action of O(3) on the moments) and Sec. 6 (pose).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> pts, _ = sample_points(n=500)
    >>> R = matrix_from_rotvec([0.2, 0.4, -0.3])
    >>> res = invpose.align(pts, pts @ R.T + [1.0, 2.0, 3.0])
    >>> round(angle_between(res.rotation, R), 6), bool(np.allclose(res.translation, [1.0, 2.0, 3.0]))
    (0.0, True)
    """
    if proper_only and allow_reflection:
        raise InputError("proper_only and allow_reflection contradict each other")
    refine_method = {True: "moments", False: "none"}.get(refine, refine) if isinstance(refine, bool) else refine
    if refine_method not in REFINE_METHODS:
        raise InputError(f"refine must be one of {', '.join(REFINE_METHODS)}, got {refine!r}")
    check_order(order, "align")
    if not isinstance(refine_orders, (tuple, list)) or not refine_orders or any(
            isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= order for n in refine_orders):
        raise InputError(f"refine_orders must be a tuple of integers from 2 to order ({order}), got {refine_orders!r}")
    check_method(method)
    opts = measure_options(options, **measure)
    (da, db), infos = _prepare_pair(a, b, opts)
    if refine_method == "auto":
        from ._clouds import default_finish

        refine_method = default_finish(da, db)
    grids = grids_of(da, db)
    start = init_pose(init, grids, allow_reflection)
    if refine_method == "intensity" and not (isinstance(da, Volume) and isinstance(db, Volume)):
        raise InputError("--refine intensity needs two volumes; meshes and point sets are aligned by their moments")
    if refine_method == "icp" and (isinstance(da, Volume) or isinstance(db, Volume)):
        raise InputError("--refine icp needs meshes or point sets; volumes are finished by --refine intensity")
    with blas_threads(1 if refine_method in ("icp", "moments+icp") else None):  # beside small_gicp's (_accel)
        return _solve(da, db, infos, opts, refine_method, start, grids, allow_reflection=allow_reflection,
                      method=method, order=order, refine_orders=refine_orders)


def _solve(da: Density, db: Density, infos: tuple[dict[str, Any], dict[str, Any]], opts: MeasureOptions,
           refine_method: str, start: Any, grids: Any, *, allow_reflection: bool, method: Method, order: int,
           refine_orders: tuple[int, ...]) -> Alignment:
    """:func:`align` once its inputs are densities and its finish is chosen: the moments, the closed form,
    the check by the images (volumes) and the finish."""
    removed: dict[str, float] = {"a": 0.0, "b": 0.0}
    prepared: dict[str, Any] = {}
    if refine_method == "icp":  # scattered outliers weighted 0 before the moments (robust start)
        from ._outliers import robust_pair

        da, db, removed, prepared = robust_pair(da, db)
    ma, mb = _moments(da, infos[0], order, opts.exact), _moments(db, infos[1], order, opts.exact)
    res = align_moments(ma, mb, allow_reflection=allow_reflection, refine=refine_method != "none",
                        method=method, refine_orders=refine_orders)
    starts: list[tuple[np.ndarray, np.ndarray]] = []
    if verifiable(da, db) and not res.degenerate:
        def solve(ma_: ObjectMoments, mb_: ObjectMoments) -> Alignment:
            return align_moments(ma_, mb_, allow_reflection=allow_reflection, refine=refine_method != "none",
                                 method=method, refine_orders=refine_orders)

        res, starts = checked_by_images(res, da, db, infos, solve, order=order, exact=opts.exact,  # type: ignore[arg-type]
                                        allow_reflection=allow_reflection)
    if refine_method == "moments+icp":  # two meshes: copies keep the exact moments (_clouds.MESH_EXACT)
        from ._clouds import MESH_EXACT

        refine_method = "moments" if res.invariant_distance <= MESH_EXACT else refine_method
    if refine_method in ("icp", "moments+icp"):
        fin = _finish_surfaces(res, da, db, removed, prepared, start, allow_reflection,
                               keep_moments=refine_method == "moments+icp")
        return with_init(fin, start, grids)
    if refine_method == "intensity" and start is not None:  # the init pose is one more start, the images choose
        res = intensity_from_starts(res, da, db,  # type: ignore[arg-type]
                                    [start[0], *([] if res.degenerate else [(res.rotation, res.translation)]), *starts],
                                    lambda r: _finish_by_intensity(r, da, db, ma), allow_reflection)  # type: ignore[arg-type]
    elif refine_method == "intensity" and not res.degenerate:
        res = _finish_by_intensity(res, da, db, ma)  # type: ignore[arg-type]
    elif refine_method == "intensity" and starts:
        # the moments and the images left the pose open: the intensity finish from the best starts decides
        res = intensity_from_starts(res, da, db, starts,  # type: ignore[arg-type]
                                    lambda r: _finish_by_intensity(r, da, db, ma), allow_reflection)  # type: ignore[arg-type]
    return with_init(res, start, grids)


def _finish_surfaces(res: Alignment, da: Density, db: Density, removed: dict[str, float], prepared: dict[str, Any],
                     start: Any, allow_reflection: bool, *, keep_moments: bool) -> Alignment:
    """The ICP finish of two meshes or point sets (:func:`~invpose.objects3d._clouds.finish_by_icp`). With
    ``keep_moments`` (two meshes that are no copies) an ICP pose that the surfaces do not confirm
    (degenerate: ambiguous, or no match) gives way to the moment alignment, with a warning: two different
    shapes get the moments' best fit, as before the ICP finish (what shape analysis asks for), and a
    symmetric pair the moments' own verdict."""
    from dataclasses import replace

    from ._clouds import finish_by_icp

    fin = finish_by_icp(res, da, db, removed, allow_reflection, [] if start is None else [start[0]],
                        solve=moment_pose, prepared=prepared)
    if keep_moments and fin.degenerate:
        return replace(res, warnings=(*res.warnings, f"the surfaces confirm no pose ({fin.reason}): the moment "
                                      "alignment is kept, a best fit where the two are different shapes"))
    return fin


#: Calibration of the intensity finish's uncertainty: rotation ``K_ROT * voxel / radius`` (radians),
#: translation ``K_MM * voxel`` (measured on benchmarks/bench_real.py, see docs/objects3d.md).
INTENSITY_K_ROT = 0.01
INTENSITY_K_MM = 0.012


def _finish_by_intensity(res: Alignment, a: Volume, b: Volume, ma: ObjectMoments) -> Alignment:
    """The moment alignment finished by rigid Mattes mutual information (SimpleITK), rotation centre at
    a's centroid (:func:`invpose.objects3d.intensity.refine_intensity`)."""
    from dataclasses import replace

    from .intensity import refine_intensity

    fin = refine_intensity(a, b, res.rotation, res.translation, centre=ma.centroid)
    voxel = float(np.mean([abs(np.linalg.det(v.affine[:3, :3])) ** (1 / 3) for v in (a, b)]))
    unc = {"rotation_deg": float(np.degrees(INTENSITY_K_ROT * voxel / ma.radius)),
           "translation": INTENSITY_K_MM * voxel}
    info = {"method": "intensity", "metric_before": fin.metric_before, "metric_after": fin.metric_after,
            "moved_deg": fin.moved_deg, "moved_mm": fin.moved_mm, "moments": res.refine}
    warnings = res.warnings
    if not fin.improved:
        warnings += ("the intensity finish did not improve the mutual information: the moment pose is kept",)
        unc = res.uncertainty
    elif fin.moved_deg > 3 * max(res.uncertainty.get("rotation_deg", 0.0), 1.0):
        warnings += (f"the intensity finish moved the pose by {fin.moved_deg:.2g} deg, far more than the moment "
                     "pose's uncertainty: check the result (--refine moments gives the moment pose)",)
    return replace(res, rotation=fin.rotation, translation=fin.translation, method=res.method + "+intensity",
                   warnings=warnings, refine=info, uncertainty=unc)


def align_moments(ma: ObjectMoments, mb: ObjectMoments, *, allow_reflection: bool = False, refine: bool = True,
                  method: Method = "auto", refine_orders: tuple[int, ...] = (2, 3)) -> Alignment:
    """:func:`align` from precomputed :class:`ObjectMoments` (the moment part only).

    Parameters
    ----------
    ma, mb : ObjectMoments
        From :func:`~invpose.objects3d._moments_of.object_moments`.
    allow_reflection, method, refine_orders
        As :func:`align`.
    refine : bool, keyword-only
        Refine the closed form by least squares over the moments.

    Returns
    -------
    Alignment


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995, eq. (23) and Sec. 6.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import align_moments, object_moments
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> pts, _ = sample_points(n=500)
    >>> R = matrix_from_rotvec([0.2, 0.4, -0.3])
    >>> res = align_moments(object_moments(pts), object_moments(pts @ R.T))
    >>> round(angle_between(res.rotation, R), 6)
    0.0
    """
    proper = not allow_reflection
    order = min(ma.order, mb.order)
    pa, pb, chosen, warnings = _closed_form(ma, mb, method, proper)
    ia = invariants_from_moments(ma, order, reflection_invariant=allow_reflection, scale_invariant=True)
    ib = invariants_from_moments(mb, order, reflection_invariant=allow_reflection, scale_invariant=True)
    inv_dist = distance_between(ia, ib)
    warnings += list(pa.warnings) + list(pb.warnings)
    cond = min(pa.conditioning, pb.conditioning)
    inputs = (dict(ma.info), dict(mb.info))
    if pa.degenerate or pb.degenerate:
        reason = pa.reason if pa.degenerate else pb.reason
        nan3 = np.full((3, 3), np.nan)
        return Alignment(nan3, np.full(3, np.nan), False, cond, True, reason, chosen, inv_dist, float("nan"), 0.0,
                         tuple(warnings), pa, pb, 0.0, inputs, {"method": "none"}, {})
    R = R0 = pb.rotation @ pa.rotation.T
    orders = tuple(o for o in refine_orders if o <= order)
    fit = MomentMismatch(ma.spherical, mb.spherical, {n: ma.scale(n) for n in range(order + 1)},
                         {n: mb.scale(n) for n in range(order + 1)}, orders)
    step, ambiguity, sigma = 0.0, 0.0, float("nan")
    if refine:
        hyps = candidates(ma, mb, chosen, R, None)
        if proper:  # the rotoreflections are the mirror check's candidates (R0, a rotation, is not one)
            hyps, mirrored = by_parity(hyps)
        choice = best_hypothesis(fit, hyps)
        label, ref, ambiguity = choice.label, choice.refinement, choice.ambiguity
        before = choice.start_residuals[0] if hyps[0][1] is R0 else fit.residual(R0)
        R, residual, step, sigma = ref.rotation, ref.residual_after, ref.step_deg, ref.sigma_deg
        chosen = label + "+refined"
        if ambiguity > AMBIGUITY_WARN:
            why = ("the object is nearly symmetric and the answer may be one of its symmetric twins"
                   if inv_dist <= CONGRUENT_TOL else "the best fit between these different objects is not unique")
            warnings.append("another alignment explains the moments almost as well "
                            f"(residual ratio {ambiguity:.2f}): {why}")
        if proper:
            warnings += _mirror_warning(fit, mirrored, residual)
    else:
        residual = before = fit.residual(R)
    if inv_dist > CONGRUENT_TOL:
        warnings.append(f"invariant distance {inv_dist:.3g}: the objects may not be congruent")
    t = mb.centroid - R @ ma.centroid
    unc = _uncertainty_from(sigma, ma.radius, mb.radius)
    # undetermined for congruent copies: a symmetric twin fits as well, or the rotation-dependent moments
    # are at the level of their own misfit (a nearly isotropic object under sampling noise); different
    # objects (a template and a patient) keep their best fit, with warnings
    congruent = inv_dist <= CONGRUENT_TOL
    reason = _isotropic_within_sampling(ma) or _isotropic_within_sampling(mb)
    if reason:
        pass
    elif congruent and ambiguity > AMBIGUITY_DEGENERATE:
        reason = "two distinct alignments fit the moments equally well (symmetric object)"
    elif congruent and unc["rotation_deg"] > UNDETERMINED_DEG:
        reason = (f"the moments determine the rotation only to ~{unc['rotation_deg']:.2g} deg: the object is "
                  "nearly isotropic and its rotation-dependent moments are at the level of the sampling noise")
    degenerate = bool(reason)
    info = {"method": "moments" if refine else "none", "metric_before": before,
            "metric_after": residual, "moved_deg": step, "moved_mm": None}
    return Alignment(R, t, bool(np.linalg.det(R) < 0), cond, degenerate, reason, chosen, inv_dist, residual, step,
                     tuple(warnings), pa, pb, ambiguity, inputs, info, unc)


#: Sampling floor of a volume's scale-free anisotropy, ``SAMPLING_FLOOR * (voxel / r)^2``: anti-aliased
#: voxel balls (r = 3.5..10.5 voxels, off-grid centres) measure 0.07-0.1 (voxel / r)^2; real objects
#: (MNI152 heads, asymmetric blobs) measure 0.1-1.6, far above it.
SAMPLING_FLOOR = 0.5


def _isotropic_within_sampling(m: ObjectMoments) -> str:
    """A reason when a volume's rotation-dependent moments (orders 2, 3, ``l > 0``, scale-free
    ``|F_nl| / (m0 r^n)``) are no larger than the sampling of a ball on its grid makes them; else ``""``."""
    voxel = m.info.get("voxel")
    if not voxel:
        return ""
    keys = [k for k in m.spherical if k[0] in (2, 3) and k[1] > 0]
    aniso = max(invariant_norm(m.spherical[k]) / m.scale(k[0]) for k in keys)
    floor = SAMPLING_FLOOR * (voxel / m.radius) ** 2
    if aniso >= floor:
        return ""
    return (f"the object is isotropic within its sampling noise (anisotropy {aniso:.2g} < {floor:.2g}, the level "
            "a voxelized ball of its size reaches): its rotation is undetermined")


def _closed_form(ma: ObjectMoments, mb: ObjectMoments, method: Method, proper: bool
                 ) -> tuple[Any, Any, str, list[str]]:
    """Both objects' closed-form poses by ``method`` (``"auto"``: the first well-conditioned one, then the
    others where it is degenerate), the method used, and the notes and fallback warnings."""
    chosen = choose_method([ma, mb]) if check_method(method) == "auto" else method
    pa = pose_from_moments(ma, method=chosen, proper_only=proper)
    pb = pose_from_moments(mb, method=chosen, proper_only=proper)
    warnings: list[str] = [n for m in (ma, mb) for n in m.info.get("notes", [])]
    if (pa.degenerate or pb.degenerate) and method == "auto":
        for other in fallback_order(chosen):
            qa = pose_from_moments(ma, method=other, proper_only=proper)
            qb = pose_from_moments(mb, method=other, proper_only=proper)
            if not (qa.degenerate or qb.degenerate):
                warnings.append(f"{chosen} was degenerate ({(pa if pa.degenerate else pb).reason}); used {other}")
                pa, pb, chosen = qa, qb, other
                break
    return pa, pb, chosen, warnings


def moment_pose(ma: ObjectMoments, mb: ObjectMoments) -> tuple[np.ndarray, np.ndarray] | None:
    """The closed-form moment pose ``(R, t)`` of a proper rotation taking ``ma``'s object onto ``mb``'s,
    or None where it is degenerate: :func:`align_moments` without the invariants, the refinement and the
    checks (the candidates of a partial view's half-space cuts, ``objects3d._clouds``, need only the pose:
    26 of them cost 40 ms through :func:`align_moments`, most of it the invariants).

    Parameters
    ----------
    ma, mb : ObjectMoments

    Returns
    -------
    (R, t) or None
        ``R`` of shape (3, 3), ``t`` of shape (3,).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import object_moments
    >>> from invpose.objects3d.align import moment_pose
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> pts, _ = sample_points(n=500)
    >>> R = matrix_from_rotvec([0.2, 0.4, -0.3])
    >>> Re, te = moment_pose(object_moments(pts), object_moments(pts @ R.T + 1.0))
    >>> round(angle_between(Re, R), 6), bool(np.allclose(te, Re @ -pts.mean(0) + R @ pts.mean(0) + 1.0))
    (0.0, True)
    """
    pa, pb, _, _ = _closed_form(ma, mb, "auto", True)
    if pa.degenerate or pb.degenerate:
        return None
    R = pb.rotation @ pa.rotation.T
    return R, mb.centroid - R @ ma.centroid


def _uncertainty_from(sigma_deg: float, radius_a: float, radius_b: float) -> dict[str, float]:
    """Standard uncertainty of the pose: the calibrated rotation sigma, and the displacement that a
    rotation error of that size makes at the objects' rms radius (the translation follows the centroids)."""
    rot = UNCERTAINTY_GAIN * sigma_deg
    shift = TRANSLATION_GAIN * np.radians(rot) * 0.5 * (radius_a + radius_b)
    return {"rotation_deg": float(rot), "translation": float(shift)}


def _mirror_warning(fit: MomentMismatch, hyps: list[Hypothesis], residual: float) -> list[str]:
    """A warning when the best rotoreflection (of the candidates ``hyps``) fits the moments much better
    than the best rotation."""
    if residual < MIRROR_FLOOR:
        return []  # an exact fit: no rotoreflection can fit much better
    if not hyps:
        return []
    choice = best_hypothesis(fit, hyps, n_refine=2, alternative=False, start_bound=MIRROR_GATE * residual)
    if choice is None:  # every mirrored start is far worse than the rigid fit: not refined
        return []
    mirrored = choice.refinement  # no ambiguity needed
    if mirrored.residual_after < MIRROR_WARN * residual:
        return [f"a mirrored alignment fits much better (moment residual {mirrored.residual_after:.3g} vs "
                f"{residual:.3g}): check for a left-right flip in a header; --allow-reflection permits it"]
    return []
