"""The claims file: the paper's conclusions as data (``campaigns/reproduction/claims.yaml``).

Each claim names the campaign(s) whose datasets it reads, the statistic it is judged on (``P`` with
a Wilson interval at one grid point, ``phi5``/``phi95`` with the bootstrap CI, or ``arch_n``, the
arch sizes of the clogs), where it comes from in the paper, and one or more pass rules, all of
which must hold. A rule is a mapping whose first key names its kind:

``{at_least: K, of: N, at: {...}}``   ≥ K of N trials clog at the point ``at`` (with more than
                                      N done: the same fraction)
``{none_of: N, at: {...}}``           0 of N trials clog there
``{P_below: X, of: N, at: {...}}``    the estimate N_clog/N_done is below X (with ≥ N trials)
``{P_at_least: X, of: N, at: {...}}`` the Wilson 95 % interval reaches X (P ≥ X not excluded)
``{phi5_above: {claim: ID, beyond_ci: true}, of: N, at: {...}}``  φ̄5 lies above claim ID's φ̄5
                                      (beyond both bootstrap CIs), N trials per φ̄
``{w_star: W, of: N, at: {...}}``     the widest tested w/d with a clog is W and every wider
                                      tested w/d has 0 of N
``{arch_n_in: [n, ...], share: S, of: N, at: {...}}``  of the clogs at ``at`` whose arch was
                                      censused (at least N of them), a share ≥ S has its arch size
                                      n (``arch_n``, particles in the wall-to-wall chain) in the list

A claim may also name ``pooled: [[campaign, campaign, ...], ...]``: groups of its campaigns whose
trials at a rule's point are read as one sample, besides each campaign's own reading. Only count
rules pool (at_least, none_of, P_below, P_at_least); the verdicts pool a group only where its
datasets hold the same scene, tier and model and share no seed (:mod:`analysis.verdicts`).
``ablations: path/to/study.yaml`` names a study file (:mod:`analysis.reference_case`) whose
comparisons ablate the claim's case, for the page's account of why a claim is or is not reproduced.

This module only validates (the framework holds no physics and no statistics); the verdicts are
computed by :mod:`analysis.verdicts`. Errors are one line naming the YAML path and line
(:class:`~clogcampaign.errors.CampaignError`), as for a campaign file.
"""
from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from .errors import CampaignError
from .spec import AXES, SLUG
from .yamlload import format_path, load_yaml

STATISTICS = ("P", "phi5", "phi95", "arch_n")
#: Grid coordinates a rule's ``at`` may select (the campaign axes).
AT_KEYS = tuple(AXES)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Rule(_Strict):
    at: dict[str, float] = {}

    #: "clogging" (passes on clogs), "no_clogging" (passes on their absence) or "trend"
    direction: str = ""

    def kind(self) -> str:
        return next(k for k in type(self).model_fields if k in RULES)


class AtLeast(_Rule):
    at_least: int = Field(ge=1)
    of: int = Field(ge=1)
    direction: Literal["clogging"] = "clogging"


class NoneOf(_Rule):
    none_of: int = Field(ge=1)
    direction: Literal["no_clogging"] = "no_clogging"


class PBelow(_Rule):
    P_below: float = Field(gt=0.0, le=1.0)
    of: int = Field(ge=1)
    direction: Literal["no_clogging"] = "no_clogging"


class PAtLeast(_Rule):
    P_at_least: float = Field(gt=0.0, le=1.0)
    of: int = Field(ge=1)
    direction: Literal["clogging"] = "clogging"


class Above(_Strict):
    claim: str
    beyond_ci: bool = True


class Phi5Above(_Rule):
    phi5_above: Above
    of: int = Field(ge=1)
    direction: Literal["trend"] = "trend"


class WStar(_Rule):
    w_star: float = Field(gt=0.0)
    of: int = Field(ge=1)
    direction: Literal["trend"] = "trend"


