"""Adaptive φ̄ sampling: the rounds of trials of each combination of the other axes.

``sampling: {mode: adaptive}`` runs each combination in rounds of ``batch`` trials until its
``budget`` is spent or both 95 % CI widths of φ̄5 and φ̄95 are at most ``target_width``. Round k's
φ̄ values come from :func:`analysis.design.next_phis` applied to the finished outcomes of rounds
< k of that combination — nothing else — so the sequence is a function of the campaign, its seed
and those outcomes: the store's records *are* the state. A trial's identity (and so its seed) is
derived from (combination, round, slot, φ̄); a killed run recomputes the same rounds from the
records and resumes, and no worker count or executor can change them.

A failed trial counts against the budget but gives no outcome. A round is complete when every
one of its trials has a record.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from .expand import PlannedTrial, Point, canonical_json, identity_payload, points, trial_seed
from .spec import CampaignSpec, allowed_phis
from .store import CorruptRecord, Store

#: Bootstrap resamples of the stop rule's CIs (as ``clog analyze``'s default).
STOP_N_BOOT = 1000


def adaptive_trial(spec: CampaignSpec, comb: Point, round_: int, slot: int, phi: float) -> PlannedTrial:
    """Trial ``slot`` of round ``round_`` of combination ``comb``, at φ̄ ``phi``."""
    params = dict(comb.params, phi=float(phi))
    point = Point(params=params, index=comb.index)
    index = round_ * spec.sampling.batch + slot    # the trial's number within its combination
    payload = identity_payload(spec, point, index)
    payload["sampling"] = {"round": round_, "slot": slot}
    tid = hashlib.sha256(canonical_json(payload).encode()).hexdigest()
    if spec.seeds == "point":
        key = hashlib.sha256(canonical_json({"model": spec.model, "point": params, "trial": index,
                                             "sampling": payload["sampling"]}).encode()).hexdigest()
    else:
        key = tid
    return PlannedTrial(point=point, trial=index, trial_id=tid, seed=trial_seed(spec.seed, key))


@dataclass
class Round:
    index: int
    rule: str                      # which rule of analysis.design chose the φ̄
    trials: list[PlannedTrial]

    @property
    def phis(self) -> list[float]:
        return [t.point.params["phi"] for t in self.trials]


@dataclass
class CombinationState:
    """What the store says about one combination: its rounds so far and where it stands."""

    comb: Point
    rounds: list[Round] = field(default_factory=list)
    records: dict = field(default_factory=dict)        # trial_id -> record (finished trials)
    stopped: str = ""            # "", "budget" or "target"
    fit: dict | None = None      # fit of the finished trials after the last complete round

    @property
    def complete_rounds(self) -> int:
        return sum(all(t.trial_id in self.records for t in r.trials) for r in self.rounds)

    def pending(self) -> list[PlannedTrial]:
        """Trials of the current (incomplete) round without a record."""
        if self.stopped or not self.rounds:
            return []
        return [t for t in self.rounds[-1].trials if t.trial_id not in self.records]

    def planned(self) -> list[PlannedTrial]:
        return [t for r in self.rounds for t in r.trials]

    def outcomes(self) -> tuple[np.ndarray, np.ndarray]:
        done = [(t.point.params["phi"], bool(self.records[t.trial_id].get("clogged", False)))
                for t in self.planned() if self.records.get(t.trial_id, {}).get("status") == "done"]
        x = np.array([d[0] for d in done], float)
        y = np.array([d[1] for d in done], bool)
        return x, y


class RecordLookup:
    """Reads trial records from a store once each; a corrupt one is moved aside (``move=True``,
    the runner) or only noted (``move=False``, read-only status) and its trial counts as not run."""

    def __init__(self, store: Store, move: bool = True):
        self.store, self.move = store, move
        self.present = ({p.stem for p in store.trials_dir.glob("*.json")}
                        if store.trials_dir.exists() else set())
        self.cache: dict = {}
        self.corrupt: list = []

    def add(self, trial_id: str, record: dict) -> None:
        self.present.add(trial_id)
        self.cache[trial_id] = record

    def __call__(self, trial_id: str) -> dict | None:
        if trial_id in self.cache:
            return self.cache[trial_id]
        if trial_id not in self.present:
            return None
        try:
            rec = self.store.read_record(trial_id)
        except CorruptRecord as exc:
            path = exc.path
            if self.move:
                path = exc.path.with_suffix(".corrupt")
                exc.path.replace(path)
            self.corrupt.append(str(path))
            self.present.discard(trial_id)
            return None
        self.cache[trial_id] = rec
        return rec


def _fit(spec: CampaignSpec, comb: Point, x, y, round_: int, n_boot: int = STOP_N_BOOT) -> dict:
    from analysis.fit import fit_combination
    u, inv = np.unique(x, return_inverse=True)
    s = np.bincount(inv, weights=y.astype(float), minlength=u.size)
    m = np.bincount(inv, minlength=u.size).astype(float)
    rng = np.random.default_rng([spec.seed, *comb.index, round_])
    return fit_combination(u, s, m, (0.05, 0.95), n_boot=n_boot, seed=rng)


def ci_widths(fit: dict | None) -> tuple[float, float]:
    """The 95 % CI widths of φ̄5 and φ̄95 (inf when an end is open, NaN without a fit)."""
    if fit is None:
        return (np.nan, np.nan)
    w = np.asarray(fit["hi"], float) - np.asarray(fit["lo"], float)
    return float(w[0]), float(w[1])


def combination_state(spec: CampaignSpec, comb: Point, lookup) -> CombinationState:
    """Replay the rounds of ``comb`` from its records (``lookup(trial_id) -> record | None``)."""
    from analysis.design import next_phis
    sm = spec.sampling
    allowed = np.asarray(allowed_phis(spec))
    st = CombinationState(comb=comb)
    x = np.zeros(0)
    y = np.zeros(0, bool)
    used = 0
    while True:
        if used >= sm.budget:
            st.stopped = "budget"
            break
        k = len(st.rounds)
        phis, rule = next_phis(allowed, x, y, min(sm.batch, sm.budget - used))
        rnd = Round(index=k, rule=rule,
                    trials=[adaptive_trial(spec, comb, k, j, p) for j, p in enumerate(phis)])
        st.rounds.append(rnd)
        used += len(rnd.trials)
        for t in rnd.trials:
            rec = lookup(t.trial_id)
            if rec is not None:
                st.records[t.trial_id] = rec
        if any(t.trial_id not in st.records for t in rnd.trials):
            break                       # the current round: still running
        x, y = st.outcomes()
        if sm.target_width is not None and x.size:
            st.fit = _fit(spec, comb, x, y, k)
            w5, w95 = ci_widths(st.fit)
            if w5 <= sm.target_width and w95 <= sm.target_width:
                st.stopped = "target"
                break
    return st


def campaign_states(spec: CampaignSpec, lookup) -> list[CombinationState]:
    return [combination_state(spec, c, lookup) for c in points(spec)]
