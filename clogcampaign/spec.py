"""The campaign specification (YAML schema), validated with pydantic.

A campaign fixes a *scene* (numerics and physical constants; every key defaults to the paper's
value) and a *grid* over the dimensionless groups of Di Vaira et al. (2023) — or physical knobs —
expanded into Bernoulli trials. See ``campaigns/*.yaml`` and the README for examples.
"""
from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path
from typing import Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator
from pydantic_core import PydanticCustomError

from solver.dem.materials import Material as _Material
from solver.dlvo import DLVOConstants as _DLVOConstants
from solver.errors import ParameterError as _ParameterError
from solver.trial.run import Scene as _Scene

from .errors import CampaignError
from .yamlload import format_path, load_yaml

#: Grid axes: the paper's groups and the physical knobs (SI) that can replace them.
GROUP_AXES = ("w_d", "St", "Ad_w", "Ad_p", "mu", "phi")
KNOB_AXES = ("G", "A132", "A131", "d")
AXES = GROUP_AXES + KNOB_AXES

#: Values an axis takes when the grid does not name it: the solver's paper scene
#: (``solver.Scene``, §3–4), the one source of every default here.
AXIS_DEFAULTS = {k: getattr(_Scene, k) for k in ("w_d", "St", "Ad_w", "Ad_p", "mu")}

#: Allowed ranges: (low, high, low_inclusive, high_inclusive) and units.
AXIS_RANGES = {
    "w_d": (1.0, math.inf, False, False, "1"),
    "St": (0.0, math.inf, False, False, "1"),
    "Ad_w": (0.0, math.inf, True, False, "1"),
    "Ad_p": (0.0, math.inf, True, False, "1"),
    "mu": (0.0, math.inf, True, False, "1"),
    "phi": (0.0, 0.36, False, True, "1"),
    "G": (0.0, math.inf, False, False, "Pa m-1"),
    "A132": (0.0, math.inf, True, False, "J"),
    "A131": (0.0, math.inf, True, False, "J"),
    "d": (0.0, math.inf, False, False, "m"),
}

#: Pairs that describe the same physics twice (a knob fixes the group it replaces).
EXCLUSIVE = (("St", "G"), ("Ad_w", "A132"), ("Ad_p", "A131"))

MODELS = ("lbm-dem", "synthetic-logistic")

#: ``scene.fidelity``: a named tier of solver.fidelity.TIERS (it fixes the numerics) or custom.
FIDELITIES = ("paper", "standard", "screening", "custom")

#: ``scene.hydrodynamic_radius``: nominal (the paper's PSM sphere) or calibrated (mapped with
#: R + ΔR from clogcampaign/data/hydrodynamic_radius.json; only with fidelity: custom).
HYDRODYNAMIC_RADII = ("nominal", "calibrated")


def _tiers() -> dict:
    from solver.fidelity import TIERS
    return TIERS


def range_text(axis: str) -> str:
    lo, hi, li, hi_inc, _ = AXIS_RANGES[axis]
    return f"{'[' if li else '('}{lo:g}, {hi:g}{']' if hi_inc else ')'}"


def in_range(axis: str, v: float) -> bool:
    lo, hi, li, hi_inc, _ = AXIS_RANGES[axis]
    return (v > lo or (li and v == lo)) and (v < hi or (hi_inc and v == hi))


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
    stop_D: float = Field(_Scene.stop_D, gt=0, description="stop distance D̄ (3.1)")
    fidelity: Literal[FIDELITIES] = "paper"  # type: ignore[valid-type]
    hydrodynamic_radius: Literal[HYDRODYNAMIC_RADII] = _Scene.hydrodynamic_radius  # type: ignore[valid-type]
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


def is_adaptive(spec: CampaignSpec) -> bool:
    return spec.sampling.mode == "adaptive"


def allowed_phis(spec: CampaignSpec) -> list[float]:
    """The φ̄ values an adaptive campaign may run (``sampling.phi``)."""
    ph = spec.sampling.phi
    return RangeStep(start=ph.start, stop=ph.stop, step=ph.step).values()


def _sampling_checks(spec: CampaignSpec, fail) -> None:
    s = spec.sampling
    extra = [k for k in ("budget", "batch", "phi", "target_width") if getattr(s, k) is not None]
    if s.mode == "grid":
        if extra:
            fail(("sampling", extra[0]), "is only allowed with mode: adaptive (allowed modes: "
                 + ", ".join(SAMPLING_MODES) + ")")
        if spec.trials is None:
            fail(("trials",), "required key is missing")
        return
    for key in ("budget", "batch", "phi"):
        if getattr(s, key) is None:
            fail(("sampling", key), "required with mode: adaptive")
    if s.batch > s.budget:
        fail(("sampling", "batch"), f"batch {s.batch} exceeds budget {s.budget}")
    for key in ("start", "stop"):
        v = getattr(s.phi, key)
        if not math.isfinite(v) or not in_range("phi", v):
            fail(("sampling", "phi", key), f"value {v:g} out of range; allowed {range_text('phi')}")
    if s.phi.start >= s.phi.stop:
        fail(("sampling", "phi"), f"start {s.phi.start:g} must be below stop {s.phi.stop:g}")
    if (s.phi.stop - s.phi.start) / s.phi.step > 10_000:
        fail(("sampling", "phi", "step"), "more than 10000 allowed φ̄ values")
    if "phi" in spec.grid:
        fail(("grid", "phi"), "mode: adaptive chooses φ̄ from sampling.phi; remove grid.phi")
    if spec.trials is not None:
        fail(("trials",), "mode: adaptive sets the trials by sampling.budget and batch; remove "
             "trials")


