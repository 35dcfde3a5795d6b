"""Random non-overlapping particle insertion that keeps φ̄ in the injection region (docs/design.md §3,
paper §3.1: "added constantly to the injection region such that the bulk solid volume fraction φ̄
is maintained in this region", z ∈ [l/10, l/5]).

Units: any consistent length unit (the DEM's SI metres, or lattice units); the frame is the shared
one (x wall-normal with the lower recessed plane at ``x_lo`` = 0, y spanwise periodic over ``h``,
z streamwise).

How φ̄ is measured (the documented choice)
------------------------------------------
``count="centre"`` (default; the convention of LIGGGHTS ``fix insert/pack`` with
``volumefraction_region``, which the paper's set-up used): the full volume of every sphere whose
centre lies in z_lo ≤ z < z_hi. One particle is then a fixed step V_p/V_region of φ̄ (≈ 0.0094 at
w/d = 1.8, h/d = 15, docs/design.md §3), and a fresh region can be filled to
the 0.36 cap (measured, seed 1: 0.359 at w/d = 1.8, 0.361 at w/d = 6).
``count="exact"`` (option): the exact volume of every sphere inside the slab (spherical
segments), smoother in time, but since candidate centres must lie in the slab its ends are
depleted and a fresh fill jams lower (≈ 0.30 at w/d = 1.8, 0.35 at w/d = 6).
The region volume is the channel volume between the recessed planes, x ∈ [x_lo, x_hi], over
y ∈ [0, h) and the slab, minus the solid obstacles (ridges) inside it — the volume open to the
suspension.

Insertion rule
--------------
Candidate centres are uniform in x ∈ [x_lo + R + c, x_hi − R − c], y ∈ [0, h), z ∈ [z_lo, z_hi]
(c = ``clearance``), drawn with the caller's seeded ``numpy.random.Generator`` in batches of 64
(``rng.random((64, 3))``; unused draws of the last batch are discarded, so a (Generator state,
inputs) pair always gives the same answer and leaves the same Generator state). A candidate is
kept when its gap to every particle (minimum image in y) and every obstacle box (y images too) is
≥ c, and while the missing volume is ≥ half a particle; it is accepted if it overshoots by at most
half a particle. So the achieved φ̄ is within ½ V_p / V_region of the target unless the region is
saturated (then below it, and ``saturated`` says so). The attempts are bounded
(``max_attempts``): random sequential addition jams near φ ≈ 0.38, so near the cap the loop stops
and reports instead of spinning. Targets above :data:`PHI_CAP` are refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..dem.sphere import sphere_volume

_BATCH = 64      # candidates drawn per rng call (rng.random((64, 3)))
PHI_CAP = 0.36   # docs/design.md §3: cap ≈ 0.36 (random sequential addition jams at ≈ 0.38)


@dataclass(frozen=True)
class InjectionRegion:
    """The injection slab of the channel and the solid obstacles that may intrude into it.

    ``x_lo``, ``x_hi``: the recessed wall planes; ``h``: the periodic y length; ``z_lo``, ``z_hi``:
    the slab; ``obstacles``: (n, 6) boxes (xlo, xhi, ylo, yhi, zlo, zhi) — the ridges, in the same
    format as ``solver.lbm.geometry.TestCell.ridge_boxes`` (scale them to the same units).
    """

    x_lo: float
    x_hi: float
    h: float
    z_lo: float
    z_hi: float
    obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))

    def __post_init__(self):
        obs = np.asarray(self.obstacles, dtype=np.float64).reshape(-1, 6)
        object.__setattr__(self, "obstacles", obs)
        if not (self.x_hi > self.x_lo and self.h > 0 and self.z_hi > self.z_lo):
            raise ParameterError("injection", "region needs x_hi > x_lo, h > 0 and z_hi > z_lo")

    @classmethod
    def channel(cls, w: float, a: float, h: float, l: float, obstacles=None) -> "InjectionRegion":
        """The paper's region: recessed planes at x = 0 and x = w + a, z ∈ [l/10, l/5]."""
        return cls(0.0, w + a, h, l / 10.0, l / 5.0,
                   np.zeros((0, 6)) if obstacles is None else obstacles)

    def near_obstacles(self, margin: float) -> np.ndarray:
        o = self.obstacles
        keep = (o[:, 5] > self.z_lo - margin) & (o[:, 4] < self.z_hi + margin)
        return o[keep]

    @property
    def volume(self) -> float:
        """Open volume: box between the recessed planes over the slab minus obstacle volume inside
        it (obstacles assumed not to overlap one another)."""
        v = (self.x_hi - self.x_lo) * self.h * (self.z_hi - self.z_lo)
        for xlo, xhi, ylo, yhi, zlo, zhi in self.obstacles:
            ex = max(0.0, min(xhi, self.x_hi) - max(xlo, self.x_lo))
            ey = min(max(0.0, yhi - ylo), self.h)
            ez = max(0.0, min(zhi, self.z_hi) - max(zlo, self.z_lo))
            v -= ex * ey * ez
        return v


