"""The pydantic models of a campaign file: scene (ridges, DLVO, DEM), grid ranges, the synthetic
model's function, the sampling of φ̄ and the campaign itself; unknown keys are refused."""
from __future__ import annotations

import math
import re
from typing import Literal, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from pydantic_core import PydanticCustomError
from solver.dem.materials import Material as _Material
from solver.dlvo import DLVOConstants as _DLVOConstants
from solver.errors import ParameterError as _ParameterError
from solver.trial.run import Scene as _Scene
from .axes import (AXES, FIDELITIES, HYDRODYNAMIC_RADII, MODELS, PSM_WEIGHTINGS, SOLID_OPERATORS, WALLS,
                   _tiers)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False, frozen=True)


def _solver_check(build, values: dict) -> None:
    """Run the solver's own check of a block (``build(**values)``): a ParameterError becomes a
    validation error naming its field, so the campaign and the solver refuse the same values."""
    try:
        build(**values)
    except _ParameterError as exc:
        raise PydanticCustomError("solver_check", "{message}",
                                  {"field": exc.field, "message": exc.message}) from None


class RidgeSpec(_Strict):
    """Ridge geometry of the test cell (§3.1, figure 6); lengths in particle diameters."""

    height_d: float = Field(_Scene.ridge_height_d, gt=0.0, lt=0.5, description="ridge height a/d")
    count: int = Field(_Scene.ridge_count, ge=0, le=100, description="ridges per wall over the length l")
    length_d: float = Field(_Scene.ridge_length_d, gt=0.0, description="streamwise ridge length / d")
    profile: Literal["rectangular"] = _Scene.ridge_profile


class DLVOSpec(_Strict):
    """DLVO constants of table 1 (SI): the fields, defaults and checks of
    :class:`solver.dlvo.DLVOConstants`."""

    kappa: float = Field(_DLVOConstants.kappa, description="inverse Debye length, m-1")
    permittivity: float = Field(_DLVOConstants.permittivity,
                                description="absolute fluid permittivity, F m-1")
    psi: float = Field(_DLVOConstants.psi, description="surface potential, V")
    sigma: float = Field(_DLVOConstants.sigma, description="Stern layer thickness, m")
    cutoff: float = Field(_DLVOConstants.cutoff, description="outer cutoff distance, m")
    inner_ramp: float = Field(_DLVOConstants.inner_ramp,
                              description="inner ramp start, units of sigma")

    @model_validator(mode="after")
    def _solver(self):
        _solver_check(_DLVOConstants, self.model_dump())
        return self


class DEMSpec(_Strict):
    """Contact material (§2.2): Hertz + tangential history + Coulomb; the fields, defaults and
    checks of :class:`solver.dem.materials.Material` (friction is the grid's mu)."""

    youngs_modulus: float = Field(_Material.youngs_modulus, description="Young's modulus Y, Pa")
    poisson: float = Field(_Material.poisson, description="Poisson ratio")
    restitution: float = Field(_Material.restitution, description="coefficient of restitution e")

    @model_validator(mode="after")
    def _solver(self):
        _solver_check(_Material, self.model_dump())
        return self