def grid_values(spec: CampaignSpec) -> dict[str, list[float]]:
    """Each grid axis's list of values, in YAML order."""
    out = {}
    for axis, v in spec.grid.items():
        if isinstance(v, (RangeStep, RangeNum)):
            out[axis] = v.values()
        elif isinstance(v, list):
            out[axis] = [float(x) for x in v]
        else:
            out[axis] = [float(v)]
    return out


def _line(lines, path):
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return lines.get((), None)


def _semantic_checks(spec: CampaignSpec, lines, source):
    def fail(path, msg):
        raise CampaignError(format_path(path), msg, _line(lines, path), source)

    for axis in spec.grid:
        if axis not in AXES:
            fail(("grid", axis), f"unknown axis; allowed: {', '.join(AXES)}")
    _sampling_checks(spec, fail)
    if "phi" not in spec.grid and not is_adaptive(spec):
        fail(("grid",), "the grid must give phi (the solid fraction φ̄ the log-odds model fits)")
    values = grid_values(spec)
    for axis, vals in values.items():
        if not vals:
            fail(("grid", axis), "gives no values")
        for i, v in enumerate(vals):
            if not math.isfinite(v) or not in_range(axis, v):
                fail(("grid", axis), f"value {v:g} out of range; allowed {range_text(axis)}")
        if len(set(vals)) != len(vals):
            fail(("grid", axis), "repeats a value")
    for a, b in EXCLUSIVE:
        if a in spec.grid and b in spec.grid:
            fail(("grid", b), f"{b} and {a} both given; give one (the other is derived)")
    seen: dict[str, int] = {}
    for zi, group in enumerate(spec.zip):
        if len(group) < 2:
            fail(("zip", zi), "a zip needs at least two axes")
        for axis in group:
            if axis not in spec.grid:
                fail(("zip", zi), f"axis {axis!r} is not in the grid")
            if axis == "phi":
                fail(("zip", zi), "phi cannot be zipped (it is the fitted axis)")
            if axis in seen:
                fail(("zip", zi), f"axis {axis!r} is given in more than one zip")
            seen[axis] = zi
        lens = {axis: len(values[axis]) for axis in group}
        if len(set(lens.values())) != 1:
            fail(("zip", zi), "zipped axes have unequal lengths: "
                 + ", ".join(f"{k}={v}" for k, v in lens.items()))
    if spec.model == "lbm-dem" and spec.scene.hydrodynamic_radius == "calibrated":
        from .hydro_radius import radius_offset
        sc = spec.scene
        try:
            radius_offset(sc.resolution, sc.collision, sc.tau)
        except CampaignError as exc:
            fail(("scene", "hydrodynamic_radius"), exc.message)
    if spec.model == "synthetic-logistic" and spec.synthetic is None:
        fail(("synthetic",), "model synthetic-logistic needs a synthetic: {phi50, width} block")
    if spec.model != "synthetic-logistic" and spec.synthetic is not None:
        fail(("synthetic",), "a synthetic block is only allowed with model: synthetic-logistic")
    if spec.synthetic is not None:
        for key in ("phi50", "width"):
            v = getattr(spec.synthetic, key)
            if not isinstance(v, (int, float)) and v.by not in spec.grid:
                fail(("synthetic", key, "by"), f"axis {v.by!r} is not in the grid")
            if not isinstance(v, (int, float)) and v.by == "phi":
                fail(("synthetic", key, "by"), "cannot depend on phi")
    n_points = 1
    for dim in dims(spec):
        n_points *= len(values[dim[0]])
    per_point = spec.sampling.budget if is_adaptive(spec) else spec.trials
    if n_points * per_point > 1_000_000:
        fail(("sampling", "budget") if is_adaptive(spec) else ("trials",),
             f"{n_points} points × {per_point} trials exceeds 1,000,000 trials")


def dims(spec: CampaignSpec) -> list[tuple[str, ...]]:
    """The dataset dimensions: one tuple of axes per dimension (zipped axes share one)."""
    zipped = {a: tuple(g) for g in spec.zip for a in g}
    out, done = [], set()
    for axis in spec.grid:
        if axis in done:
            continue
        group = zipped.get(axis, (axis,))
        out.append(group)
        done.update(group)
    return out


