"""From YAML text to a checked :class:`CampaignSpec`: grid values and dimensions, the semantic checks
pydantic cannot make, and one-line errors naming the YAML path and line."""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from ..errors import CampaignError
from ..yamlload import format_path, load_yaml
from .axes import AXES, EXCLUSIVE, in_range, range_text
from .models import CampaignSpec, RangeNum, RangeStep, range_problem
from .adaptive import _sampling_checks, is_adaptive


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
        from ..hydro_radius import radius_offset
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
    if "field" in (err.get("ctx") or {}):     # our model checks name the field they refuse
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