class SceneSpec(_Strict):
    """Fixed numerics and physics of every trial; defaults are the paper's scene, taken from
    ``solver.Scene`` (docs/design.md §3)."""

    resolution: int = Field(_Scene.resolution, ge=4, le=64, description="d/δx")
    h_d: float = Field(_Scene.h_d, gt=0, description="spanwise (periodic) height h/d")
    l_d: float = Field(_Scene.l_d, gt=0, description="streamwise length l/d")
    ridge: RidgeSpec = RidgeSpec()
    density_ratio: float = Field(_Scene.density_ratio, gt=0, description="ρ_p/ρ_f")
    d: float = Field(_Scene.d, gt=0, description="particle diameter, m")
    rho_f: float = Field(_Scene.rho_f, gt=0, description="fluid density, kg m-3")
    nu: float = Field(_Scene.nu, gt=0, description="kinematic viscosity, m2 s-1")
    tau: float = Field(_Scene.tau, gt=0.5, description="LBM relaxation time (ν* = (τ − ½)/3)")
    collision: Literal["bgk", "trt"] = _Scene.collision
    precision: Literal["f64", "f32"] = _Scene.precision
    backend: Literal["cpu", "cuda"] = Field(_Scene.backend, description="where the LBM and the "
                                            "coupling run: cpu, or cuda (the cuda extra and a device)")
    stop_D: float = Field(_Scene.stop_D, gt=0, description="stop distance D̄ (3.1)")
    fidelity: Literal[FIDELITIES] = "paper"  # type: ignore[valid-type]
    hydrodynamic_radius: Literal[HYDRODYNAMIC_RADII] = _Scene.hydrodynamic_radius  # type: ignore[valid-type]
    walls: Literal[WALLS] = _Scene.walls  # type: ignore[valid-type]
    psm_weighting: Literal[PSM_WEIGHTINGS] = _Scene.psm_weighting  # type: ignore[valid-type]
    solid_operator: Literal[SOLID_OPERATORS] = _Scene.solid_operator  # type: ignore[valid-type]
    pressure_force: bool = Field(_Scene.pressure_force, strict=True, description=(
        "the pressure-gradient force G V_p on each particle (the project's addition: the body "
        "force stands for the pressure gradient; §2 does not say); false is an ablation"))
    inject_velocity: Literal["fluid", "rest"] = Field(_Scene.inject_velocity, description=(
        "a new particle's velocity: fluid (the ε-weighted local fluid velocity) or rest (an "
        "ablation of the injection rule; the paper says only 'added constantly')"))
    mapping: Literal["linear", "tclb", "tclb_split"] = Field(_Scene.mapping, description=(
        "particles onto nodes: linear (the linear ε, ε-weighted solid velocity, force split by "
        "ε share), tclb (the paper's own code's rule: every particle within R + √3 of a node "
        "takes part, plain mean velocity, each gets the node's whole force; an ablation, cpu "
        "backend only) or tclb_split (tclb's reach and velocity, the force split by ε share: "
        "an ablation of tclb's force count, cpu only)"))
    clog_window_d: float = Field(_Scene.clog_window_d, gt=0, description=(
        "the clog criterion's window, in d/<v>: clogged after that long with no exit and the "
        "moving front advancing < 1 d (solver.trial.progress; the paper gives no window). A "
        "longer window is a diagnostic of how long a stall holds"))
    n_sub_min: int = Field(_Scene.n_sub_min, ge=1, le=100, strict=True, description=(
        "a floor on n_sub, the DEM sub-steps per LBM step (1: its bounds alone, "
        "solver.dem.substep); an ablation: 8 is the paper's §2.3 rule read for a mechanical scene"))
    dlvo: DLVOSpec = DLVOSpec()
    dem: DEMSpec = DEMSpec()

    @model_validator(mode="before")
    @classmethod
    def _tier_defaults(cls, data):
        """A named tier fills in the numerics it fixes where the scene does not give them."""
        if isinstance(data, dict):
            tier = data.get("fidelity", "paper")
            if isinstance(tier, str) and tier in _tiers():
                data = dict(data)
                for k, v in _tiers()[tier].items():
                    data.setdefault(k, v)
        return data

    @model_validator(mode="after")
    def _checks(self):
        if self.fidelity in _tiers():
            for k, v in _tiers()[self.fidelity].items():
                if getattr(self, k) != v:
                    raise PydanticCustomError(
                        "tier_conflict",
                        "{given} conflicts with fidelity: {tier} (which sets {field} {want}); "
                        "use fidelity: custom to set resolution, collision, tau or precision",
                        {"field": k, "given": f"{getattr(self, k)!r}", "tier": self.fidelity,
                         "want": f"{v!r}"})
        if self.hydrodynamic_radius == "calibrated" and self.fidelity in _tiers():
            raise PydanticCustomError(
                "calibrated_tier",
                "calibrated is refused under fidelity: {tier} (a named tier keeps the nominal "
                "PSM radius, the paper's method); use fidelity: custom",
                {"field": "hydrodynamic_radius", "tier": self.fidelity})
        if self.walls == "subgrid" and self.fidelity == "paper":
            raise PydanticCustomError(
                "subgrid_paper",
                "subgrid is refused under fidelity: paper (it keeps the paper's bounce-back "
                "walls); allowed: bounce_back", {"field": "walls"})
        for k, paper in (("psm_weighting", "B2"), ("solid_operator", "nebb")):
            if getattr(self, k) != paper and self.fidelity in _tiers():
                raise PydanticCustomError(
                    "psm_variant_tier",
                    "{given} is refused under fidelity: {tier} (a named tier keeps the paper's "
                    "PSM, B2 + nebb); use fidelity: custom",
                    {"field": k, "given": getattr(self, k), "tier": self.fidelity})
        if self.mapping in ("tclb", "tclb_split") and self.backend != "cpu":
            raise PydanticCustomError(
                "tclb_backend", "{mapping} runs on the cpu backend only (its sharing rule has no cuda "
                "kernel); allowed with backend {backend}: linear",
                {"field": "mapping", "backend": self.backend, "mapping": self.mapping})
        if self.collision == "bgk" and self.tau != 1.0:
            # BGK's wall location and viscosity-dependent error are tau dependent; docs/design.md
            # §4 uses TRT for tau != 1.
            raise ValueError("collision: bgk is used with tau = 1 only; use trt for tau != 1")
        if self.h_d < 2.0 or self.l_d < 4.0:
            raise ValueError("h_d must be ≥ 2 and l_d ≥ 4 (particles and injection region must fit)")
        return self


class RangeStep(_Strict):
    start: float
    stop: float
    step: float

    @model_validator(mode="after")
    def _ok(self):
        if self.step == 0 or (self.stop - self.start) / self.step < 0:
            raise ValueError("step must be non-zero and point from start towards stop")
        if abs(self.stop - self.start) / abs(self.step) > 10_000:
            raise ValueError("more than 10000 values on one axis")
        return self

    def values(self) -> list[float]:
        n = int(math.floor((self.stop - self.start) / self.step + 1e-9))
        vals = [self.start + i * self.step for i in range(n + 1)]
        return [round(v, 12) for v in vals]


