"""One clogging trial in the ridged test cell (docs/design.md §3, §5; paper §3.1–3.2): ``run_trial``.

``Scene`` (frozen) holds a grid point (w/d, φ̄, St or G, Ad_w or A132, Ad_p or A131, μ, d), the
scene block of the campaign and the solver options; its derived SI/lattice values
(:func:`solver.trial.derive.derive`) are computed and validated when it is built, so unphysical input
raises :class:`~solver.errors.ParameterError` before any step.

``run_trial(scene, seed, *, progress=None, checkpoint=None, snapshot=None) -> TrialResult``

Set-up: the test cell (:func:`solver.lbm.geometry.test_cell`); the fluid driven by the body force
G ẑ (lattice units), initialised with the planar Poiseuille profile of mean ⟨v⟩ (2.10) between the
recessed planes (``init_flow="poiseuille"``; ``"rest"`` starts at rest) so the trial does not
spend its first w²/ν developing the flow; an empty DEM; the trial's Generator
``numpy.random.default_rng(seed)`` drives the injection and nothing else.

Each loop iteration (one LBM step):

1. injection, every K steps (K = steps for the suspension to move ``inject_every_d`` = 0.05 d at
   ⟨v⟩): random non-overlapping positions in z ∈ [l/10, l/5] topping the region's φ̄ up to the
   target (:func:`solver.trial.injection.inject`, centre count); new particles start at the
   ε-weighted local fluid velocity. While the region is saturated (random sequential addition
   jammed) K doubles, up to 16×, and returns to its base value at the first unsaturated call;
2. :meth:`CoupledSystem.step`: map → scatter → LBM → gather → n_sub DEM sub-steps → removal at
   the outlet z ≥ l (exit times stamped by the DEM); the particle also gets G V_p ẑ
   (``pressure_force``): the body force stands for a pressure gradient, which acts on the
   particle's volume as well as on the fluid;
3. :class:`~solver.trial.progress.TrialProgress`: exit stamps, D̄ (3.1) from the moving
   particles, clog state (criterion of that module: no exit and no δ advance of the moving front
   over W = ``clog_window_d`` d/⟨v⟩ while the channel is occupied);
4. cheap health checks each step (finite particle state and hydrodynamic force, particle
   lattice Mach ≤ 0.3, no particle upstream of z = −d); full checks every ``health_every``
   steps and at each sample: fluid NaN/Inf and lattice Mach > 0.3 (``Fluid.fields``), overlap
   > 5 % d (pairs, walls, ridges), fluid mass drift > 1e-6 relative (1e-3 for f32); a failed check ends the
   trial as ``failed`` with the diagnosis (never an outcome);
5. a sample (t, D̄, exits, ⟨v⟩, n) each time D̄ passes the next stop_D/200, or at the latest
   after 1/100 of the nominal step count (so a clogged trial is sampled too); ``progress`` is
   called with it; the series is thinned to ≤ 200 samples at the end;
6. ``snapshot`` every its ``every_steps``; a checkpoint when ``every_seconds`` of wall time have
   passed since the last (or every ``every_steps`` steps when the checkpoint object has that
   attribute: deterministic, for tests); removed particles are dropped from the state every
   256 steps (deterministic, so restarts replay it).

Stop: clogged (early); or D̄ has reached stop_D (at time t_stop) and either the clog state is
"flowing" or the clog window running at t_stop has restarted after it (the suspension made
progress after the stop, so it was not clogged then). A window running at t_stop that completes
without restart is a clog that began before the stop (t_clog ≤ t_stop) and counts; so the wait
past the stop is at most W. A step limit of ``max_steps_factor`` × (nominal steps to stop_D + W
+ one transit of the cell) ends the trial as ``failed`` (it did not reach its D̄: no outcome).

Checkpoints hold the whole state (populations, DEM, progress, the Generator, counters) through
:mod:`solver.trial.checkpoint`; a run resumed from one gives a bit-identical result to one never
interrupted (same machine and thread count). The solver does no file I/O.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from solver import dlvo as _dlvo
from solver.trial import derive as _scene
from solver.trial import checkpoint as _ckpt
from solver.trial import health as _health
from solver.trial.injection import InjectionRegion, inject, region_solid_fraction, PHI_CAP
from solver.trial.progress import ClogCriterion, TrialProgress
from solver.trial.arch import arch_census
from solver.coupling.units import LatticeUnits
from solver.dem import DEM, DEMParams, Geometry, Material, make_state
from solver import fidelity as _fidelity
from solver.errors import ParameterError
from solver.lbm import geometry as _geometry
from solver.lbm.fluid import Fluid, check_mach, check_tau
from solver.coupling.system import CoupledSystem

SOLVER_VERSION = "solver.coupled/1"
MAX_SERIES = 200
PARTICLE_MACH_MAX = 0.3
MASS_DRIFT_MAX = {"f64": 1e-6, "f32": 1e-3}   # relative; f32 populations accumulate round-off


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
    stop_D: float = 200.0
    fidelity: str | None = None   # tier name; None: the tier these numerics are, else "custom"
    dlvo: _dlvo.DLVOConstants = _dlvo.DLVOConstants()
    youngs_modulus: float = Material.youngs_modulus
    poisson: float = Material.poisson
    restitution: float = Material.restitution
    # hydrodynamic radius of the lattice spheres: "nominal" (the paper's method) or "calibrated"
    # (mapped with R + radius_offset_lu; ΔR from clogcampaign's committed table, docs/design.md)
    hydrodynamic_radius: str = "nominal"
    radius_offset_lu: float = 0.0
    # solver options
    mapping: str = "linear"
    apply_torque: bool = False
    pressure_force: bool = True
    init_flow: str = "poiseuille"
    clog_window_d: float = 20.0
    clog_front_tol_d: float = 1.0
    v_stop_frac: float = 0.01
    inject_every_d: float = 0.05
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
        if self.collision not in ("bgk", "trt"):
            raise ParameterError("collision", f"must be 'bgk' or 'trt', got {self.collision!r}")
        if self.precision not in ("f64", "f32"):
            raise ParameterError("precision", f"must be 'f64' or 'f32', got {self.precision!r}")
        if self.mapping not in ("linear", "exact"):
            raise ParameterError("mapping", f"must be 'linear' or 'exact', got {self.mapping!r}")
        if self.init_flow not in ("poiseuille", "rest"):
            raise ParameterError("init_flow", f"must be 'poiseuille' or 'rest', got {self.init_flow!r}")
        if int(self.health_every) < 1:
            raise ParameterError("health_every", "must be ≥ 1")
        check_tau(self.tau)
        self._check_hydrodynamic_radius()
        tier = _fidelity.tier_of(self.resolution, self.collision, self.tau, self.precision)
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
            stop_D=float(s.stop_D), fidelity=str(s.fidelity),
            hydrodynamic_radius=str(getattr(s, "hydrodynamic_radius", "nominal")),
            dlvo=_dlvo.DLVOConstants(**s.dlvo.model_dump()),
            youngs_modulus=float(s.dem.youngs_modulus), poisson=float(s.dem.poisson),
            restitution=float(s.dem.restitution))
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
            density_ratio=self.density_ratio, stop_D=self.stop_D,
            dlvo=SimpleNamespace(kappa=c.kappa, permittivity=c.permittivity, psi=c.psi,
                                 sigma=c.sigma, cutoff=c.cutoff, inner_ramp=c.inner_ramp),
            dem=SimpleNamespace(youngs_modulus=self.youngs_modulus, poisson=self.poisson,
                                restitution=self.restitution))

    def material(self) -> Material:
        return Material(youngs_modulus=self.youngs_modulus, poisson=self.poisson,
                        restitution=self.restitution, friction=self.mu,
                        density=self.density_ratio * self.rho_f)

    def cell(self) -> _geometry.TestCell:
        return _geometry.test_cell(w_d=self.w_d, a_d=self.ridge_height_d, n_ridges=self.ridge_count,
                                   ridge_length_d=self.ridge_length_d, profile=self.ridge_profile,
                                   h_d=self.h_d, l_d=self.l_d, resolution=int(self.resolution))

    def units(self) -> LatticeUnits:
        return LatticeUnits(self.derived["dx_si"], self.derived["dt_si"], self.rho_f)

    def as_dict(self) -> dict:
        """Plain fields (JSON-ready), derived values excluded."""
        out = {}
        for f in dataclasses.fields(self):
            if f.name == "derived":
                continue
            v = getattr(self, f.name)
            out[f.name] = dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v
        return out


# ---------------------------------------------------------------------------------------------
# result
# ---------------------------------------------------------------------------------------------
@dataclass
class TrialResult:
    """Outcome of one trial (SI units: s, m s⁻¹). ``status`` "done" or "failed"; ``clogged``
    meaningful only when done; ``failure_reason`` the diagnosis of a failed trial."""

    status: str
    clogged: bool
    failure_reason: str
    t_clog: float
    D_clog: float
    t_end: float
    D_end: float
    phi_achieved: float
    phi_target: float
    n_sub: int
    n_sub_reason: str
    steps: int
    n_injected: int
    n_exits: int
    n_present_end: int
    series: dict
    exit_times: list
    wall_time: float
    derived: dict
    injection: dict
    scene: dict
    seed: int
    provenance: dict
    arch: dict = field(default_factory=dict)   # solver.trial.arch census at clog ({} otherwise)

    @property
    def outcome(self) -> str:
        """"clogged", "not_clogged" or "failed"."""
        if self.status != "done":
            return "failed"
        return "clogged" if self.clogged else "not_clogged"

    def as_record(self) -> dict:
        """The trial record (JSON-ready plain types) for the campaign store."""
        rec = {
            "status": self.status, "clogged": bool(self.clogged) if self.status == "done" else False,
            "outcome": self.outcome, "failure_reason": self.failure_reason,
            "t_clog": float(self.t_clog), "D_clog": float(self.D_clog),
            "t_end": float(self.t_end), "D_end": float(self.D_end),
            "phi_achieved": float(self.phi_achieved), "phi_target": float(self.phi_target),
            "n_sub": int(self.n_sub), "n_sub_reason": self.n_sub_reason, "steps": int(self.steps),
            "n_injected": int(self.n_injected), "n_exits": int(self.n_exits),
            "n_present_end": int(self.n_present_end),
            "series": {k: [float(x) for x in v] for k, v in self.series.items()},
            "exit_times": [float(x) for x in self.exit_times],
            "wall_time": float(self.wall_time),
            "derived": {k: (float(v) if isinstance(v, (float, np.floating)) else
                            int(v) if isinstance(v, (int, np.integer)) else str(v))
                        for k, v in self.derived.items()},
            "injection": self.injection, "scene": self.scene, "seed": int(self.seed),
            "provenance": self.provenance,
            "arch_n": int(self.arch["n"]) if self.arch else -1, "arch": self.arch,
        }
        return rec


# ---------------------------------------------------------------------------------------------
# the trial
# ---------------------------------------------------------------------------------------------
class _Failed(Exception):
    pass


class Trial:
    """A trial's full state; :func:`run_trial` is ``Trial(scene, seed).run(...)``. Exposed so
    tests and verification can reach into the system (e.g. force a blow-up) before running."""

    def __init__(self, scene: Scene, seed: int):
        if not isinstance(scene, Scene):
            raise ParameterError("scene", f"expected solver.Scene, got {type(scene).__name__}")
        self.scene = scene
        self.seed = int(seed)
        der = scene.derived
        self.cell = cell = scene.cell()
        self.units = u = scene.units()
        dx = u.dx_si
        self.R = 0.5 * der["d_si"]
        self.d = der["d_si"]
        self.v_ref = der["v_mean_si"]
        dtype = np.float32 if scene.precision == "f32" else np.float64
        # fluid: body force G ẑ, Poiseuille start between the recessed planes
        u0 = None
        if scene.init_flow == "poiseuille":
            W = cell.upper_plane_x
            xc = np.arange(cell.nx) + 0.5 - cell.origin_x
            prof = poiseuille_profile(xc, W, der["v_mean_lu"])
            u0 = np.zeros((3,) + cell.shape)
            u0[2] = prof[:, None, None]
            u0[:, cell.solid.astype(bool)] = 0.0
        fluid = Fluid(cell.shape, scene.tau, collision=scene.collision,
                      body_force=(0.0, 0.0, der["G_lu"]), solid=cell.solid, dtype=dtype,
                      psm=True, u_target=1.5 * der["v_mean_lu"], u0=u0)
        self.mass0 = None
        rb = cell.ridge_boxes
        boxes = np.stack([rb[:, [0, 2, 4]], rb[:, [1, 3, 5]]], axis=1) * dx if len(rb) else np.zeros((0, 2, 3))
        geom = Geometry(cell.upper_plane_x * dx, cell.ny * dx, cell.nz * dx, boxes)
        params = DEMParams(scene.material(), der["A132"], der["A131"], scene.dlvo)
        state = make_state(np.zeros((0, 3)), self.R, scene.material().density)
        dem = DEM(state, params, geom)
        bf = np.array([0.0, 0.0, der["G_si"]]) if scene.pressure_force else None
        self.system = CoupledSystem(fluid, dem, u, o_x=cell.origin_x, n_sub=der["n_sub"],
                                    method=scene.mapping, apply_torque=scene.apply_torque,
                                    body_force_per_volume_si=bf,
                                    radius_offset_lu=scene.radius_offset_lu)
        self.region = InjectionRegion.channel(cell.w_lu * dx, cell.a_lu * dx, cell.ny * dx,
                                              cell.nz * dx, rb * dx)
        self.obstacles_si = rb * dx
        self.x_hi = cell.upper_plane_x * dx
        self.rng = np.random.default_rng(self.seed)
        self.progress = TrialProgress(self.d, self.v_ref, ClogCriterion(
            window_d=scene.clog_window_d, front_tol_d=scene.clog_front_tol_d,
            v_stop_frac=scene.v_stop_frac))
        steps_per_D = der["steps_per_D"]
        self.nominal_steps = int(math.ceil(der["lbm_steps_estimate"]))
        self.k_base = max(1, int(round(scene.inject_every_d * steps_per_D)))
        self.sample_max_steps = max(1, self.nominal_steps // 100)
        # nominal steps + a clog window + one transit of the cell, times the factor
        self.max_steps = int(math.ceil(scene.max_steps_factor * (
            self.nominal_steps + (scene.clog_window_d + scene.l_d) * steps_per_D)))
        # loop counters (checkpointed)
        self.step_no = 0
        self.next_inject = 0
        self.k_inject = self.k_base
        self.next_D = 0.0
        self.last_sample_step = -1
        self.n_injected = 0
        self.n_saturated = 0
        self.n_inject_calls = 0
        self.phi_after_sum = 0.0
        self.phi_samples = []
        self.stop_reason = ""
        self.t_stop = math.nan                # time D̄ first reached stop_D
        self.wall_before = 0.0

    # -- pieces ---------------------------------------------------------------------------------
    def _live(self):
        s = self.system.state
        live = np.flatnonzero(s.alive)
        return s, live

    def _inject(self):
        s, live = self._live()
        res = inject(s.position[live], self.R, self.region, self.scene.phi, self.rng)
        self.n_inject_calls += 1
        self.phi_after_sum += res.phi_achieved
        if res.saturated:
            self.n_saturated += 1
            self.k_inject = min(16 * self.k_base, 2 * self.k_inject)
        else:
            self.k_inject = self.k_base
        if res.n_inserted:
            v = self.system.local_fluid_velocity_si(res.positions, self.R)
            new = make_state(res.positions, self.R, self.scene.material().density, velocity=v)
            self.system.add_particles(new)
            self.n_injected += res.n_inserted
        self.next_inject = self.step_no + self.k_inject

    def _cheap_check(self, live):
        s = self.system.state
        bad = _health.check_finite(position=s.position[live], velocity=s.velocity[live],
                                   hydrodynamic_force=self.system.hydro_force_si[live])
        if bad:
            raise _Failed(bad)
        if len(live):
            vmax = float(np.sqrt((s.velocity[live] ** 2).sum(1)).max())
            ma = vmax * (self.units.dt_si / self.units.dx_si) * math.sqrt(3.0)
            if not ma <= PARTICLE_MACH_MAX:
                raise _Failed(f"particle lattice Mach number {ma:.3g} exceeds {PARTICLE_MACH_MAX:g} "
                              "(a particle moves too far per LBM step for the coupling)")
            zmin = float(s.position[live, 2].min())
            if zmin < -self.d:
                raise _Failed(f"a particle left the domain upstream (z = {zmin / self.d:.2f} d)")

    def _full_check(self):
        fl = self.system.fluid
        _, u_lu = fl.fields()
        bad = _health.check_finite(fluid_velocity=u_lu)
        if bad:
            raise _Failed(bad)
        bad = _health.mach_problem(u_lu)
        if bad:
            raise _Failed("fluid " + bad)
        m = fl.total_mass()
        if self.mass0 is None:
            self.mass0 = m
        drift = abs(m / self.mass0 - 1.0)
        lim = MASS_DRIFT_MAX[self.scene.precision]
        if not drift <= lim:
            raise _Failed(f"fluid mass drift {drift:.3g} exceeds {lim:g} (mass is conserved by "
                          "the LBM and the PSM operator)")
        s, live = self._live()
        bad = _health.check_overlap(s.position[live], self.R, self.region.h, 0.0, self.x_hi,
                                    self.obstacles_si)
        if bad:
            raise _Failed(bad)

    def _sample(self, callback):
        p = self.progress
        p.sample()
        s, live = self._live()
        self.phi_samples.append(region_solid_fraction(s.position[live], self.R, self.region))
        self.last_sample_step = self.step_no
        if callback is not None:
            callback({"step": self.step_no, "t": p.t, "D": p.D, "exits": p.n_exits,
                      "n_particles": int(len(live)), "n_moving": p.n_moving, "v": p.v_mean,
                      "state": p.state, "phi_region": self.phi_samples[-1]})

    def _snapshot(self, fn):
        s, live = self._live()
        sysm = self.system
        dx = self.units.dx_si
        fn({
            "particles": {"position": s.position[live].copy(), "radius": s.radius[live].copy(),
                          "velocity": s.velocity[live].copy()},
            "fluid": {"u": sysm.fluid_velocity_si(), "solid_fraction": sysm.solid_fraction(),
                      "solid": sysm.fluid.solid.copy()},
            "dx_si": dx, "origin_si": np.array([(0.5 - self.cell.origin_x) * dx, 0.5 * dx, 0.5 * dx]),
            "step": self.step_no, "t": sysm.t_si,
        })

    # -- checkpoint -----------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "format": SOLVER_VERSION, "seed": self.seed, "scene": repr(self.scene),
            "system": self.system.state_dict(), "rng": self.rng,
            "progress": self.progress.state_dict(), "mass0": self.mass0,
            "counters": {k: getattr(self, k) for k in (
                "step_no", "next_inject", "k_inject", "next_D", "last_sample_step", "n_injected",
                "n_saturated", "n_inject_calls", "phi_after_sum", "t_stop")},
            "phi_samples": np.array(self.phi_samples, dtype=np.float64),
            "wall_before": self.wall_before,
        }

    def load_state_dict(self, d: dict) -> None:
        if d.get("format") != SOLVER_VERSION or d.get("seed") != self.seed or d.get("scene") != repr(self.scene):
            raise ParameterError("checkpoint", "checkpoint belongs to another scene, seed or solver version")
        self.system.load_state_dict(d["system"])
        self.rng = d["rng"]
        self.progress = TrialProgress.from_state_dict(d["progress"])
        self.mass0 = d["mass0"]
        for k, v in d["counters"].items():
            setattr(self, k, v)
        self.phi_samples = [float(x) for x in d["phi_samples"]]
        self.wall_before = float(d["wall_before"])

    # -- the loop -------------------------------------------------------------------------------
    def run(self, *, progress=None, checkpoint=None, snapshot=None) -> TrialResult:
        t_start = time.perf_counter()
        if checkpoint is not None:
            blob = checkpoint.load()
            if blob:
                self.load_state_dict(_ckpt.loads(blob))
        ck_seconds = getattr(checkpoint, "every_seconds", None) if checkpoint is not None else None
        ck_steps = getattr(checkpoint, "every_steps", None) if checkpoint is not None else None
        last_ck = time.perf_counter()
        snap_every, snap_fn = (snapshot if snapshot is not None else (0, None))
        p = self.progress
        sysm = self.system
        dt = self.units.dt_si
        dD = self.scene.stop_D / MAX_SERIES
        status, reason = "done", ""
        try:
            if self.step_no == 0 and self.mass0 is None:
                self._full_check()
            while True:
                if self.step_no >= self.next_inject:
                    self._inject()
                removed = sysm.step(1)
                self.step_no += 1
                s = sysm.state
                if len(removed):
                    p.record_exits(s.exit_time[removed])
                live = np.flatnonzero(s.alive)
                self._cheap_check(live)
                p.step(sysm.t_si, dt, s.position[live, 2], s.velocity[live])
                if self.step_no % 256 == 0:
                    sysm.compact()
                sample = p.D >= self.next_D or self.step_no - self.last_sample_step >= self.sample_max_steps
                if self.step_no % int(self.scene.health_every) == 0 or sample:
                    self._full_check()
                if p.D >= self.scene.stop_D and math.isnan(self.t_stop):
                    self.t_stop = p.t
                done = p.clogged or (not math.isnan(self.t_stop) and (
                    p.state != "stalled" or p.window_start > self.t_stop))
                if sample or done:
                    while self.next_D <= p.D:
                        self.next_D += dD
                    self._sample(progress)
                if snap_fn is not None and snap_every and self.step_no % int(snap_every) == 0:
                    self._snapshot(snap_fn)
                if done:
                    self.stop_reason = "clogged" if p.clogged else "stop_D"
                    break
                if self.step_no >= self.max_steps:
                    raise _Failed(f"step limit {self.max_steps} reached at D̄ = {p.D:.3g} of "
                                  f"{self.scene.stop_D:g} (suspension too slow to finish)")
                if checkpoint is not None:
                    now = time.perf_counter()
                    due = (ck_steps and self.step_no % int(ck_steps) == 0) or (
                        not ck_steps and ck_seconds is not None and now - last_ck >= ck_seconds)
                    if due:
                        self.wall_before += now - t_start
                        t_start = now
                        checkpoint.save(_ckpt.dumps(self.state_dict()))
                        last_ck = time.perf_counter()
        except _Failed as e:
            status, reason = "failed", str(e)
        except (ParameterError, FloatingPointError, ZeroDivisionError, ValueError) as e:
            # raised inside the numerics after the set-up was validated: the numbers broke
            status, reason = "failed", f"{type(e).__name__} during step {self.step_no}: {e}"
        wall = self.wall_before + (time.perf_counter() - t_start)
        return self._result(status, reason, wall)

    def _result(self, status, reason, wall) -> TrialResult:
        p = self.progress
        if status == "done" and (not p._series or p._series[-1][0] != p.t):
            p.sample()
        rec = p.record_fields()
        ser = _thin(rec["series"], MAX_SERIES)
        ser["n_present"] = _thin_list(p.series()["n_present"].astype(float).tolist(), MAX_SERIES)
        s, live = self._live()
        der = self.scene.derived
        clogged = bool(rec["clogged"]) and status == "done"
        phi_mean = float(np.mean(self.phi_samples)) if self.phi_samples else math.nan
        arch = {}
        if clogged:
            arch = arch_census(s.position[live], s.velocity[live], self.R, x_lo=0.0,
                               x_hi=self.x_hi, h=self.region.h, boxes=self.obstacles_si,
                               v_ref=self.v_ref, v_frac=self.scene.v_stop_frac)
        return TrialResult(
            status=status, clogged=clogged, failure_reason=reason,
            t_clog=rec["t_clog"] if clogged else math.nan,
            D_clog=rec["D_clog"] if clogged else math.nan,
            t_end=p.t, D_end=p.D, phi_achieved=phi_mean, phi_target=self.scene.phi,
            n_sub=int(der["n_sub"]), n_sub_reason=str(der["n_sub_reason"]), steps=self.step_no,
            n_injected=self.n_injected, n_exits=p.n_exits, n_present_end=int(len(live)),
            series=ser, exit_times=p.exit_times.tolist(), wall_time=wall,
            derived=dict(der),
            injection={"every_steps": self.k_base, "calls": self.n_inject_calls,
                       "saturated_calls": self.n_saturated,
                       "phi_after_injection_mean": float(self.phi_after_sum / self.n_inject_calls
                                                    if self.n_inject_calls else math.nan),
                       "phi_region_mean": phi_mean, "count": "centre"},
            scene=self.scene.as_dict(), seed=self.seed,
            provenance={"solver": SOLVER_VERSION, "stop_reason": self.stop_reason,
                        "clog_criterion": {"window_d": self.scene.clog_window_d,
                                           "front_tol_d": self.scene.clog_front_tol_d,
                                           "v_stop_frac": self.scene.v_stop_frac},
                        "pressure_force": self.scene.pressure_force,
                        "apply_torque": self.scene.apply_torque, "mapping": self.scene.mapping,
                        "hydrodynamic_radius": self.scene.hydrodynamic_radius,
                        "radius_offset_lu": float(self.scene.radius_offset_lu)},
            arch=arch,
        )


def _thin_list(v: list, n: int) -> list:
    if len(v) <= n:
        return list(v)
    idx = np.unique(np.round(np.linspace(0, len(v) - 1, n)).astype(int))
    return [v[i] for i in idx]


def _thin(series: dict, n: int) -> dict:
    return {k: _thin_list(v, n) for k, v in series.items()}


def run_trial(scene: Scene, seed: int, *, progress=None, checkpoint=None, snapshot=None) -> TrialResult:
    """Run one trial of ``scene`` with the injection seeded by ``seed`` (module docstring).

    ``progress``: callable(dict) at each sample; ``checkpoint``: object with ``load() -> bytes |
    None``, ``save(bytes)`` and ``every_seconds`` (optional ``every_steps``); ``snapshot``:
    ``(every_steps, callable(dict))``. Raises ParameterError for unphysical input before any step;
    numerical failures come back as ``status="failed"`` with the diagnosis.
    """
    return Trial(scene, seed).run(progress=progress, checkpoint=checkpoint, snapshot=snapshot)
