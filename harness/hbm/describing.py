"""The paper's describing functions of the dead zone (eqs. 10a-f), with analytic slopes.

For delta = d_m + d_c cos + d_s sin (amplitude d_a = hypot(d_c, d_s)) and the dead zone f with
half gap h, the mean and first harmonic of f(delta) are exactly

    g_m = N^m d_m,  g_c = N^a d_c,  g_s = N^a d_s,       mu_pm = (+-h - d_m) / d_a
    N^m d_m = d_m + d_a/2 [G(mu_+) - G(mu_-)],  N^a = 1 - 1/2 [H(mu_+) - H(mu_-)].

(The paper writes b_k where the model has the half gap h = b/2; f(x) = x + (|x-h| - |x+h|)/2,
and G(mu) d_a is the mean of |delta - c| with mu = (c - d_m)/d_a.) This is a method, not the
model: the linear parts of the equations still come from the assembled GearSystem.
"""

from __future__ import annotations

import numpy as np

#: Below this amplitude (relative to max(h, |d_m|, tiny)) the signal counts as constant.
_SMALL = 1e-12


def _g_h_and_slopes(mu: np.ndarray) -> tuple[np.ndarray, ...]:
    """G, G', G - mu G', H, H' of eqs. 10d-e in one pass, branch-free (this runs in every
    residual evaluation of the DF method, for arrays of a dozen meshes, so the cost is the
    number of numpy calls). With m = clip(mu, -1, 1): (2/pi) asin m is G' everywhere (it is
    sign(mu) outside), sqrt(1 - m^2) vanishes outside, and G = |mu| outside is the inside
    formula (= 1 at |m| = 1) plus |mu| - 1."""
    m = np.minimum(np.maximum(mu, -1.0), 1.0)
    asin = np.arcsin(m)
    sq = np.sqrt(1.0 - m * m)
    c = 2.0 / np.pi
    g = c * (m * asin + sq) + (np.abs(mu) - np.abs(m))
    return g, c * asin, c * sq, c * (asin + m * sq), (2.0 * c) * sq


def dead_zone_harmonics(
    mean: np.ndarray, cos: np.ndarray, sin: np.ndarray, half_gap: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Mean and first harmonic of f(delta) per mesh, and their Jacobian.

    Returns (g, dg) with g (n_mesh x 3) = [g_m, g_c, g_s] and dg (n_mesh x 3 x 3) =
    d[g_m, g_c, g_s] / d[d_m, d_c, d_s] (all in the units of delta).
    """
    mean, cos, sin, h = (np.asarray(a, dtype=float) for a in (mean, cos, sin, half_gap))
    amp = np.hypot(cos, sin)
    floor = _SMALL * np.maximum(np.maximum(h, np.abs(mean)), 1e-300)
    amp_safe = np.maximum(amp, floor)
    mu = np.stack([h - mean, -h - mean]) / amp_safe  # rows: mu_+, mu_-
    gf, gs, gminus, hf, hs = _g_h_and_slopes(mu)
    g_mean = mean + 0.5 * amp_safe * (gf[0] - gf[1])
    n_a = 1.0 - 0.5 * (hf[0] - hf[1])
    # slopes of the mean part: d/dd_m and d/dd_a (G - mu G' = 2/pi sqrt(1 - mu^2) inside, 0 out)
    dgm_dm = 1.0 - 0.5 * (gs[0] - gs[1])
    dgm_da = 0.5 * (gminus[0] - gminus[1])
    dna_dm = (hs[0] - hs[1]) / (2.0 * amp_safe)
    muhs = mu * hs
    dna_da = (muhs[0] - muhs[1]) / (2.0 * amp_safe)
    big = amp > floor
    ux = np.where(big, cos / amp_safe, 1.0)  # d d_a / d d_c (direction of the harmonic)
    uy = np.where(big, sin / amp_safe, 0.0)
    g = np.stack([g_mean, n_a * cos, n_a * sin], axis=-1)
    harm = np.stack([cos, sin], axis=-1)  # (n_mesh, 2)
    dg = np.empty(g.shape + (3,))
    dg[..., 0, 0] = dgm_dm
    dg[..., 0, 1] = dgm_da * ux
    dg[..., 0, 2] = dgm_da * uy
    dg[..., 1:, 0] = dna_dm[..., None] * harm
    dg[..., 1:, 1:] = (dna_da[..., None] * harm)[..., :, None] * np.stack([ux, uy], axis=-1)[..., None, :]
    dg[..., 1, 1] += n_a
    dg[..., 2, 2] += n_a
    return g, dg
