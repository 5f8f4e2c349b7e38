"""Separating a region from its background in a real image: the weight ``F(x, y)`` of Kanatani's features.

Kanatani's features (Kanatani (1987), eqs. 6.3-6.7) are linear in an image ``F(x, y)`` that
is zero off the object. A photograph is not zero there: the background has a level (a black that is
1, not 0), noise and compression artefacts, and over a whole frame these add up to more weight than
the region (two views then give the rotation of the frame, ~110 deg off). The two views' gain
(exposure) and offset also differ, and a bright region clips at the sensor's top value.

The model, measured per image (:func:`estimate_region_model`):

* background level ``b`` = the median of a border ring (the object is inside the frame: Kanatani's
  premise, Sec. 1); noise ``sigma`` = ``sqrt(2 pi)`` times the mean upper deviation from ``b`` in the
  ring (for a normal distribution ``E[max(x - b, 0)] = sigma / sqrt(2 pi)``: one-sided, so a
  background clipped at 0 is measured right), at least the quantization step / sqrt(12);
* the region's support: the pixels where the image smoothed by a Gaussian (sd 2 px) is above
  ``t = 2 sigma_s sqrt(2 ln N)`` (twice the largest of the frame's N smoothed background noise
  values; ``sigma_s`` measured as ``sigma`` on the smoothed ring, so correlated noise such as JPEG's
  counts as it is), without specks of fewer than 9 pixels, closed, holes filled, and dilated by
  one pixel. Smoothing first lets dark texture (a few grey levels) be told from the noise by its
  extent, and puts the anti-aliased rim, whose pixels are partly covered, inside. Pixels darker
  than ``0.1 s`` stay on it only next to a brighter pixel or enclosed by brighter ones: JPEG's
  ringing outside an edge, whose negative lobes the decoder clipped at 0, is rectified mass that
  view A does not have (measured: median error 0.05 -> 0.014 deg at q70);
* weight ``w = max(u, 0) / s`` on the support, 0 off it, with ``u = I - b`` and ``s`` the mean of
  ``u`` over the support's pixels brighter than ``0.3 s`` (a fixed point; under the invariant
  measure, eq. 5.12, when the focal length is known): the rim, a compression halo and dark texture
  stay out of it. On the support ``w`` is linear in the image, as the features need: a pixel's value is the
  average of the scene over its square in every view, and only a linear weight commutes with that
  average (a nonlinear one, a threshold or a ramp, gives errors of ~0.03 deg on textured regions
  even without noise). Zero-mean noise and compression errors then average out instead of being
  rectified. Dividing by ``s`` removes the gain and subtracting ``b`` the offset: the features and
  the equivalence test are gain- and offset-free.

For two views (:func:`pair_models`) the support threshold is one scene intensity, the larger of the
two views' (in units of ``s``), so a noisy view and a clean one cut dark texture at the same level;
and where either view has region pixels at its top value (255 for 8-bit, 65535 for 16-bit), both
are capped at one scene intensity, ``w = min(u, c) / s``, ``c_B`` just below the top value and
``c_A = c_B / gain``. The relative gain is the median ratio of matching quantiles of the two views'
interior intensities below the clipped part (camera rotation does not change that distribution under
the invariant measure).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy import ndimage

from ..errors import InputError
from ._region_stats import _border_ring, _integer_top, _quantiles, _rho, _smooth, _support, _upper_sd

__all__ = ["IMAGING_NOISE", "RegionModel", "estimate_region_model", "pair_models", "pair_weights", "region_weights"]

#: Relative feature noise of real imaging beyond pixelization (``Features.imaging_noise``): measured on
#: 10 pairs of benchmarks/bench_camera_real.py, where JPEG q70 moves the relative solid angle of
#: equivalent pairs by up to ~1.4% and their shape terms by up to ~0.45%; the equivalence threshold
#: ``4 * |(noise_a, noise_b, 3e-3, 3e-3)|`` is then ~1.8e-2 (docs/camera.md).
IMAGING_NOISE = 3e-3
#: Region pixels at the top value, as a fraction, from which a view counts as clipped.
_CLIP_MIN = 2e-3
#: Pixels darker than this fraction of the scale count only next to brighter ones or enclosed by them.
_CUT = 0.1
#: The scale is the mean intensity over the pixels brighter than this fraction of it.
_TAU = 0.3


@dataclass(frozen=True)
class RegionModel:
    """Background, support threshold, scale and cap of one image (see the module docstring).

    Attributes
    ----------
    level : float
        Background level ``b`` (image units).
    noise : float
        Background noise ``sigma`` (image units, >= quantization step / sqrt(12)).
    threshold : float
        Support threshold above ``level`` on the smoothed image (image units).
    scale : float
        ``s``: the mean of ``I - level`` over the region's interior; the weights are in units of ``s``.
    cap : float or None
        ``c``: weights are ``min(I - level, c)`` (both views of a pair, where one is clipped).
    top : float or None
        The image's top value (255 or 65535 for integer data; ``None`` for float data).
    clipped_fraction : float
        Fraction of the region's bright pixels (``I - level > 0.3 scale``) at the top value.
    kept_fraction : float
        Fraction of the image's pixels on the support.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import estimate_region_model
    >>> from invpose.camera.synthetic import ellipse_region, render
    >>> coverage = render(ellipse_region((31.5, 31.5), (12.0, 6.0), 0.3), (64, 64), 100.0)
    >>> photo = np.round(20 + 200 * coverage).astype(np.uint8)  # 8-bit, background 20, no noise
    >>> model = estimate_region_model(photo)
    >>> model.level, model.top, bool(np.allclose(model.weights(photo)[coverage == 1.0], 200.0 / model.scale))
    (20.0, 255.0, True)
    """

    level: float
    noise: float
    threshold: float
    scale: float
    cap: float | None
    top: float | None
    clipped_fraction: float
    kept_fraction: float
    cut: float = 0.0

    def support(self, image: np.ndarray, *, smoothed: np.ndarray | None = None) -> np.ndarray:
        """Boolean (H, W): the region's support in ``image`` (see the module docstring); ``smoothed``:
        the image already smoothed (``_smooth``), to save the smoothing."""
        img = np.asarray(image, dtype=np.float64)
        sm = _smooth(img) if smoothed is None else smoothed
        sup = _support(sm - self.level > self.threshold)
        if self.cut > 0:  # drop the rectified ringing outside the edge (JPEG), keep enclosed dark texture
            core = ndimage.binary_dilation(img - self.level > self.cut, ndimage.generate_binary_structure(2, 1))
            sup &= ndimage.binary_fill_holes(core)
        return sup

    def weights(self, image: np.ndarray, *, smoothed: np.ndarray | None = None) -> np.ndarray:
        """The weight image ``max(min(I - level, cap), 0) / scale`` on the support, shape (H, W)."""
        u = np.asarray(image, dtype=np.float64) - self.level
        if self.cap is not None:
            u = np.minimum(u, self.cap)
        return np.where(self.support(image, smoothed=smoothed), np.maximum(u, 0.0), 0.0) / self.scale

    def as_dict(self) -> dict:
        return {"level": self.level, "noise": self.noise, "threshold": self.threshold, "scale": self.scale,
                "cap": self.cap, "clipped_fraction": self.clipped_fraction, "kept_fraction": self.kept_fraction}


def _bright(u: np.ndarray, support: np.ndarray, rho: np.ndarray | None) -> tuple[np.ndarray, float]:
    """The region's bright part ``u > TAU s`` and ``s``, the (``rho``-weighted) mean of ``u`` there.

    Fixed point from ``s`` = the mean over the support, three steps. The partly covered rim, any
    compression halo and dark texture fall below ``TAU s``, so their share, which differs from view to
    view, does not move ``s``; the set is defined relative to ``s``, so ``s`` is gain-equivariant, and
    a mean is linear, so zero-mean noise and compression errors average out.
    """
    wt = np.ones(u.shape) if rho is None else rho
    sel = support
    for _ in range(4):
        den = np.sum(wt[sel])
        s = float(np.sum(u[sel] * wt[sel]) / den) if den > 0 else 0.0
        if not s > 0:
            raise InputError("the region has no intensity above the background")
        sel = support & (u > _TAU * s)
    return sel, s


def _with_scale(model: RegionModel, img: np.ndarray, sm: np.ndarray, rho: np.ndarray | None) -> RegionModel:
    """The model with its scale ``s`` (:func:`_bright`) of ``min(u, cap)`` on its support."""
    u = img - model.level
    if model.cap is not None:
        u = np.minimum(u, model.cap)
    sup = model.support(img, smoothed=sm)
    return replace(model, scale=_bright(u, sup, rho)[1], kept_fraction=float(np.mean(sup)))


def estimate_region_model(
    image: np.ndarray,
    *,
    level: float | None = None,
    border: int | None = None,
    focal: float | None = None,
    principal_point: tuple[float, float] | None = None,
) -> RegionModel:
    """Background level and noise from the border ring, the support threshold and the region's scale.

    Parameters
    ----------
    image : ndarray of shape (H, W)
        Non-negative gray image (8-bit, 16-bit or float values).
    level : float, optional
        The background level; default: the median of the border ring.
    border : int, optional
        Width of the border ring in pixels; default ``max(2, min(H, W) // 64)``.
    focal : float, optional
        Focal length in pixels: the scale is then a mean under the invariant measure (Kanatani (1987), eq. (5.12)).
    principal_point : (cx, cy), optional
        Default the image centre.

    Returns
    -------
    RegionModel (no cap: see :func:`pair_models`)

    Raises
    ------
    InputError
        Not 2-D, not finite, or no pixel stands out of the background noise.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Sec. 1 (the object inside the frame), eq. (5.12) (the invariant measure).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> rng = np.random.default_rng(0)
    >>> def photo(coverage):  # 8-bit: background 20, region 220, noise 2
    ...     return np.clip(np.round(20 + 200 * coverage + rng.normal(0, 2, coverage.shape)), 0, 255).astype(np.uint8)
    >>> photo_a, photo_b = photo(view_a), photo(view_b)
    >>> from invpose.camera import estimate_region_model
    >>> model = estimate_region_model(photo_a)
    >>> model.level, bool(1.5 < model.noise < 2.5), bool(185.0 < model.scale < 205.0)
    (20.0, True, True)
    """
    return _estimate(np.asarray(image, dtype=np.float64), level, border, focal, principal_point)[0]


def _estimate(img, level, border, focal, principal_point) -> tuple[RegionModel, np.ndarray]:
    """:func:`estimate_region_model` and the smoothed image."""
    if img.ndim != 2 or img.size == 0:
        raise InputError(f"image must be 2-D (H, W), got shape {img.shape}")
    if not np.all(np.isfinite(img)):
        raise InputError("image contains NaN or infinite values")
    H, W = img.shape
    width = max(2, min(H, W) // 64) if border is None else int(border)
    ring = _border_ring(img, width)
    b = float(np.median(ring)) if level is None else float(level)
    if not np.isfinite(b):
        raise InputError(f"the background level must be finite, got {level}")
    step, top = _integer_top(img)
    floor = max(step / np.sqrt(12.0), 1e-9 * float(np.abs(img).max()), 1e-300)
    sigma = max(_upper_sd(ring - b), floor)
    smooth = _smooth(img)
    # the smoothed noise (a Gaussian of sd 2 px averages ~ 4 pi 2^2 = 50 independent pixels: / 7)
    ring_s = _border_ring(smooth, width)
    b_s = float(np.median(ring_s)) if level is None else b  # clipped noise: the smoothed level is higher
    sigma_s = max(_upper_sd(ring_s - b_s), floor / 7.0)
    # above the level: the smoothed level plus twice the largest of N normal deviates (sd sqrt(2 ln N))
    thr = max(b_s - b, 0.0) + 2.0 * sigma_s * np.sqrt(2.0 * np.log(img.size))
    above = smooth - b > thr
    if not np.any(above):
        raise InputError(f"no pixel stands out of the background (level {b:.4g}, noise {sigma:.3g}): "
                         "no region to measure")
    rho = None if focal is None else _rho(img.shape, focal, principal_point)
    model = _with_scale(RegionModel(b, sigma, float(thr), 1.0, None, top, 0.0, 0.0), img, smooth, rho)
    model = _with_scale(replace(model, cut=_CUT * model.scale), img, smooth, rho)
    if top is None:
        return model, smooth
    bright = _bright(img - b, model.support(img, smoothed=smooth), rho)[0]
    return replace(model, clipped_fraction=float(np.mean(img[bright] >= top - 0.5))), smooth


def pair_models(
    image_a: np.ndarray,
    image_b: np.ndarray,
    focal: float,
    principal_point: tuple[float, float] | None = None,
    *,
    background: str | float | tuple | None = "auto",
) -> tuple[RegionModel | None, RegionModel | None]:
    """Region models of two views: one support threshold and, where a view is clipped, one cap.

    Parameters
    ----------
    image_a, image_b : ndarray of shape (H, W)
        The two views (gray images).
    focal : float
        Focal length in pixels (the scale and the quantiles are under the invariant measure).
    principal_point : (cx, cy), optional
        Default the image centre; a pair ``((cx, cy), (cx_b, cy_b))`` gives one per view.
    background : "auto", float, (a, b) or None
        Per view: ``"auto"`` (border ring), a level, or ``None`` (raw values: no model).

    Returns
    -------
    (RegionModel or None, RegionModel or None)
        One model per view (``None`` where ``background`` is ``None`` for it).

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, eq. (5.12) (the invariant measure).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> rng = np.random.default_rng(0)
    >>> def photo(coverage):  # 8-bit: background 20, region 220, noise 2
    ...     return np.clip(np.round(20 + 200 * coverage + rng.normal(0, 2, coverage.shape)), 0, 255).astype(np.uint8)
    >>> photo_a, photo_b = photo(view_a), photo(view_b)
    >>> from invpose.camera import estimate_camera_rotation, pair_models
    >>> model_a, model_b = pair_models(photo_a, photo_b, 120.0)
    >>> ga = rotation_features(photo_a, 120.0, background=model_a)
    >>> gb = rotation_features(photo_b, 120.0, background=model_b)
    >>> est = estimate_camera_rotation(ga, gb)
    >>> bool(np.degrees(Rotation.from_matrix(est.rotation.T @ R).magnitude()) < 0.5)
    True
    """
    return _pair_models(image_a, image_b, focal, principal_point, background)[0]


def per_view_principal_points(principal_point: Any) -> list[Any]:
    """``None``, one ``(cx, cy)`` for both views, or a pair ``((cx, cy), (cx_b, cy_b))`` -> one per view."""
    if principal_point is None:
        return [None, None]
    pp = np.asarray(principal_point, dtype=float)
    if pp.shape == (2, 2):
        return [tuple(pp[0]), tuple(pp[1])]
    return [tuple(pp.reshape(2)), tuple(pp.reshape(2))]


def _pair_models(image_a, image_b, focal, principal_point, background):
    """:func:`pair_models` and the two smoothed images (None for a view without a model)."""
    levels = background if isinstance(background, tuple) else (background, background)
    pps = per_view_principal_points(principal_point)
    imgs = [np.asarray(im, dtype=np.float64) for im in (image_a, image_b)]
    models, sms = [], []
    for img, lv, pp in zip(imgs, levels, pps):
        if lv is None:
            models.append(None)
            sms.append(None)
            continue
        if isinstance(lv, str) and lv != "auto":
            raise InputError(f"background must be 'auto', a number or none, got {lv!r}")
        m, sm = _estimate(img, None if isinstance(lv, str) else float(lv), None, focal, pp)
        models.append(m)
        sms.append(sm)
    ma, mb = models
    if ma is None or mb is None:
        return (ma, mb), sms
    rho = [_rho(im.shape, focal, pp) for im, pp in zip(imgs, pps)]
    rel = max(ma.threshold / ma.scale, mb.threshold / mb.scale)  # one scene intensity
    ma, mb = (_with_scale(replace(m, threshold=rel * m.scale, cut=_CUT * m.scale), im, sm, r)
              for m, im, sm, r in zip((ma, mb), imgs, sms, rho))
    if max(ma.clipped_fraction, mb.clipped_fraction) >= _CLIP_MIN:
        ma, mb = _common_cap(imgs, sms, (ma, mb), rho)
    return (ma, mb), sms


def _common_cap(imgs, sms, models, rho):
    """Cap both views at one scene intensity below the clipped one (see the module docstring)."""
    ma, mb = models
    # matching quantiles of the support's upper part (the lower holds the rim), below the clipped part
    p_hi = max(1.0 - max(ma.clipped_fraction, mb.clipped_fraction) - 0.01, 0.5)
    p = np.linspace(0.2 * p_hi, p_hi, 25)
    q = []
    for img, sm, m, r in zip(imgs, sms, models, rho):
        sel = _bright(np.minimum(img - m.level, m.cap if m.cap is not None else np.inf),
                      m.support(img, smoothed=sm), r)[0]
        q.append(_quantiles(img[sel] - m.level, r[sel], p))
    gain = float(np.median(q[1] / np.maximum(q[0], 1e-300)))  # b / a
    caps = [np.inf if m.top is None else m.top - m.level - 2.0 * m.noise - 1.0 for m in models]
    c = min(caps[0] * gain, caps[1])  # in b's units
    return tuple(_with_scale(replace(m, cap=cap), img, sm, r)
                 for m, cap, img, sm, r in zip(models, (c / gain, c), imgs, sms, rho))


def _two_valued(image: np.ndarray) -> np.ndarray | None:
    """A mask image (exactly two values, e.g. 0/255 or False/True) as 0/1 weights; else None."""
    img = np.asarray(image)
    if np.unique(img[:: max(1, img.shape[0] // 64), :: max(1, img.shape[1] // 64)]).size > 2:
        return None
    vals = np.unique(img)
    return (img == vals[1]).astype(np.float64) if vals.size == 2 else None


def region_weights(
    image: np.ndarray,
    background: str | float | None = "auto",
    focal: float | None = None,
    principal_point: tuple[float, float] | None = None,
) -> tuple[np.ndarray, RegionModel | None]:
    """One view's weight image and model (``None``: a mask or raw values); for two views with clipping
    or unequal noise use :func:`pair_weights`.

    Parameters
    ----------
    image : ndarray of shape (H, W)
    background : "auto", float or None
        ``"auto"``: level from the border ring; a number: that level; ``None``: raw values.
    focal, principal_point : optional
        For the invariant-measure mean of the scale (see :func:`estimate_region_model`).

    Returns
    -------
    weights : ndarray of shape (H, W)
    model : RegionModel or None
    """
    if background is None:
        return np.asarray(image), None
    two = _two_valued(image)
    if two is not None:
        return two, None
    if isinstance(background, str) and background != "auto":
        raise InputError(f"background must be 'auto', a number or None, got {background!r}")
    model = estimate_region_model(image, level=None if isinstance(background, str) else float(background),
                                  focal=focal, principal_point=principal_point)
    return model.weights(image), model


def pair_weights(
    image_a: np.ndarray,
    image_b: np.ndarray,
    focal: float,
    principal_point: tuple[float, float] | None = None,
    *,
    background: str | float | tuple | None = "auto",
) -> tuple[np.ndarray, np.ndarray, tuple[RegionModel | None, RegionModel | None]]:
    """The weight images of two views of one region, and their models (``None``: mask or raw values).

    A two-valued image (a mask such as 0/255) gives 0/1 weights; other images go through
    :func:`pair_models`. ``background=None`` keeps the raw values.

    Returns
    -------
    weights_a, weights_b : ndarray of shape (H, W)
    models : (RegionModel or None, RegionModel or None)

    Parameters
    ----------
    image_a, image_b : ndarray of shape (H, W)
        The two views (gray images or two-valued masks).
    focal : float
        Focal length in pixels.
    principal_point : (cx, cy), optional
        Default the image centre.
    background : "auto", float, (a, b) or None
        As in :func:`pair_models`.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> rng = np.random.default_rng(0)
    >>> def photo(coverage):  # 8-bit: background 20, region 220, noise 2
    ...     return np.clip(np.round(20 + 200 * coverage + rng.normal(0, 2, coverage.shape)), 0, 255).astype(np.uint8)
    >>> photo_a, photo_b = photo(view_a), photo(view_b)
    >>> from invpose.camera import pair_weights
    >>> mask_a = np.where(view_a > 0.5, 255, 0).astype(np.uint8)  # a 0/255 mask: 0/1 weights, no model
    >>> wa, wb, (model_a, model_b) = pair_weights(mask_a, photo_b, 120.0)
    >>> model_a is None, float(wa.max()), bool(abs(model_b.level - 20.0) < 1.0)
    (True, 1.0, True)
    """
    levels = background if isinstance(background, tuple) else (background, background)
    masks = [None if lv is None else _two_valued(im) for im, lv in zip((image_a, image_b), levels)]
    bg = tuple(None if m is not None else lv for m, lv in zip(masks, levels))
    models, sms = _pair_models(image_a, image_b, focal, principal_point, bg)
    out = [mask if mask is not None else model.weights(im, smoothed=sm) if model is not None else np.asarray(im)
           for im, mask, model, sm in zip((image_a, image_b), masks, models, sms)]
    return out[0], out[1], models
