"""Registry of verification cases and the record each returns."""
from __future__ import annotations

from dataclasses import dataclass, asdict, field
from typing import Callable

GROUPS = ("lbm", "dem", "coupled", "stability")


@dataclass
class Record:
    """Outcome of one verification case.

    ``value`` and ``reference`` are in ``units``; ``tolerance`` is stated in the same sense as the
    case's docstring says (relative unless ``units`` says otherwise); ``passed`` is decided by the
    case itself. ``details`` carries extra numbers worth reporting (e.g. profile L2 error).
    ``report_only``: a reported comparison, not a check (e.g. a reference the method is known
    not to reproduce, or a case skipped for a missing optional package): it never counts as a
    failure; ``note`` says in one line what the number means ("method error −12.0 %",
    "not reproduced: …", "skipped: …").
    """

    name: str
    group: str
    value: float
    reference: float
    tolerance: float
    units: str
    passed: bool
    details: dict = field(default_factory=dict)
    report_only: bool = False
    note: str = ""

    @property
    def status(self) -> str:
        """"pass", "FAIL" or "report" (report-only records)."""
        return "report" if self.report_only else ("pass" if self.passed else "FAIL")

    def as_dict(self) -> dict:
        d = asdict(self)
        d["passed"] = bool(d["passed"])
        return d


@dataclass
class _Case:
    func: Callable[..., Record | list[Record]]
    group: str
    quick: bool


_CASES: list[_Case] = []


def register(group: str, quick: bool = True):
    """Decorator: register a case function (no required arguments) under ``group``.

    ``quick=True`` cases run in ``clog verify --quick``; slow ones only in the full run.
    The function may return one Record or a list of them.
    """
    if group not in GROUPS:
        raise ValueError(f"group must be one of {GROUPS}, got {group!r}")

    def deco(func):
        _CASES.append(_Case(func, group, quick))
        return func

    return deco


def cases(group: str | None = None, quick: bool = False, names=None) -> list[_Case]:
    """Registered cases, filtered by group, (if ``quick``) to the quick ones and (if ``names``)
    to the case functions of those names."""
    return [c for c in _CASES if (group is None or c.group == group) and (c.quick or not quick)
            and (not names or c.func.__name__ in names)]


def case_names() -> list[str]:
    """The names of every registered case function, in registration order."""
    return [c.func.__name__ for c in _CASES]


def run_cases(group: str | None = None, quick: bool = False, names=None) -> list[Record]:
    """Run the selected cases (:func:`cases`) and return their records (flattened)."""
    out: list[Record] = []
    for c in cases(group, quick, names):
        r = c.func()
        out.extend(r if isinstance(r, list) else [r])
    return out