class ArchNIn(_Rule):
    arch_n_in: list[int] = Field(min_length=1)
    share: float = Field(gt=0.0, le=1.0)
    of: int = Field(ge=1)
    direction: Literal["trend"] = "trend"

    @field_validator("arch_n_in")
    @classmethod
    def _sizes(cls, v):
        if any(n < 1 for n in v):
            raise ValueError("arch sizes must be whole numbers of particles >= 1")
        return sorted(set(v))


RULES = {"at_least": AtLeast, "none_of": NoneOf, "P_below": PBelow, "P_at_least": PAtLeast,
         "phi5_above": Phi5Above, "w_star": WStar, "arch_n_in": ArchNIn}
#: The statistic each rule kind reads.
#: Rule kinds whose trials can be pooled across campaigns (a claim's ``pooled`` groups).
POOLABLE = ("at_least", "none_of", "P_below", "P_at_least")
RULE_STATISTIC = {"at_least": "P", "none_of": "P", "P_below": "P", "P_at_least": "P",
                  "phi5_above": "phi5", "w_star": "P", "arch_n_in": "arch_n"}


class Paper(_Strict):
    source: str = Field(min_length=1, description="figure / section of the paper")
    value: str = Field(min_length=1, description="what the paper shows, in words and numbers")


class Claim(_Strict):
    id: str
    title: str = Field(min_length=1)
    paper: Paper
    campaigns: list[str] = Field(min_length=1)
    statistic: Literal[STATISTICS]  # type: ignore[valid-type]
    rules: list[dict] = Field(min_length=1)
    pooled: list[list[str]] = []
    #: a study file (analysis.reference_case) whose comparisons ablate this claim's case: the
    #: reproduction page lists what they find moves P, recomputed from the same records
    ablations: str = ""


class ClaimsFile(_Strict):
    title: str = "Reproduction of the paper's conclusions"
    claims: list[Claim] = Field(min_length=1)


class Claims:
    """A validated claims file: ``claims`` (list of :class:`Claim`) and ``rules[claim_id]`` (the
    typed rule models)."""

    def __init__(self, spec: ClaimsFile, rules: dict[str, list[_Rule]]):
        self.title = spec.title
        self.claims = spec.claims
        self.rules = rules

    def campaigns(self) -> list[str]:
        return list(dict.fromkeys(c for cl in self.claims for c in cl.campaigns))


def _line(lines, path):
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return lines.get((), None)


def _fail(path, msg, lines, source):
    return CampaignError(format_path(path), msg, _line(lines, path), source)


def _validation_error(exc: ValidationError, prefix: tuple, model, lines, source) -> CampaignError:
    e = exc.errors()[0]
    loc = prefix + tuple(p for p in e["loc"])
    msg = e["msg"].replace("Input should be", "must be").removeprefix("Value error, ")
    if e["type"] == "extra_forbidden":
        msg = "unknown key; allowed: " + ", ".join(_allowed(model, e["loc"][:-1]))
    elif e["type"] == "missing":
        msg = "required key is missing"
    return _fail(loc, msg, lines, source)


def _allowed(model, loc) -> list[str]:
    for p in loc:
        if isinstance(p, int):
            continue
        ann = model.model_fields[p].annotation
        args = getattr(ann, "__args__", ()) or (ann,)
        model = next((a for a in args if isinstance(a, type) and issubclass(a, BaseModel)), None)
        if model is None:
            return []
    return [k for k in model.model_fields if k != "direction"]