class RangeNum(_Strict):
    start: float
    stop: float
    num: int = Field(gt=0, le=10_000)

    def values(self) -> list[float]:
        if self.num == 1:
            return [self.start]
        return [round(self.start + (self.stop - self.start) * i / (self.num - 1), 12)
                for i in range(self.num)]


AxisValue = Union[float, list[float], RangeStep, RangeNum]


def range_problem(v: dict) -> str:
    """What is wrong with a grid range mapping ({start, stop, step} or {start, stop, num}), in
    one phrase; "" when nothing is (the value checks of RangeStep/RangeNum still apply)."""
    allowed = ("start", "stop", "step", "num")
    unknown = [k for k in v if k not in allowed]
    if unknown:
        return f"unknown range key {unknown[0]!r}; allowed: {', '.join(allowed)}"
    if "start" not in v or "stop" not in v:
        return "a range needs start and stop, and step or num"
    if ("step" in v) == ("num" in v):
        return ("give step or num, not both" if "step" in v
                else "a range needs step or num besides start and stop")
    for k, x in v.items():
        if isinstance(x, (bool, str)) or not isinstance(x, (int, float)):
            return f"range {k} must be a number, got {x!r}"
    if v["start"] > v["stop"]:
        return f"range start {v['start']:g} is above stop {v['stop']:g}"
    if "step" in v and v["step"] <= 0:
        return f"range step must be > 0, got {v['step']:g}"
    if "num" in v and (not float(v["num"]).is_integer() or not 1 <= v["num"] <= 10_000):
        return f"range num must be an integer 1–10000, got {v['num']:g}"
    return ""


class FunctionOf(_Strict):
    """A synthetic parameter given as a table over another axis (linear interpolation)."""

    by: Literal[AXES]  # type: ignore[valid-type]
    x: list[float]
    y: list[float]

    @model_validator(mode="after")
    def _ok(self):
        if len(self.x) != len(self.y) or len(self.x) < 1:
            raise ValueError("x and y must be non-empty lists of equal length")
        if any(b <= a for a, b in zip(self.x, self.x[1:])):
            raise ValueError("x must be strictly increasing")
        return self


class SyntheticSpec(_Strict):
    """``synthetic-logistic`` model: P(clog) = 1/(1 + exp(−(φ̄ − φ̄50)/s)). Statistical, not physics."""

    phi50: Union[float, FunctionOf]
    width: Union[float, FunctionOf]
    cost_seconds: float = Field(0.0, ge=0, le=3600)

    @field_validator("width")
    @classmethod
    def _pos(cls, v):
        vals = [v] if isinstance(v, (int, float)) else v.y
        if any(x <= 0 for x in vals):
            raise ValueError("width must be > 0")
        return v


#: ``sampling.mode``: grid (every grid point × trials; the default) or adaptive (rounds of φ̄
#: chosen from the finished outcomes, per combination of the other axes).
SAMPLING_MODES = ("grid", "adaptive")


class SamplingPhi(_Strict):
    """The φ̄ values an adaptive campaign may choose: start, start + step, …, ≤ stop."""

    start: float
    stop: float
    step: float = Field(0.01, gt=0.0, description="spacing of the allowed φ̄ (injection resolution)")


class SamplingSpec(_Strict):
    """``sampling:``: how the φ̄ of the trials are chosen (see :mod:`analysis.design`)."""

    mode: Literal[SAMPLING_MODES] = "grid"  # type: ignore[valid-type]
    budget: int | None = Field(None, gt=0, le=100_000,
                               description="trials per combination of the other axes")
    batch: int | None = Field(None, gt=0, le=10_000, description="trials per round")
    phi: SamplingPhi | None = None
    target_width: float | None = Field(None, gt=0.0, le=0.36,
                                       description="stop once both 95 % CI widths are ≤ this")


SLUG = re.compile(r"^[A-Za-z0-9_.-]+$")


class CampaignSpec(_Strict):
    name: str
    description: str = ""
    seed: int = Field(ge=0, lt=2**63)
    trials: int | None = Field(None, gt=0, le=100_000)
    model: Literal[MODELS] = "lbm-dem"  # type: ignore[valid-type]
    synthetic: SyntheticSpec | None = None
    scene: SceneSpec = SceneSpec()
    grid: dict[str, AxisValue] = {}
    zip: list[list[str]] = []
    sampling: SamplingSpec = SamplingSpec()
    #: what a trial's seed derives from: "trial" (default) — its whole identity (model, scene,
    #: point, index), so any change of the scene reseeds; "point" — the model, grid point and
    #: trial index only, so campaigns that differ only in their scene (ablations, tiers) inject
    #: from the same random stream, trial for trial.
    seeds: Literal["trial", "point"] = "trial"

    @field_validator("name")
    @classmethod
    def _slug(cls, v):
        if not SLUG.match(v) or ".." in v or v in (".",):
            raise ValueError("must be a slug: letters, digits, '_', '.', '-' (no '..')")
        return v
