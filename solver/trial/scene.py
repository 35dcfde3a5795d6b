"""The trial's scene: one grid point, the scene block and the solver options, with the derived
quantities (:class:`Scene`, defaults the paper's reference scene), and the planar Poiseuille
profile the flow starts from. Split from :mod:`solver.trial.run`, which re-exports both."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from solver import dlvo as _dlvo
from solver.trial import derive as _scene
from solver.trial.injection import PHI_CAP
from solver.coupling.units import LatticeUnits
from solver.dem import Material
from solver import backend as _backend
from solver import fidelity as _fidelity
from solver.errors import ParameterError
from solver.lbm import geometry as _geometry
from solver.lbm.fluid import check_mach, check_tau

#: the scene's PSM variants, the paper's first (Fluid also has the superposition operator, which
#: the scene does not offer: docs/design.md)
PSM_WEIGHTINGS = ("B2", "B1")
SOLID_OPERATORS = ("nebb", "sc3")


# ---------------------------------------------------------------------------------------------
# physics helpers (one equation each)
# ---------------------------------------------------------------------------------------------
def poiseuille_profile(x, width: float, v_mean: float):
    """Planar Poiseuille u_z(x) = 6⟨v⟩ x (W − x)/W² for 0 ≤ x ≤ W (mean ⟨v⟩ over the width; any
    consistent units), 0 outside."""
    x = np.asarray(x, dtype=np.float64)
    u = 6.0 * v_mean * x * (width - x) / width ** 2
    return np.where((x >= 0) & (x <= width), u, 0.0)


# ---------------------------------------------------------------------------------------------
# Scene
# ---------------------------------------------------------------------------------------------
#: Scene fields added after trials had been checkpointed, each with the value that leaves a trial
#: as it was: at that value a field stays out of :meth:`Scene.identity`, so a checkpoint written
#: before the field existed still resumes (the campaign side's counterpart for trial identities is
#: ``clogcampaign.expand.LATE_SCENE_KEYS``).
LATE_FIELDS: dict = {"walls": "bounce_back", "psm_weighting": "B2", "solid_operator": "nebb",
                     "backend": "cpu", "inject_velocity": "fluid", "n_sub_min": 1}


#: the interpolation of sub-grid walls in a coupled trial: linear Bouzidi, whose wall mask is the
#: node centres inside the solid, with halfway bounce-back on the links a particle covers
#: (``Fluid(wall_covered_halfway=True)``). The parabolic weights, exact for plane Poiseuille,
#: need a 0.79 δx mask that particles touching the exact DEM walls overlap; trials with them
#: blew up (docs/design.md §4.8)
SUBGRID_TRIAL_SCHEME = "linear"


@dataclass(frozen=True)
class Scene:
    """One grid point + scene block + solver options. Defaults: the paper's reference scene
    (w/d 1.8, St 0.1, no electrostatics, μ 1, d 5 µm, d/δx 10, h/d 15, l/d 20, D̄ 200)."""

    # grid point
    phi: float = 0.1
    w_d: float = 1.8
    St: float | None = 0.1
    G: float | None = None            # Pa m⁻¹; replaces St when given
    Ad_w: float = 0.0
    Ad_p: float = 0.0
    A132: float | None = None         # J; replaces Ad_w when given
    A131: float | None = None         # J; replaces Ad_p when given
    mu: float = Material.friction
    d: float = 5e-6
    # scene block (clogcampaign.spec.SceneSpec)
    resolution: int = 10
    h_d: float = 15.0
    l_d: float = 20.0
    ridge_height_d: float = 0.1
    ridge_count: int = 5
    ridge_length_d: float = 1.0
    ridge_profile: str = "rectangular"
    density_ratio: float = 3.5
    rho_f: float = 1000.0
    nu: float = 1.0e-6
    tau: float = 1.0
    collision: str = "bgk"
    precision: str = "f64"
    backend: str = "cpu"          # where the LBM and the coupling run: cpu or cuda (solver.backend)
    stop_D: float = 200.0
    fidelity: str | None = None   # tier name; None: the tier these numerics are, else "custom"
    dlvo: _dlvo.DLVOConstants = _dlvo.DLVOConstants()
    youngs_modulus: float = Material.youngs_modulus
    poisson: float = Material.poisson
    restitution: float = Material.restitution
    # a floor on n_sub, the DEM sub-steps per LBM step (solver.dem.substep; 1: the bounds alone):
    # an ablation; 8 is the paper's §2.3 rule read for a mechanical scene (docs/design.md §4.6)
    n_sub_min: int = 1
    # hydrodynamic radius of the lattice spheres: "nominal" (the paper's method) or "calibrated"
    # (mapped with R + radius_offset_lu; ΔR from clogcampaign's committed table, docs/design.md)
    hydrodynamic_radius: str = "nominal"
    radius_offset_lu: float = 0.0
    # walls: "bounce_back" (halfway, the paper's; w, a on whole nodes) or "subgrid" (exact w and a,
    # interpolated bounce-back; BGK τ = 1 only, refused under the paper tier)
    walls: str = "bounce_back"
    # PSM variant (beyond the paper; only with fidelity custom): weighting "B2" (the paper's) or
    # "B1" (B = ε), solid operator "nebb" (the paper's) or "sc3" (Owen et al. 2011);
    # definitions in solver.lbm.psm and solver.lbm.psm_node
    psm_weighting: str = "B2"
    solid_operator: str = "nebb"
    # solver options
    mapping: str = "linear"
    apply_torque: bool = False
    pressure_force: bool = True
    init_flow: str = "poiseuille"
    clog_window_d: float = 20.0
    clog_front_tol_d: float = 1.0
    v_stop_frac: float = 0.01
    inject_every_d: float = 0.05
    # a new particle starts at the ε-weighted local fluid velocity ("fluid") or at rest ("rest", an
    # ablation of the injection rule: the paper says only that particles are "added constantly")
    inject_velocity: str = "fluid"
    health_every: int = 100
    max_steps_factor: float = 20.0
    derived: dict = field(init=False, compare=False, repr=False, default=None)

    def __post_init__(self):
        if not (isinstance(self.resolution, (int, np.integer)) and self.resolution >= 4):
            raise ParameterError("resolution", f"d/δx must be an integer ≥ 4, got {self.resolution!r}")
        if not (0.0 < self.phi <= PHI_CAP + 1e-12):
            raise ParameterError("phi", f"must be in (0, {PHI_CAP}], got {self.phi!r}")
        if not (self.w_d > 0 and math.isfinite(self.w_d)):
            raise ParameterError("w_d", f"must be > 0, got {self.w_d!r}")
        if self.w_d + self.ridge_height_d < 1.0:
            raise ParameterError("w_d", f"the recessed channel w + a = {self.w_d + self.ridge_height_d:g} d "
                                        "is narrower than a particle")
        if not (self.stop_D > 0):
            raise ParameterError("stop_D", f"must be > 0, got {self.stop_D!r}")
        for k in ("clog_window_d", "clog_front_tol_d", "v_stop_frac", "inject_every_d", "max_steps_factor"):
            if not (getattr(self, k) > 0):
                raise ParameterError(k, f"must be > 0, got {getattr(self, k)!r}")
        if not (isinstance(self.n_sub_min, (int, np.integer)) and 1 <= self.n_sub_min <= 100):
            raise ParameterError("n_sub_min", f"must be an integer in 1..100, got {self.n_sub_min!r}")
        if self.collision not in ("bgk", "trt"):
            raise ParameterError("collision", f"must be 'bgk' or 'trt', got {self.collision!r}")
        if self.precision not in ("f64", "f32"):
            raise ParameterError("precision", f"must be 'f64' or 'f32', got {self.precision!r}")
        _backend.check_name(self.backend)
        if self.mapping not in ("linear", "exact", "tclb", "tclb_split"):
            raise ParameterError("mapping", f"must be 'linear', 'exact', 'tclb' or 'tclb_split', "
                                            f"got {self.mapping!r}")
        if self.inject_velocity not in ("fluid", "rest"):
            raise ParameterError("inject_velocity", f"must be 'fluid' or 'rest', got {self.inject_velocity!r}")
        if self.init_flow not in ("poiseuille", "rest"):
            raise ParameterError("init_flow", f"must be 'poiseuille' or 'rest', got {self.init_flow!r}")
        if int(self.health_every) < 1:
            raise ParameterError("health_every", "must be ≥ 1")
        check_tau(self.tau)
        self._check_hydrodynamic_radius()
        self._check_walls()
        tier = _fidelity.tier_of(self.resolution, self.collision, self.tau, self.precision)
        if self._check_psm_variant():
            tier = None                       # a PSM variant is no tier's numerics
        self._check_backend_numerics()
        if self.hydrodynamic_radius == "calibrated":
            if self.fidelity in _fidelity.TIERS:
                raise ParameterError("hydrodynamic_radius", f"calibrated is refused under the "
                                     f"{self.fidelity} tier (a named tier keeps the nominal PSM "
                                     "radius, the paper's method); use fidelity 'custom'")
            tier = None                       # calibrated numerics are no tier's
        if self.fidelity is None:
            object.__setattr__(self, "fidelity", tier or "custom")
        elif self.fidelity in _fidelity.TIERS and tier != self.fidelity:
            raise ParameterError("fidelity", f"{self.fidelity} sets "
                                 f"{_fidelity.tier_numerics(self.fidelity)}, but the scene has "
                                 f"resolution {self.resolution}, collision {self.collision}, tau "
                                 f"{self.tau:g}, precision {self.precision}; use 'custom'")
        elif self.fidelity not in _fidelity.TIERS and self.fidelity != "custom":
            raise ParameterError("fidelity", f"must be one of {', '.join(_fidelity.TIERS)}, custom; "
                                             f"got {self.fidelity!r}")
        self.material()                       # DEM ParameterErrors
        der = _scene.derive(self.point(), self._spec_view())
        # Poiseuille peak 1.5⟨v⟩ must be a low-Mach lattice velocity (raises ParameterError)
        try:
            check_mach(1.5 * der["v_mean_lu"], "St")
        except ParameterError as e:
            raise ParameterError("G" if self.G is not None else "St", e.message) from None
        cell = self.cell()                    # geometry ParameterErrors
        der = dict(der)
        der.update({"w_d_effective": cell.w_d_effective, "a_d_effective": cell.a_d_effective,
                    "h_d_effective": cell.h_d_effective, "l_d_effective": cell.l_d_effective,
                    "nx": cell.nx, "ny": cell.ny, "nz": cell.nz, "fluid_nodes": cell.fluid_nodes})
        object.__setattr__(self, "derived", der)

    def _check_walls(self):
        if self.walls not in ("bounce_back", "subgrid"):
            raise ParameterError("walls", f"must be 'bounce_back' or 'subgrid', got {self.walls!r}")
        if self.walls == "subgrid":
            paper = _fidelity.tier_of(self.resolution, self.collision, self.tau, self.precision) == "paper"
            if self.fidelity == "paper" or (self.fidelity is None and paper):
                raise ParameterError("walls", "subgrid is refused under the paper tier (it keeps the "
                                              "paper's bounce-back walls); allowed: bounce_back")
            if self.collision != "bgk" or self.tau != 1.0:
                raise ParameterError("walls", "subgrid needs collision bgk with tau 1, got "
                                              f"{self.collision} tau {self.tau:g}; allowed: bounce_back")
    def _check_backend_numerics(self):
        """The cuda backend runs the paper's PSM (B2 + nebb) and halfway bounce-back walls only
        (solver.lbm.cuda_kernels); a variant there is refused, naming its field."""
        if self.backend == "cpu":
            return
        for name, paper in (("psm_weighting", "B2"), ("solid_operator", "nebb"), ("walls", "bounce_back")):
            if getattr(self, name) != paper:
                raise ParameterError(name, f"{getattr(self, name)} does not run on backend "
                                           f"{self.backend}; allowed there: {paper}")

    def _check_psm_variant(self) -> bool:
        """Check psm_weighting and solid_operator; True when either is not the paper's."""
        for name, allowed in (("psm_weighting", PSM_WEIGHTINGS), ("solid_operator", SOLID_OPERATORS)):
            v = getattr(self, name)
            if v not in allowed:
                raise ParameterError(name, f"must be one of {', '.join(allowed)}, got {v!r}")
        variant = (self.psm_weighting, self.solid_operator) != (PSM_WEIGHTINGS[0], SOLID_OPERATORS[0])
        if variant and self.fidelity in _fidelity.TIERS:
            name = "psm_weighting" if self.psm_weighting != PSM_WEIGHTINGS[0] else "solid_operator"
            raise ParameterError(name, f"{getattr(self, name)} is refused under the {self.fidelity} "
                                       f"tier (a named tier keeps the paper's PSM, B2 + nebb); use "
                                       "fidelity 'custom'")
        return variant

    def _check_hydrodynamic_radius(self):
        if self.hydrodynamic_radius not in ("nominal", "calibrated"):
            raise ParameterError("hydrodynamic_radius", "must be 'nominal' or 'calibrated', got "
                                                        f"{self.hydrodynamic_radius!r}")
        off = self.radius_offset_lu
        if not (isinstance(off, (int, float)) and math.isfinite(off) and abs(off) < 1.0):
            raise ParameterError("radius_offset_lu", f"must be a finite offset within ±1 δx, got {off!r}")
        if self.hydrodynamic_radius == "nominal" and off != 0.0:
            raise ParameterError("radius_offset_lu", "must be 0 with hydrodynamic_radius 'nominal'")
        if self.hydrodynamic_radius == "calibrated" and off == 0.0:
            raise ParameterError("radius_offset_lu", "calibrated needs the configuration's ΔR "
                                                     "(from the hydrodynamic-radius table)")

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def from_campaign(cls, params: dict, scene_spec, **options) -> "Scene":
        """The Scene of a campaign grid point ``params`` (w_d, St or G, Ad_w or A132, Ad_p or
        A131, mu, phi, optional d) and the campaign's scene block ``scene_spec``."""
        p = dict(params)
        s = scene_spec
        kw = dict(
            phi=float(p["phi"]), w_d=float(p["w_d"]), mu=float(p.get("mu", cls.mu)),
            d=float(p.get("d", s.d)),
            St=float(p["St"]) if "St" in p else None, G=float(p["G"]) if "G" in p else None,
            Ad_w=float(p.get("Ad_w", cls.Ad_w)), Ad_p=float(p.get("Ad_p", cls.Ad_p)),
            A132=float(p["A132"]) if "A132" in p else None,
            A131=float(p["A131"]) if "A131" in p else None,
            resolution=int(s.resolution), h_d=float(s.h_d), l_d=float(s.l_d),
            ridge_height_d=float(s.ridge.height_d), ridge_count=int(s.ridge.count),
            ridge_length_d=float(s.ridge.length_d), ridge_profile=str(s.ridge.profile),
            density_ratio=float(s.density_ratio), rho_f=float(s.rho_f), nu=float(s.nu),
            tau=float(s.tau), collision=str(s.collision), precision=str(s.precision),
            backend=str(getattr(s, "backend", cls.backend)), stop_D=float(s.stop_D), fidelity=str(s.fidelity),
            hydrodynamic_radius=str(getattr(s, "hydrodynamic_radius", "nominal")),
            walls=str(getattr(s, "walls", "bounce_back")),
            psm_weighting=str(getattr(s, "psm_weighting", cls.psm_weighting)),
            solid_operator=str(getattr(s, "solid_operator", cls.solid_operator)),
            pressure_force=bool(getattr(s, "pressure_force", cls.pressure_force)),
            mapping=str(getattr(s, "mapping", cls.mapping)),
            inject_velocity=str(getattr(s, "inject_velocity", cls.inject_velocity)),
            clog_window_d=float(getattr(s, "clog_window_d", cls.clog_window_d)),
            dlvo=_dlvo.DLVOConstants(**s.dlvo.model_dump()),
            youngs_modulus=float(s.dem.youngs_modulus), poisson=float(s.dem.poisson),
            restitution=float(s.dem.restitution),
            n_sub_min=int(getattr(s, "n_sub_min", cls.n_sub_min)))
        if kw["St"] is None and kw["G"] is None:
            kw["St"] = cls.St
        kw.update(options)
        return cls(**kw)

    def point(self) -> dict:
        """The grid point in :func:`solver.trial.derive.derive`'s form."""
        p = {"w_d": self.w_d, "phi": self.phi, "mu": self.mu, "d": self.d}
        if self.G is not None:
            p["G"] = self.G
        else:
            p["St"] = self.St
        p["A132" if self.A132 is not None else "Ad_w"] = self.A132 if self.A132 is not None else self.Ad_w
        p["A131" if self.A131 is not None else "Ad_p"] = self.A131 if self.A131 is not None else self.Ad_p
        return p

    def _spec_view(self):
        c = self.dlvo
        return SimpleNamespace(
            resolution=self.resolution, d=self.d, rho_f=self.rho_f, nu=self.nu, tau=self.tau,
            density_ratio=self.density_ratio, stop_D=self.stop_D, n_sub_min=self.n_sub_min,
            dlvo=SimpleNamespace(kappa=c.kappa, permittivity=c.permittivity, psi=c.psi,
                                 sigma=c.sigma, cutoff=c.cutoff, inner_ramp=c.inner_ramp),
            dem=SimpleNamespace(youngs_modulus=self.youngs_modulus, poisson=self.poisson,
                                restitution=self.restitution))

    def material(self) -> Material:
        return Material(youngs_modulus=self.youngs_modulus, poisson=self.poisson,
                        restitution=self.restitution, friction=self.mu,
                        density=self.density_ratio * self.rho_f)

    def cell(self) -> _geometry.TestCell:
        """The test cell; sub-grid walls with :data:`SUBGRID_TRIAL_SCHEME`'s wall mask."""
        return _geometry.test_cell(w_d=self.w_d, a_d=self.ridge_height_d, n_ridges=self.ridge_count,
                                   ridge_length_d=self.ridge_length_d, profile=self.ridge_profile,
                                   h_d=self.h_d, l_d=self.l_d, resolution=int(self.resolution),
                                   walls=self.walls, wall_scheme=SUBGRID_TRIAL_SCHEME)

    def units(self) -> LatticeUnits:
        return LatticeUnits(self.derived["dx_si"], self.derived["dt_si"], self.rho_f)

    def identity(self) -> str:
        """The scene as a checkpoint names it: the dataclass repr, less the :data:`LATE_FIELDS`
        at their neutral values (so it equals the repr a checkpoint from before them stored)."""
        parts = [f"{f.name}={getattr(self, f.name)!r}" for f in dataclasses.fields(self)
                 if f.repr and not (f.name in LATE_FIELDS and getattr(self, f.name) == LATE_FIELDS[f.name])]
        return f"{type(self).__qualname__}({', '.join(parts)})"

    def as_dict(self) -> dict:
        """Plain fields (JSON-ready), derived values excluded."""
        out = {}
        for f in dataclasses.fields(self):
            if f.name == "derived":
                continue
            v = getattr(self, f.name)
            out[f.name] = dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v
        return out
