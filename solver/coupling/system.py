"""The coupled LBM–DEM system: one :class:`~solver.lbm.fluid.Fluid` (PSM), one
:class:`~solver.dem.DEM`, one :class:`~solver.coupling.mapping.Coupler` (docs/design.md §4.5).

Units and frame
---------------
The fluid works in lattice units (δx = δt = 1, ρ_f = 1), the DEM in SI (m, s, kg, N); the
:class:`~solver.coupling.units.LatticeUnits` of the system converts. Frame: x wall-normal, y
spanwise (periodic), z streamwise; node (i, j, k) has its centre at lattice coordinates
(i + ½ − o_x, j + ½, k + ½); the DEM's SI coordinates are these times δx (lower recessed wall
plane at x = 0 in both). The fluid is periodic in all three axes (walls are solid nodes); the
mapping wraps y and z and clips x.

API
---
``CoupledSystem(fluid, dem, units, *, o_x=0, n_sub=1, method="linear", exact_n_sub=8,
apply_torque=False, body_force_per_volume_si=None, extra_force=None, timing=False,
radius_offset_lu=0.0)``
    ``fluid``: a Fluid created with ``psm=True`` (its ``solid`` mask holds the walls; mapped
    nodes on it get ε = 0); ``dem``: a DEM whose Geometry matches the lattice (x_hi = upper
    recessed plane × δx, h = ny δx, l = nz δx); ``n_sub``: DEM sub-steps per LBM step;
    ``method``: "linear" (production ε) or "exact" (``exact_n_sub``³ sub-samples per node), or
    "tclb" (the linear ε with the paper's code's reach and sharing rule: an ablation,
    :mod:`solver.coupling.mapping`);
    ``apply_torque``: give the DEM the hydrodynamic torque as well (computed always, the paper
    does not apply it, §2.2); ``body_force_per_volume_si``: a force per particle volume (N m⁻³,
    3-vector) added to every particle — in the test cell the driving pressure gradient G ẑ,
    which the body-force-driven fluid does not exert on the solid; ``extra_force``: None or a
    callable ``(system) -> (n, 3)`` SI force on every particle of ``dem.state`` (e.g. gravity on
    one sphere in a verification case), held over the sub-steps like the hydrodynamic force.
    ``radius_offset_lu``: ΔR (δx) added to each particle's radius where it is mapped into the
    lattice (the calibrated hydrodynamic radius, docs/design.md); the DEM (contacts, DLVO) and
    everything else keep the physical radius. 0 = nominal (the paper's method).

``CoupledSystem.periodic_box(shape, units, state, *, tau=1.0, collision="bgk", params=None,
n_sub=1, ...)``
    A fully periodic fluid box without walls (two-sphere / DLVO-in-fluid verification). The
    DEM still has its recessed planes at x = 0 and x = nx δx and its outlet at z = nz δx (it has
    no other kind of geometry): keep particles away from those faces (more than the DLVO
    cutoff and a radius).

``step(n=1) -> removed`` (indices into ``dem.state`` removed past the outlet during these steps).
Per LBM step:

1. drop the previous step's PSM line flags (its B, u_s and Σε workspace were zeroed in its
   step 4);
2. map the particles present (``alive``) to nodes: ε per node (linear or exact), skipping wall
   nodes (the wall mask is read only on lines that hold wall nodes); scatter B(ε, τ) and the ε-weighted solid velocity u_s = v + ω × r (lattice units; the
   Σε workspace only for particles whose node sets can overlap, ``NodeMap.near``);
   set the LBM's per-(x, y)-line PSM flag on just the lines the map touches (never a rescan of
   the domain);
3. one LBM step (fused stream–collide; PSM collision where B > 0);
4. gather the per-node momentum exchange into each particle's hydrodynamic force and torque
   (split by ε share at shared nodes) and, in the same pass, zero B, u_s and the workspace at
   the mapped nodes (right after the LBM step they are all out of cache: one pass fetches them
   once); convert to SI; add ``body_force_per_volume_si`` × V_p and
   ``extra_force``;
5. ``n_sub`` velocity-Verlet DEM sub-steps of δt/n_sub with that force (and torque if
   ``apply_torque``) held; particles reaching z ≥ l are removed with their exit time.

Mapping, scatter, gather, clear and the flag update visit only the particles present and their
nodes, in serial compiled loops (a parallel region entered between the LBM's parallel kernels
costs more than the loops themselves; docs/perf-notes.md); the DEM visits the state's
particles (call :meth:`compact` to drop removed ones). The state ``hydro_force_si`` / ``hydro_torque_si`` ((n, 3), rows of ``dem.state``; 0 for removed
particles) hold the last step's gathered values; ``n_steps`` counts LBM steps, ``t_si`` = the
DEM time. With ``timing=True``, ``timers`` accumulates wall seconds per phase: "map" (build +
scatter + flags), "lbm", "gather" (gather + clear), "dem".

Other methods: :meth:`add_particles` (append a ParticleState), :meth:`compact` (drop removed
particles, remapping contact-history partners), :meth:`fluid_velocity_si`,
:meth:`local_fluid_velocity_si` (ε-weighted mean fluid velocity over the nodes spheres would
cover, SI: the velocity an injected particle starts with), :meth:`solid_fraction` (dense ε of the
last map), :meth:`state_dict` / :meth:`load_state_dict` (bit-exact checkpoint content for
:mod:`solver.trial.checkpoint`; the node map is not stored: B and u_s are rebuilt from the
particles at the next step, which is what an uninterrupted run does too).
"""
from __future__ import annotations