@dataclass
class InjectionResult:
    """Outcome of one :func:`inject` call. ``positions``: (k, 3) new centres (same units/frame);
    φ̄ values are of the region (dimensionless); ``saturated``: the attempts ran out while at least
    half a particle was still missing; ``message`` says so in words."""

    positions: np.ndarray
    phi_before: float
    phi_achieved: float
    phi_target: float
    attempts: int
    saturated: bool
    message: str = ""

    @property
    def n_inserted(self) -> int:
        return len(self.positions)


def sphere_volume_in_slab(z, radius, z_lo: float, z_hi: float):
    """Volume of spheres (centres' z, radius) inside z_lo ≤ z ≤ z_hi (exact spherical segments)."""
    z = np.asarray(z, dtype=np.float64)
    R = np.broadcast_to(np.asarray(radius, dtype=np.float64), z.shape)
    t0 = np.clip(z_lo - z, -R, R)
    t1 = np.clip(z_hi - z, -R, R)
    prim = lambda t: R * R * t - t ** 3 / 3.0          # ∫ π(R² − t²) dt / π
    return math.pi * (prim(t1) - prim(t0))


def region_solid_fraction(positions, radius: float, region: InjectionRegion,
                          count: str = "centre") -> float:
    """φ̄ of the region for the given particles (see the module docstring for ``count``)."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    if count == "exact":
        vol = sphere_volume_in_slab(pos[:, 2], radius, region.z_lo, region.z_hi).sum()
    elif count == "centre":
        inside = (pos[:, 2] >= region.z_lo) & (pos[:, 2] < region.z_hi)
        vol = sphere_volume(radius, inside.sum())
    else:
        raise ParameterError("injection.count", f"must be 'exact' or 'centre', got {count!r}")
    return float(vol / region.volume)


def _boxes_clear(P, boxes, h, gap):
    """For points P (m, 3): True where every box is at distance ≥ gap (minimum over y images)."""
    if len(boxes) == 0:
        return np.ones(len(P), dtype=bool)
    b = boxes[None, :, :]
    px, py, pz = P[:, 0:1], P[:, 1:2], P[:, 2:3]
    dx = np.maximum(np.maximum(b[..., 0] - px, px - b[..., 1]), 0.0)
    dz = np.maximum(np.maximum(b[..., 4] - pz, pz - b[..., 5]), 0.0)
    dy = np.full(dx.shape, np.inf)
    for s in (-h, 0.0, h):
        y = py + s
        dy = np.minimum(dy, np.maximum(np.maximum(b[..., 2] - y, y - b[..., 3]), 0.0))
    return np.all(dx * dx + dy * dy + dz * dz >= gap * gap, axis=1)


def inject(positions, radius: float, region: InjectionRegion, phi_target: float,
           rng: np.random.Generator, *, count: str = "centre", clearance: float = 0.0,
           max_attempts: int | None = None) -> InjectionResult:
    """Insert particles until the region's φ̄ is within half a particle of ``phi_target``.

    ``positions`` (n, 3): all particles present (only those near the slab are looked at);
    ``radius``: particle radius (monodisperse); ``rng``: the trial's seeded Generator (advanced);
    ``clearance``: minimum gap to particles, walls and ridges; ``max_attempts``: bound on candidate
    draws in this call (default 1000 + 500 per missing particle; a fresh fill to 0.36 at
    w/d = 1.8 takes ≈ 14 000). New particles' velocities are the
    caller's (docs/design.md §3: the local fluid velocity). Raises ParameterError('phi', …) above PHI_CAP.
    """
    if not (0.0 <= phi_target <= PHI_CAP + 1e-12) or not math.isfinite(phi_target):
        raise ParameterError("phi", f"target solid fraction must be in [0, {PHI_CAP}] (random "
                                    f"non-overlapping insertion jams near 0.38), got {phi_target}")
    if not (radius > 0 and clearance >= 0):
        raise ParameterError("d", f"radius must be > 0 and clearance ≥ 0 (got {radius}, {clearance})")
    x0, x1 = region.x_lo + radius + clearance, region.x_hi - radius - clearance
    if x1 < x0:
        raise ParameterError("w", f"the channel (x from {region.x_lo:g} to {region.x_hi:g}) is "
                                  f"narrower than a particle of radius {radius:g}")
    if region.h < 2 * radius + clearance:
        raise ParameterError("h", f"periodic height {region.h:g} is below one particle diameter")
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    vp = float(sphere_volume(radius))
    V = region.volume
    if count == "exact":
        vol = float(sphere_volume_in_slab(pos[:, 2], radius, region.z_lo, region.z_hi).sum())
    else:
        vol = region_solid_fraction(pos, radius, region, count) * V
    phi0 = vol / V
    target = phi_target * V
    n_missing = max(0, int(math.ceil((target - vol) / vp)))
    if max_attempts is None:
        max_attempts = 1000 + 500 * n_missing
    reach = 2 * radius + clearance
    near = pos[(pos[:, 2] > region.z_lo - reach) & (pos[:, 2] < region.z_hi + reach)]
    boxes = region.near_obstacles(reach)
    buf = np.empty((len(near) + n_missing + 2, 3))
    buf[:len(near)] = near
    n_used = len(near)
    n_new0 = n_used
    h = region.h
    attempts = 0
    while target - vol >= 0.5 * vp and attempts < max_attempts:
        nb = min(_BATCH, max_attempts - attempts)
        U = rng.random((nb, 3))
        C = np.empty((nb, 3))
        C[:, 0] = x0 + U[:, 0] * (x1 - x0)
        C[:, 1] = U[:, 1] * h
        C[:, 2] = region.z_lo + U[:, 2] * (region.z_hi - region.z_lo)
        free = _boxes_clear(C, boxes, h, radius + clearance)
        if count == "exact":
            VC = sphere_volume_in_slab(C[:, 2], radius, region.z_lo, region.z_hi)
        else:
            VC = np.full(nb, vp)
        for q in range(nb):
            attempts += 1
            c, vc = C[q], float(VC[q])
            if not free[q] or vc <= 0.0 or vol + vc > target + 0.5 * vp:
                continue
            if n_used:
                d = buf[:n_used] - c
                d[:, 1] -= h * np.round(d[:, 1] / h)
                if np.any(np.einsum("ij,ij->i", d, d) < reach * reach):
                    continue
            if n_used == len(buf):
                buf = np.concatenate([buf, np.empty_like(buf)])
            buf[n_used] = c
            n_used += 1
            vol += vc
            if target - vol < 0.5 * vp:
                break
    saturated = target - vol >= 0.5 * vp
    msg = ""
    if saturated:
        msg = (f"injection region nearly full: φ̄ = {vol / V:.4f} of target {phi_target:.4f} after "
               f"{attempts} attempts (random sequential addition is near jamming)")
    return InjectionResult(buf[n_new0:n_used].copy(), phi0, vol / V, float(phi_target),
                           attempts, bool(saturated), msg)