def dim_name(group: tuple[str, ...]) -> str:
    return "__".join(group)


def _pydantic_error(exc: ValidationError, lines, source) -> CampaignError:
    err = exc.errors()[0]
    loc = tuple(p for p in err["loc"])
    # pydantic adds union-member names (e.g. 'float', 'list[float]', 'RangeStep') to loc; drop them
    clean = tuple(p for p in loc if isinstance(p, int) or not _is_type_tag(str(p)))
    msg = err["msg"]
    if err["type"] in ("tier_conflict", "calibrated_tier", "solver_check"):
        clean = clean + (err["ctx"]["field"],)
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
        parent = clean[:-1]
        allowed = _allowed_keys(parent)
        if allowed:
            msg += f"; allowed: {', '.join(allowed)}"
    elif err["type"] == "missing":
        msg = "required key is missing"
    elif err["type"] == "model_type":
        allowed = _allowed_keys(clean)
        msg = "must be a mapping" + (f" with keys from: {', '.join(allowed)}" if allowed else "")
    msg = msg.replace("Input should be", "must be").removeprefix("Value error, ")
    if "grid" in clean[:1] and len(clean) >= 2 and err["type"] not in ("extra_forbidden",):
        msg = ("must be a number, a list of numbers, {start, stop, step} or {start, stop, num}"
               + (f" ({err['msg']})" if "step" in err["msg"] or "values" in err["msg"] else ""))
    return CampaignError(format_path(clean), msg, _line(lines, clean), source)


_TYPE_TAGS = re.compile(r"^(float|int|str|bool|list\[.*\]|dict\[.*\]|RangeStep|RangeNum|FunctionOf|"
                        r"function-after\[.*\]|literal\[.*\]|SyntheticSpec|SamplingSpec|SamplingPhi|none|is-instance\[.*\])$")


def _is_type_tag(s: str) -> bool:
    return bool(_TYPE_TAGS.match(s))


def _allowed_keys(parent: tuple) -> list[str]:
    model: Any = CampaignSpec
    for p in parent:
        if isinstance(p, int):
            continue
        field = getattr(model, "model_fields", {}).get(p)
        if field is None:
            return []
        ann = field.annotation
        model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        if model is None:
            args = getattr(ann, "__args__", ())
            model = next((a for a in args if isinstance(a, type) and issubclass(a, BaseModel)), None)
            if model is None:
                return []
    return list(getattr(model, "model_fields", {}).keys())


def parse_campaign(text: str, source: str | None = None) -> CampaignSpec:
    """Validate campaign YAML text; raise :class:`CampaignError` (one line) on any problem."""
    data, lines = load_yaml(text, source)
    if not isinstance(data, dict):
        raise CampaignError("", "the campaign must be a YAML mapping", 1, source)
    for key in ("seed", "trials"):
        if key in data and (isinstance(data[key], (bool, str)) or data[key] is None):
            raise CampaignError(key, "must be an integer", _line(lines, (key,)), source)
    if isinstance(data.get("grid"), dict):
        for axis, v in data["grid"].items():
            if isinstance(v, dict):
                why = range_problem(v)
                if why:
                    raise CampaignError(format_path(("grid", axis)), why, _line(lines, ("grid", axis)),
                                        source)
            if isinstance(v, bool) or (isinstance(v, list) and any(isinstance(x, (bool, str)) for x in v)) \
                    or isinstance(v, str):
                raise CampaignError(format_path(("grid", axis)),
                                    "must be a number, a list of numbers, {start, stop, step} or "
                                    "{start, stop, num}", _line(lines, ("grid", axis)), source)
    try:
        spec = CampaignSpec.model_validate(data)
    except ValidationError as exc:
        raise _pydantic_error(exc, lines, source) from None
    _semantic_checks(spec, lines, source)
    return spec


def load_campaign(path: str | Path) -> tuple[CampaignSpec, str]:
    """Read and validate a campaign file; return (spec, text)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CampaignError("", f"campaign file not found: {p}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CampaignError("", f"cannot read campaign file {p}: {exc}") from None
    return parse_campaign(text, source=p.name), text


def text_hash(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def scene_differences(scene: SceneSpec) -> list[str]:
    """The scene keys (geometry, stop_D, constants; not the tier's numerics) whose values differ
    from the paper's scene (the SceneSpec defaults), as ``"key=value (paper value)"``.
    An empty list means the full paper scene; otherwise the scene is *reduced*."""
    skip = {"fidelity", "resolution", "collision", "tau", "precision", "hydrodynamic_radius"}
    paper = _flat(SceneSpec().model_dump())
    mine = _flat(scene.model_dump())
    return [f"{k}={mine[k]!r} (paper {paper[k]!r})" for k in paper
            if k not in skip and mine[k] != paper[k]]