def _check_pooled(cl: Claim, typed: list[_Rule], here: tuple, lines, source) -> None:
    """A pooled group names two or more of the claim's own campaigns, each in one group only, on a
    claim whose rules all pool."""
    seen: set[str] = set()
    for gi, group in enumerate(cl.pooled):
        gp = here + ("pooled", gi)
        if len(set(group)) < 2:
            raise _fail(gp, "a pooled group names two or more different campaigns", lines, source)
        for k, name in enumerate(group):
            if name not in cl.campaigns:
                raise _fail(gp + (k,), f"{name!r} is not one of the claim's campaigns; allowed: "
                            + ", ".join(cl.campaigns), lines, source)
            if name in seen:
                raise _fail(gp + (k,), f"{name!r} is in two pooled groups", lines, source)
            seen.add(name)
    if cl.pooled:
        for ri, rule in enumerate(typed):
            if rule.kind() not in POOLABLE:
                raise _fail(here + ("pooled",), f"rule {ri} ({rule.kind()}) does not pool; "
                            "allowed with pooled: " + ", ".join(POOLABLE), lines, source)


def parse_claims(text: str, source: str | None = None) -> Claims:
    """Validate claims YAML text; raise :class:`CampaignError` (one line) on any problem."""
    data, lines = load_yaml(text, source)
    if not isinstance(data, dict):
        raise CampaignError("", "the claims file must be a YAML mapping", 1, source)
    try:
        spec = ClaimsFile.model_validate(data)
    except ValidationError as exc:
        raise _validation_error(exc, (), ClaimsFile, lines, source) from None
    ids: dict[str, int] = {}
    rules: dict[str, list[_Rule]] = {}
    for ci, cl in enumerate(spec.claims):
        here = ("claims", ci)
        if not SLUG.match(cl.id):
            raise _fail(here + ("id",), "must be a slug: letters, digits, '_', '.', '-'", lines, source)
        if cl.id in ids:
            raise _fail(here + ("id",), f"claim id {cl.id!r} is given twice", lines, source)
        ids[cl.id] = ci
        for k, name in enumerate(cl.campaigns):
            if not SLUG.match(name):
                raise _fail(here + ("campaigns", k), "must be a campaign name (a slug)", lines, source)
        typed = []
        for ri, raw in enumerate(cl.rules):
            rp = here + ("rules", ri)
            kinds = [k for k in raw if k in RULES]
            if len(kinds) != 1:
                raise _fail(rp, ("names no rule kind" if not kinds else "names several rule kinds")
                            + "; allowed: " + ", ".join(RULES), lines, source)
            model = RULES[kinds[0]]
            if "direction" in raw:
                raise _fail(rp + ("direction",), "unknown key; allowed: "
                            + ", ".join(_allowed(model, ())), lines, source)
            try:
                rule = model.model_validate(raw)
            except ValidationError as exc:
                raise _validation_error(exc, rp, model, lines, source) from None
            for key in rule.at:
                if key not in AT_KEYS:
                    raise _fail(rp + ("at", key), "unknown grid axis; allowed: " + ", ".join(AT_KEYS),
                                lines, source)
            need = RULE_STATISTIC[kinds[0]]
            if need != cl.statistic:
                raise _fail(here + ("statistic",), f"rule {kinds[0]} reads statistic {need}; "
                            f"allowed with statistic {cl.statistic}: "
                            + ", ".join(k for k, s in RULE_STATISTIC.items() if s == cl.statistic),
                            lines, source)
            if need == "P" and kinds[0] != "w_star" and "phi" not in rule.at:
                raise _fail(rp + ("at",), "must give phi (the point whose P is judged)", lines, source)
            typed.append(rule)
        rules[cl.id] = typed
        _check_pooled(cl, typed, here, lines, source)
    for ci, cl in enumerate(spec.claims):
        for ri, rule in enumerate(rules[cl.id]):
            if isinstance(rule, Phi5Above):
                ref = rule.phi5_above.claim
                path = ("claims", ci, "rules", ri, "phi5_above", "claim")
                if ref not in ids or ref == cl.id:
                    raise _fail(path, f"no other claim {ref!r}; allowed: "
                                + ", ".join(i for i in ids if i != cl.id), lines, source)
    return Claims(spec, rules)


def load_claims(path: str | Path) -> Claims:
    """Read and validate a claims file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CampaignError("", f"claims file not found: {p}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CampaignError("", f"cannot read claims file {p}: {exc}") from None
    return parse_claims(text, source=p.name)
