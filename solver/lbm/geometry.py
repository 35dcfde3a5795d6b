"""Solid geometry: the ridged planar-channel test cell (docs/design.md §3, paper §3.1 figure 6).

Array layout and frame (shared with the DEM and the coupling):

* arrays are indexed (i, j, k) = (x, y, z) = (wall-normal, spanwise, streamwise), z innermost;
* node (i, j, k) has its centre at lattice coordinates (i + 0.5 − o_x, j + 0.5, k + 0.5), where
  o_x = ``origin_x`` = number of solid node layers below the lower recessed wall plane (here 1);
* walls use halfway bounce-back, so the lower recessed (electrostatic) plane is at x = 0 and the
  upper at x = (w + a)/δx = ``w_lu + a_lu``; y is periodic over ``ny`` = h/δx and z over
  ``nz`` = l/δx. SI coordinates are these times δx = d/N.
* ridges of height a on both walls, facing each other, ``n_ridges`` over l with pitch l/n_ridges;
  ridge r is centred at z = (r + ½)·pitch. Profile ``"rectangular"`` (default, full height over
  the ridge length) or ``"triangular"`` (height falls linearly to 0 at the ridge ends, stair-cased
  on whole nodes).

With ``walls="bounce_back"`` (default, the paper's) w, a, ridge length, h and l are rounded to
whole nodes; the realised values are attributes (``w_lu``, ``a_lu``, ``ridge_len_lu``,
``w_d_effective``, ...). With ``walls="subgrid"`` the wall planes and ridge faces sit exactly
where w, a and the ridge length put them (``w_lu``, ``a_lu``, ``ridge_len_lu`` are then floats;
h and l stay whole nodes, the periods of the lattice): the solid is the boxes ``solid_boxes``,
nodes closer than :data:`solver.lbm.subgrid.PARABOLIC_MARGIN` to it are wall solid and the
fluid takes interpolated bounce-back at the wall links (:meth:`TestCell.wall_fractions`,
:mod:`solver.lbm.subgrid`); rectangular ridges only. ``ridge_boxes`` lists the solid
ridge volume as axis-aligned boxes (xlo, xhi, ylo, yhi, zlo, zhi) in lattice units in the frame
above, so the DEM can use exactly the solid the fluid sees.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from solver.errors import ParameterError


@dataclass
class TestCell:
    """Ridged test cell solid mask and its realised dimensions (lattice units unless ``_d``)."""

    resolution: int
    w_lu: int | float        # float with walls="subgrid" (exact), else whole nodes
    a_lu: int | float
    ridge_len_lu: int | float
    n_ridges: int
    profile: str
    origin_x: int
    solid: np.ndarray = field(repr=False)  # uint8 (nx, ny, nz), 1 = wall solid node
    ridge_boxes: np.ndarray = field(repr=False)  # (n, 6) float: xlo, xhi, ylo, yhi, zlo, zhi
    walls: str = "bounce_back"
    #: "subgrid": the interpolation scheme its wall mask was grown for (:data:`solver.lbm.subgrid.SCHEMES`)
    wall_scheme: str = "parabolic"
    #: "subgrid": the whole solid (walls and ridges, with their periodic images) as closed boxes
    solid_boxes: np.ndarray | None = field(default=None, repr=False)

    def wall_fractions(self):
        """The wall links (fluid node, direction, q) of the interpolated bounce-back
        (:func:`solver.lbm.subgrid.wall_link_fractions`); None for halfway bounce-back walls."""
        if self.walls != "subgrid":
            return None
        from solver.lbm import subgrid
        return subgrid.wall_link_fractions(self.solid, self.origin_x, self.solid_boxes)

    @property
    def shape(self):
        return self.solid.shape

    @property
    def nx(self):
        return self.solid.shape[0]

    @property
    def ny(self):
        return self.solid.shape[1]

    @property
    def nz(self):
        return self.solid.shape[2]

    @property
    def w_d_effective(self) -> float:
        """Realised w/d (channel width from recessed plane to opposing ridge, in diameters)."""
        return self.w_lu / self.resolution

    @property
    def a_d_effective(self) -> float:
        return self.a_lu / self.resolution

    @property
    def h_d_effective(self) -> float:
        return self.ny / self.resolution

    @property
    def l_d_effective(self) -> float:
        return self.nz / self.resolution

    @property
    def upper_plane_x(self) -> float:
        """x of the upper recessed wall plane, lattice units (lower plane is x = 0; exact with
        sub-grid walls)."""
        return float(self.w_lu + self.a_lu)

    @property
    def fluid_nodes(self) -> int:
        return int(self.solid.size - int(self.solid.sum()))


def _check_resolution(N):
    if not isinstance(N, (int, np.integer)) or N < 4:
        raise ParameterError("resolution", f"d/δx must be an integer ≥ 4, got {N!r}")


def test_cell(w_d: float = 1.8, a_d: float = 0.1, n_ridges: int = 5, ridge_length_d: float = 1.0,
              profile: str = "rectangular", h_d: float = 15.0, l_d: float = 20.0,
              resolution: int = 10, walls: str = "bounce_back",
              wall_scheme: str = "parabolic") -> TestCell:
    """Build the ridged test cell of docs/design.md §3 at d/δx = ``resolution``.

    ``walls``: "bounce_back" (halfway bounce-back, dimensions on whole nodes) or "subgrid"
    (exact dimensions, interpolated bounce-back; see the module docstring) with the wall mask of
    ``wall_scheme`` (:data:`solver.lbm.subgrid.SCHEMES`; the Fluid must take the same scheme).

    w_d, a_d, ridge_length_d, h_d, l_d are in particle diameters. At the defaults and N = 10 the
    lattice is 21 × 150 × 200 (one solid layer on each side, ridges one node high).
    """
    _check_resolution(resolution)
    N = int(resolution)
    if profile not in ("rectangular", "triangular"):
        raise ParameterError("ridge_profile", f"must be 'rectangular' or 'triangular', got {profile!r}")
    if not (a_d >= 0):
        raise ParameterError("a_d", f"ridge height must be ≥ 0, got {a_d}")
    if walls == "subgrid":
        return _subgrid_cell(w_d, a_d, n_ridges, ridge_length_d, profile, h_d, l_d, N, wall_scheme)
    if walls != "bounce_back":
        raise ParameterError("walls", f"must be 'bounce_back' or 'subgrid', got {walls!r}")
    w_lu = int(round(w_d * N))
    a_lu = int(round(a_d * N))
    if w_lu < 3:
        raise ParameterError("w_d", f"channel width w/δx = {w_lu} is smaller than the stencil (≥ 3)")
    if w_lu - a_lu < 1:
        raise ParameterError("w_d", f"aperture w − a = {w_lu - a_lu} δx leaves no fluid")
    ny = int(round(h_d * N))
    nz = int(round(l_d * N))
    if ny < 3 or nz < 3:
        raise ParameterError("h_d" if ny < 3 else "l_d", "domain smaller than the stencil (≥ 3 nodes)")
    n_ridges = int(n_ridges)
    if n_ridges < 0:
        raise ParameterError("n_ridges", f"must be ≥ 0, got {n_ridges}")
    rl = int(round(ridge_length_d * N)) if n_ridges > 0 else 0
    if n_ridges > 0 and (rl < 1 or rl * n_ridges > nz):
        raise ParameterError("ridge_length_d", f"ridge length {rl} δx does not fit {n_ridges} ridges in l = {nz} δx")
    ox = 1
    nx = w_lu + a_lu + 2 * ox
    solid = np.zeros((nx, ny, nz), dtype=np.uint8)
    solid[:ox] = 1
    solid[nx - ox:] = 1
    boxes = []
    if n_ridges > 0 and a_lu > 0:
        pitch = nz / n_ridges
        for r in range(n_ridges):
            zc = (r + 0.5) * pitch
            z0 = int(round(zc - rl / 2.0))
            for kk in range(z0, z0 + rl):
                if profile == "rectangular":
                    hgt = a_lu
                else:
                    zmid = kk + 0.5
                    hgt = int(round(a_lu * max(0.0, 1.0 - abs(zmid - zc) / (rl / 2.0))))
                if hgt <= 0:
                    continue
                k = kk % nz
                solid[ox:ox + hgt, :, k] = 1
                solid[nx - ox - hgt:nx - ox, :, k] = 1
            # boxes: merge consecutive z columns of equal height
            cols = []
            for kk in range(z0, z0 + rl):
                if profile == "rectangular":
                    hgt = a_lu
                else:
                    hgt = int(round(a_lu * max(0.0, 1.0 - abs(kk + 0.5 - zc) / (rl / 2.0))))
                cols.append((kk, hgt))
            start = 0
            while start < len(cols):
                end = start
                while end + 1 < len(cols) and cols[end + 1][1] == cols[start][1]:
                    end += 1
                hgt = cols[start][1]
                if hgt > 0:
                    zlo, zhi = float(cols[start][0]), float(cols[end][0] + 1)
                    boxes.append((0.0, float(hgt), 0.0, float(ny), zlo, zhi))
                    top = float(w_lu + a_lu)
                    boxes.append((top - hgt, top, 0.0, float(ny), zlo, zhi))
                start = end + 1
    return TestCell(resolution=N, w_lu=w_lu, a_lu=a_lu, ridge_len_lu=rl, n_ridges=n_ridges,
                    profile=profile, origin_x=ox, solid=solid,
                    ridge_boxes=np.array(boxes, dtype=np.float64).reshape(-1, 6))


def _subgrid_cell(w_d, a_d, n_ridges, ridge_length_d, profile, h_d, l_d, N,
                  wall_scheme="parabolic") -> TestCell:
    """The test cell with exact wall planes and ridge faces (``walls="subgrid"``)."""
    from solver.lbm import subgrid
    if profile != "rectangular":
        raise ParameterError("walls", f"subgrid walls take rectangular ridges only, got ridge profile {profile!r}")
    w, a = float(w_d) * N, float(a_d) * N
    if w < 3.0:
        raise ParameterError("w_d", f"channel width w/δx = {w:g} is smaller than the stencil (≥ 3)")
    if w - a < 3.0:
        raise ParameterError("w_d", f"aperture w − a = {w - a:g} δx is smaller than the stencil (≥ 3)")
    ny, nz = int(round(h_d * N)), int(round(l_d * N))
    if ny < 3 or nz < 3:
        raise ParameterError("h_d" if ny < 3 else "l_d", "domain smaller than the stencil (≥ 3 nodes)")
    n_ridges = int(n_ridges)
    if n_ridges < 0:
        raise ParameterError("n_ridges", f"must be ≥ 0, got {n_ridges}")
    rl = float(ridge_length_d) * N if n_ridges > 0 else 0.0
    if n_ridges > 0 and (rl < 1.0 or rl * n_ridges > nz):
        raise ParameterError("ridge_length_d", f"ridge length {rl:g} δx does not fit {n_ridges} ridges in l = {nz} δx")
    top = w + a
    boxes = []
    if n_ridges > 0 and a > 0:
        pitch = nz / n_ridges
        for r in range(n_ridges):
            zc = (r + 0.5) * pitch
            boxes.append((0.0, a, 0.0, float(ny), zc - rl / 2.0, zc + rl / 2.0))
            boxes.append((top - a, top, 0.0, float(ny), zc - rl / 2.0, zc + rl / 2.0))
    ridge_boxes = np.array(boxes, dtype=np.float64).reshape(-1, 6)
    big = 1e9
    planes = np.array([(-big, 0.0, -big, big, -big, big), (top, big, -big, big, -big, big)])
    solid_boxes = np.concatenate([planes, subgrid.periodic_boxes(ridge_boxes, ny, nz)])
    ox = 1
    nx = int(np.floor(top)) + 2          # top node centre ≥ top − ½: within the margin, solid
    if wall_scheme in subgrid.SCHEMES and subgrid.SCHEMES[wall_scheme][1] < 0.5:
        nx = max(nx, int(np.ceil(top + 0.5)) + ox)   # a smaller margin: a top centre inside the solid
    if wall_scheme not in subgrid.SCHEMES:
        raise ParameterError("walls.scheme", f"must be one of {', '.join(subgrid.SCHEMES)}, got {wall_scheme!r}")
    solid = subgrid.solid_mask((nx, ny, nz), ox, solid_boxes, wall_scheme)
    return TestCell(resolution=N, w_lu=w, a_lu=a, ridge_len_lu=rl, n_ridges=n_ridges,
                    profile=profile, origin_x=ox, solid=solid, ridge_boxes=ridge_boxes,
                    walls="subgrid", wall_scheme=wall_scheme, solid_boxes=solid_boxes)


def flat_channel(width_lu: int, ny: int = 3, nz: int = 3) -> np.ndarray:
    """Solid mask (uint8, (width + 2, ny, nz)) of two flat walls a distance ``width_lu`` apart.

    One solid layer each side (o_x = 1); walls (halfway bounce-back) at x = 0 and x = width.
    """
    if width_lu < 3:
        raise ParameterError("width", f"channel width {width_lu} δx is smaller than the stencil (≥ 3)")
    s = np.zeros((width_lu + 2, ny, nz), dtype=np.uint8)
    s[0] = 1
    s[-1] = 1
    return s