import math
import time

import numpy as np

from solver.coupling.mapping import Coupler, NodeGrid, build_node_map, wall_lines_of, METHODS
from solver.dem.sphere import sphere_volume
from solver.coupling.units import LatticeUnits
from solver.dem import DEM, DEMParams, Geometry, append_particles
from solver.dem.state import EMPTY, ParticleState
from solver.errors import ParameterError
from solver.lbm.fluid import Fluid
from solver.lbm.psm import b_from_eps, weighting_code

_PHASES = ("map", "lbm", "gather", "dem")


class CoupledSystem:
    """Fluid + DEM + Coupler advanced together one LBM step at a time (module docstring)."""

    def __init__(self, fluid: Fluid, dem: DEM, units: LatticeUnits, *, o_x: int = 0,
                 n_sub: int = 1, method: str = "linear", exact_n_sub: int = 8,
                 apply_torque: bool = False, body_force_per_volume_si=None, extra_force=None,
                 timing: bool = False, radius_offset_lu: float = 0.0):
        if not fluid.psm:
            raise ParameterError("fluid", "the coupled system needs a Fluid created with psm=True")
        if method not in METHODS:
            raise ParameterError("mapping", f"must be one of {sorted(METHODS)}, got {method!r}")
        if int(n_sub) < 1:
            raise ParameterError("n_sub", f"must be >= 1, got {n_sub!r}")
        if not (math.isfinite(radius_offset_lu) and abs(radius_offset_lu) < 1.0):
            raise ParameterError("radius_offset_lu", f"must be finite and within ±1 δx, got "
                                                     f"{radius_offset_lu!r}")
        nx, ny, nz = fluid.shape
        g = dem.geometry
        for name, have, want in (("h", g.h, ny * units.dx_si), ("l", g.l, nz * units.dx_si)):
            if not math.isclose(have, want, rel_tol=1e-12):
                raise ParameterError(name, f"DEM geometry {name} = {have:g} m but the lattice gives {want:g} m")
        self.fluid = fluid
        self.dem = dem
        self.units = units
        self.grid = NodeGrid(nx, ny, nz, int(o_x), True)
        self.coupler = Coupler(self.grid, fluid.tau, fluid.weighting)
        self.n_sub = int(n_sub)
        self.method = method
        self.exact_n_sub = int(exact_n_sub)
        self.apply_torque = bool(apply_torque)
        bf = None if body_force_per_volume_si is None else np.asarray(body_force_per_volume_si, float).reshape(3)
        self.body_force_per_volume_si = bf
        self.extra_force = extra_force
        self.radius_offset_lu = float(radius_offset_lu)
        self.timing = bool(timing)
        self.timers = {k: 0.0 for k in _PHASES}
        self.n_steps = 0
        self._wall_lines = wall_lines_of(fluid.solid, self.grid)
        self._map = None             # the last step's node map (its ε: solid_fraction)
        self._map_live = np.zeros(0, dtype=np.int64)   # the state indices of its particles
        self._map_on_fluid = False   # whether its B, u_s are still on the fluid
        n = dem.state.n
        self.hydro_force_si = np.zeros((n, 3))
        self.hydro_torque_si = np.zeros((n, 3))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def periodic_box(cls, shape, units: LatticeUnits, state: ParticleState, *, tau: float = 1.0,
                     collision: str = "bgk", params: DEMParams | None = None, n_sub: int = 1,
                     body_force_lu=0.0, dtype=np.float64, solid_operator: str = "nebb",
                     weighting: str = "B2", **kw) -> "CoupledSystem":
        """A wall-free periodic fluid box of ``shape`` nodes with the particles of ``state``
        (SI, x from 0 to nx δx; see the module docstring for the DEM's box faces); the PSM
        ``solid_operator`` and ``weighting`` as :class:`~solver.lbm.fluid.Fluid`'s."""
        nx, ny, nz = (int(s) for s in shape)
        fluid = Fluid((nx, ny, nz), tau, collision=collision, body_force=body_force_lu,
                      dtype=dtype, psm=True, solid_operator=solid_operator, weighting=weighting)
        dx = units.dx_si
        dem = DEM(state, params or DEMParams(), Geometry(nx * dx, ny * dx, nz * dx))
        return cls(fluid, dem, units, o_x=0, n_sub=n_sub, **kw)

    # ------------------------------------------------------------------ particles
    @property
    def state(self) -> ParticleState:
        return self.dem.state

    @property
    def t_si(self) -> float:
        return self.dem.t

    def alive_index(self) -> np.ndarray:
        return np.flatnonzero(self.dem.state.alive)

    def add_particles(self, new: ParticleState) -> None:
        """Append particles (their velocities as given) to the DEM state."""
        self.dem.state = append_particles(self.dem.state, new)
        k = new.n
        self.hydro_force_si = np.concatenate([self.hydro_force_si, np.zeros((k, 3))])
        self.hydro_torque_si = np.concatenate([self.hydro_torque_si, np.zeros((k, 3))])

    def compact(self) -> int:
        """Drop removed particles from the DEM state (contact-history partners renumbered; order
        of the present ones kept). Returns the number dropped."""
        s = self.dem.state
        keep = s.alive.astype(bool)
        n_drop = int((~keep).sum())
        if n_drop == 0:
            return 0
        new_index = np.cumsum(keep) - 1
        kw = {}
        for k, v in s.__dict__.items():
            if isinstance(v, np.ndarray):
                kw[k] = v[keep].copy()
        hp = kw["hist_partner"]
        part = hp >= 0
        ok = np.zeros_like(part)
        ok[part] = keep[hp[part]]
        hp[part & ok] = new_index[hp[part & ok]]
        hp[part & ~ok] = EMPTY
        kw["hist_xi"][part & ~ok] = 0.0
        self.dem.state = ParticleState(**kw, forces_valid=s.forces_valid)
        self.hydro_force_si = self.hydro_force_si[keep].copy()
        self.hydro_torque_si = self.hydro_torque_si[keep].copy()
        ml = self._map_live                     # the last map's particles, renumbered (−1: dropped)
        self._map_live = np.where(keep[ml], new_index[ml], -1)
        return n_drop

    # ------------------------------------------------------------------ fluid views
    def fluid_velocity_si(self) -> np.ndarray:
        """Fluid velocity (3, nx, ny, nz), m s⁻¹ (wall nodes 0)."""
        _, u = self.fluid.fields()
        return self.units.velocity_to_si(u)

    def local_fluid_velocity_si(self, pos_si, radius_si, u_lu=None) -> np.ndarray:
        """ε-weighted mean fluid velocity (n, 3), m s⁻¹, over the nodes spheres at ``pos_si`` (m)
        of radius ``radius_si`` would cover (wall nodes excluded). ``u_lu``: a precomputed
        lattice velocity field (else ``fluid.fields()`` is evaluated)."""
        pos = np.asarray(pos_si, dtype=np.float64).reshape(-1, 3)
        if len(pos) == 0:
            return np.zeros((0, 3))
        if u_lu is None:
            _, u_lu = self.fluid.fields()
        m = build_node_map(self.units.length_to_lu(pos), self._lattice_radius(radius_si),
                           self.grid, method=self.method, n_sub=self.exact_n_sub,
                           solid_mask=self.fluid.solid, wall_lines=self._wall_lines)
        return self.units.velocity_to_si(self.coupler.local_fluid_velocity(m, u_lu))

    def _lattice_radius(self, radius_si):
        """The radius (δx) a particle is mapped with: R/δx, plus ``radius_offset_lu`` if set."""
        r = np.asarray(radius_si) / self.units.dx_si
        return r + self.radius_offset_lu if self.radius_offset_lu else r

    def solid_fraction(self) -> np.ndarray:
        """Dense ε = min(Σε, 1) of the last step's map (nx, ny, nz)."""
        return self.coupler.solid_fraction()

    def interior_density(self, rho_lu) -> tuple[np.ndarray, np.ndarray]:
        """(state indices, mean ρ) of the last step's mapped particles: the mean of ``rho_lu``
        (nx, ny, nz, lattice units) over the nodes each particle covers fully (its own ε = 1),
        NaN for a particle with none; index −1 for a particle dropped since (:meth:`compact`).
        Where the NEBB operator keeps an excess that a moving particle drags the fluid with
        (docs/design.md §8 item 13)."""
        m = self._map
        if m is None or m.n_particles == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        n = m.n_particles
        owner = np.repeat(np.arange(n), np.diff(m.offsets))
        full = m.eps >= 1.0 - 1e-12
        rho = np.asarray(rho_lu, dtype=np.float64).reshape(-1)[m.node[full]]
        cnt = np.bincount(owner[full], minlength=n)
        tot = np.bincount(owner[full], weights=rho, minlength=n)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
        return self._map_live.copy(), mean

    def psm_weight(self) -> np.ndarray:
        """Dense B(ε, τ) the last LBM step used (nx, ny, nz; the fluid's weighting), rebuilt from
        the last map's ε (the fluid's own ``B`` is zeroed at the end of each step)."""
        out = np.zeros(self.grid.shape)
        b_from_eps(self.coupler.solid_fraction(), self.fluid.tau, out,
                   weighting_code(self.fluid.weighting))
        return out

    # ------------------------------------------------------------------ time step
    def _clear_map(self):
        if self._map is not None:
            if self._map_on_fluid:
                self.coupler.clear(self._map, self.fluid.B, self.fluid.us)
            else:
                self.coupler.forget(self._map)
        self._map = None
        self._map_on_fluid = False

    def _map_and_scatter(self, s, live) -> None:
        """Steps 1-2 for the present particles ``live`` of state ``s``: build the node map,
        scatter B and u_s into the fluid, set the PSM line flags."""
        u = self.units
        fluid = self.fluid
        if len(live):
            pos_lu = s.position[live] / u.dx_si
            m = build_node_map(pos_lu, self._lattice_radius(s.radius[live]), self.grid,
                               method=self.method, n_sub=self.exact_n_sub, solid_mask=fluid.solid,
                               wall_lines=self._wall_lines)
            vel_lu = s.velocity[live] * (u.dt_si / u.dx_si)
            om_lu = s.omega[live] * u.dt_si
            self.coupler.scatter(m, vel_lu, om_lu, fluid.B, fluid.us)
            self._map = m
            self._map_live = live
            self._map_on_fluid = True
            fluid.mark_psm_lines(m.seg_base // self.grid.nz)
        else:
            fluid.mark_psm_lines(np.zeros(0, dtype=np.int64))

    def _gather(self, live):
        """Step 4: (force, torque) per present particle, lattice units, (n, 3) each; B, u_s and
        the workspace cleared at the map's nodes in the same pass."""
        fluid = self.fluid
        F_lu, T_lu = self.coupler.gather_and_clear(self._map, fluid.force, fluid.B, fluid.us)
        self._map_on_fluid = False
        return F_lu, T_lu

    def step(self, n: int = 1) -> np.ndarray:
        """Advance ``n`` coupled LBM steps (module docstring); indices removed at the outlet."""
        removed = []
        for _ in range(int(n)):
            r = self._step_once()
            if len(r):
                removed.append(r)
        return np.concatenate(removed) if removed else np.zeros(0, dtype=np.int64)

    def _step_once(self) -> np.ndarray:
        timing = self.timing
        tk = time.perf_counter() if timing else 0.0
        u = self.units
        fluid = self.fluid
        s = self.dem.state
        live = np.flatnonzero(s.alive)
        # 1-2: clear the previous map, build and scatter this step's
        self._clear_map()
        self._map_and_scatter(s, live)
        if timing:
            t1 = time.perf_counter()
            self.timers["map"] += t1 - tk
            tk = t1
        # 3: LBM
        fluid.step(1)
        if timing:
            t1 = time.perf_counter()
            self.timers["lbm"] += t1 - tk
            tk = t1
        # 4: gather
        self.hydro_force_si[...] = 0.0
        self.hydro_torque_si[...] = 0.0
        if len(live):
            F_lu, T_lu = self._gather(live)
            self.hydro_force_si[live] = F_lu * u.force_scale
            self.hydro_torque_si[live] = T_lu * u.torque_scale
        f_ext = self.hydro_force_si.copy()
        if self.body_force_per_volume_si is not None and len(live):
            f_ext[live] += sphere_volume(s.radius[live])[:, None] * self.body_force_per_volume_si[None, :]
        if self.extra_force is not None:
            f_ext += np.asarray(self.extra_force(self), dtype=np.float64).reshape(s.n, 3)
        t_ext = self.hydro_torque_si if self.apply_torque else None
        if timing:
            t1 = time.perf_counter()
            self.timers["gather"] += t1 - tk
            tk = t1
        # 5: DEM sub-steps with the force held; outlet removal
        removed = self.dem.step(f_ext, u.dt_si, self.n_sub, t_ext)
        if timing:
            self.timers["dem"] += time.perf_counter() - tk
        self.n_steps += 1
        return removed

    def force_probe(self, method: str) -> tuple[np.ndarray, np.ndarray]:
        """(force, torque) per present particle, SI, (n_live, 3) each, that one coupled LBM step
        from the present state gives when the particles are mapped with ``method`` (:data:`METHODS`),
        with the state left as it was: populations, parity, time and map restored, the DEM not
        stepped. A diagnostic that compares sharing rules on one state, e.g. a deposit
        (docs/design.md §8 item 12); the trajectory after a probe is the one without it."""
        if method not in METHODS:
            raise ParameterError("mapping", f"must be one of {sorted(METHODS)}, got {method!r}")
        fluid, s = self.fluid, self.dem.state
        live = np.flatnonzero(s.alive)
        if self._map_on_fluid:              # only between a scatter and its gather
            raise RuntimeError("force_probe needs a state between steps")
        saved = (fluid._buf.copy(), fluid.parity, fluid.time, self.method, self._map,
                 self.coupler._last)
        F_lu = T_lu = np.zeros((0, 3))
        try:
            self._map = None
            self.method = method
            self._map_and_scatter(s, live)
            fluid.step(1)
            if len(live):
                F_lu, T_lu = self._gather(live)
            if self._map is not None:
                self.coupler.forget(self._map)
        finally:
            if self._map_on_fluid:
                self.coupler.clear(self._map, fluid.B, fluid.us)
            fluid._buf[...] = saved[0]
            fluid.parity, fluid.time, self.method, self._map = saved[1:5]
            self.coupler._last = saved[5]
            self._map_on_fluid = False
        return F_lu * self.units.force_scale, T_lu * self.units.torque_scale

    # ------------------------------------------------------------------ checkpoint
    def state_dict(self) -> dict:
        """Everything that determines the future (bit-exact): populations, parity and time of
        the fluid, the DEM state and time, the step count."""
        s = self.dem.state
        d = {k: v for k, v in s.__dict__.items() if isinstance(v, np.ndarray)}
        return {
            "fluid_f": np.stack(self.fluid.f), "fluid_parity": int(self.fluid.parity),
            "fluid_time": int(self.fluid.time), "body_force": self.fluid.body_force.copy(),
            "dem_state": d, "forces_valid": bool(s.forces_valid), "dem_t": float(self.dem.t),
            "dem_contacts": int(self.dem.n_contacts), "n_steps": int(self.n_steps),
            "hydro_force_si": self.hydro_force_si, "hydro_torque_si": self.hydro_torque_si,
        }

    def load_state_dict(self, d: dict) -> None:
        """Restore :meth:`state_dict` (the system must have been built with the same scene)."""
        f = d["fluid_f"]
        if f.shape != (len(self.fluid.f),) + self.fluid.shape or f.dtype != self.fluid.dtype:
            raise ParameterError("checkpoint", "fluid populations do not match this lattice")
        self._clear_map()
        self._load_fluid(d)
        self.fluid.parity = int(d["fluid_parity"])
        self.fluid.time = int(d["fluid_time"])
        self.fluid.body_force = np.array(d["body_force"], dtype=np.float64)
        self.dem.state = ParticleState(**{k: np.array(v) for k, v in d["dem_state"].items()},
                                       forces_valid=bool(d["forces_valid"]))
        self.dem.t = float(d["dem_t"])
        self.dem.n_contacts = int(d["dem_contacts"])
        self.n_steps = int(d["n_steps"])
        self.hydro_force_si = np.array(d["hydro_force_si"])
        self.hydro_torque_si = np.array(d["hydro_torque_si"])

    def _load_fluid(self, d: dict) -> None:
        """The checkpoint's populations into the fluid; B and u_s zero, no PSM lines."""
        for i, fi in enumerate(self.fluid.f):
            fi[...] = d["fluid_f"][i]
        self.fluid.B[...] = 0.0
        self.fluid.us[...] = 0.0
        self.fluid.mark_psm_lines(np.zeros(0, dtype=np.int64))
