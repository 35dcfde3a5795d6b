"""Running a campaign's pending trials: local process pool (default) or a Dask cluster.

A worker claims a trial in the store when it starts it (not when the driver submits it, so
``clog status`` shows what runs and a second runner on the same store takes the queued trials);
the driver writes the record durably when the result comes back (only then does it count as
done) and releases the claim. A killed run loses only the trials in flight; a trial claimed by a
live runner is never run by another.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import sys
import signal
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from .provenance import code_version
from .expand import PlannedTrial, trials as expand_trials
from .models import get_model
from .spec import CampaignSpec, is_adaptive, parse_campaign
from .store import CLAIM_REFRESH_S, Store, runner_identity

_SPEC_CACHE: dict[str, CampaignSpec] = {}


def _spec_from_text(text: str) -> CampaignSpec:
    spec = _SPEC_CACHE.get(text)
    if spec is None:
        spec = _SPEC_CACHE[text] = parse_campaign(text)
    return spec


def execute_trial(campaign_text: str, trial_id: str, trial: int, params: dict, seed: int,
                  checkpoint: str | None = None) -> dict:
    """Run one trial (in a worker) and return its record. Never raises for a trial's own failure."""
    spec = _spec_from_text(campaign_text)
    model = get_model(spec.model)
    t0 = time.perf_counter()
    try:
        out = model.run(spec, params, seed, checkpoint=checkpoint)
    except Exception as exc:  # a crash of the trial is a failed trial with its diagnosis
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        out = {"status": "failed", "clogged": False, "failure_reason": f"exception: {last}",
               "wall_time": time.perf_counter() - t0}
    out.update({"trial_id": trial_id, "trial": trial, "params": params, "seed": int(seed),
                "model": spec.model, "code_version": code_version()})
    return out


def claim_and_execute(store_root: str, owner: dict, campaign_text: str, trial_id: str, *args) -> dict:
    """Worker side: claim the trial in the store as it starts, then run it (:func:`execute_trial`).

    Returns ``{"skipped": ...}`` without running when another runner holds the trial or has
    recorded it. The store must be on a filesystem the workers share (so are the checkpoints)."""
    store = Store(Path(store_root))
    if not store.claims_dir.is_dir():
        raise RuntimeError(f"store {store_root} is not reachable from this worker; the store must "
                           "be on a filesystem the workers share")
    if not store.claim(trial_id, owner):
        return {"trial_id": trial_id, "skipped": "claimed or recorded by another runner"}
    return execute_trial(campaign_text, trial_id, *args)


def _worker_init(threads: int) -> None:
    """Give a pool worker ``threads`` Numba threads (workers × threads = cores).

    A NUMBA_NUM_THREADS the user set is an upper bound and is left as it is; the variable is
    written only while Numba is not yet imported, because Numba refuses a changed value once its
    thread pool has started ("Cannot set NUMBA_NUM_THREADS to a different value ...")."""
    user = os.environ.get("NUMBA_NUM_THREADS")
    if user is not None:
        threads = min(threads, max(1, int(user)))
    elif "numba" not in sys.modules:
        os.environ["NUMBA_NUM_THREADS"] = str(threads)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver handles Ctrl-C
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # blocked at spawn (submit)
    try:
        import numba
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    except ImportError:
        pass


def threads_per_worker(workers: int) -> int:
    return max(1, (os.cpu_count() or 1) // max(1, workers))


@dataclass
class RunSummary:
    total: int
    done: int = 0
    failed: int = 0
    skipped_claimed: int = 0
    ran: int = 0          # trials run (finished) by this invocation
    corrupt: list = field(default_factory=list)
    interrupted: bool = False


class _LocalExecutor:
    def __init__(self, workers: int):
        self.workers = workers
        ctx = mp.get_context("spawn")
        self.pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                           initializer=_worker_init,
                                           initargs=(threads_per_worker(workers),))

    def submit(self, *args):
        """Submit a trial. The pool spawns its workers inside submit; SIGINT is blocked meanwhile,
        so a Ctrl-C from the terminal (sent to the whole process group) cannot hit a worker
        still starting up, before its initializer ignores SIGINT (that printed a "Fatal Python
        error: init_import_site" traceback per worker). A blocked Ctrl-C reaches the driver
        right after."""
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            return self.pool.submit(claim_and_execute, *args)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def keep_alive(self):
        pass

    @staticmethod
    def wait_any(futures):
        done, _ = cf.wait(futures, timeout=0.5, return_when=cf.FIRST_COMPLETED)
        return done

    def shutdown(self, kill: bool = False):
        if kill:
            for p in list(getattr(self.pool, "_processes", {}).values()):
                try:
                    p.kill()
                except Exception:
                    pass
        self.pool.shutdown(wait=not kill, cancel_futures=True)


class _DaskExecutor:
    def __init__(self, workers: int, scheduler: str | None, slurm: dict | None):
        from dask.distributed import Client, LocalCluster
        self.cluster = self.jobs = None
        if scheduler:
            self.client = Client(scheduler)
        elif slurm is not None:
            from .slurm import SlurmJobs, SlurmOptions
            self.jobs = SlurmJobs(SlurmOptions(**slurm))
            self.capacity = self.jobs.capacity
            self.cluster = self.jobs.cluster
            self.client = Client(self.cluster)
        else:
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        dashboard_address=None)
            self.client = Client(self.cluster)

    def submit(self, *args):
        return self.client.submit(claim_and_execute, *args, pure=False)

    def keep_alive(self):
        if self.jobs is not None:
            self.jobs.keep_alive()

    @staticmethod
    def wait_any(futures):
        import asyncio
        from dask.distributed import wait
        try:
            res = wait(list(futures), timeout=0.5, return_when="FIRST_COMPLETED")
        except (TimeoutError, asyncio.TimeoutError, asyncio.CancelledError):
            # nothing finished within the poll interval (distributed may surface its internal
            # timeout as a cancellation under load); a really cancelled future shows up as done
            return {f for f in futures if f.done()}
        return set(res.done)

    def shutdown(self, kill: bool = False):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def run_campaign(spec: CampaignSpec, text: str, store: Store, *, workers: int = 1,
                 executor: str = "local", scheduler: str | None = None, slurm: dict | None = None,
                 retry_failed: bool = False, progress: bool = True,
                 max_trials: int | None = None, only: dict | None = None) -> RunSummary:
    """Run every pending trial of ``spec`` into ``store`` (which must already exist).

    ``only`` ({axis: grid value}, from ``clog run --point``) restricts the run to the trials of
    the grid points with those values; the others stay pending. Identities and seeds do not
    depend on it, so the same store later resumes the rest."""
    if is_adaptive(spec):
        return _run_adaptive(spec, text, store, workers=workers, executor=executor,
                             scheduler=scheduler, slurm=slurm, progress=progress,
                             max_trials=max_trials)
    all_trials = expand_trials(spec)
    summary = RunSummary(total=len(all_trials))
    store.clear_stale()
    finished = store.finished([t.trial_id for t in all_trials],
                              on_corrupt=lambda tid, p: summary.corrupt.append(str(p)))
    all_finished = finished
    if retry_failed:
        finished = {k: v for k, v in finished.items() if v.get("status") != "failed"}
    # breadth-first: trial 0 of every point, then trial 1, ... so a partial store covers the
    # whole grid evenly (identity and seeds do not depend on the order)
    pending = sorted((t for t in all_trials if t.trial_id not in finished
                      and all(t.point.params.get(a) == v for a, v in (only or {}).items())),
                     key=lambda t: t.trial)
    summary.done = sum(1 for r in finished.values() if r.get("status") == "done")
    summary.failed = sum(1 for r in finished.values() if r.get("status") == "failed")
    if max_trials is not None:
        pending = pending[:max_trials]
    if not pending:
        return summary
    if retry_failed:          # the failed records of the trials about to run go aside, kept
        for t in pending:
            if t.trial_id in all_finished and all_finished[t.trial_id].get("status") == "failed":
                store.retire_failed(t.trial_id)
    return _drive(spec, text, store, summary, pending, workers=workers, executor=executor,
                  scheduler=scheduler, slurm=slurm, progress=progress)


def _run_adaptive(spec: CampaignSpec, text: str, store: Store, *, workers, executor, scheduler,
                  slurm, progress, max_trials) -> RunSummary:
    """Rounds per combination (clogcampaign.sampling): a combination's next round is planned
    from the store's records as soon as its current round has no trial left queued or running."""
    from .sampling import RecordLookup, campaign_states, combination_state
    store.clear_stale()
    lookup = RecordLookup(store)
    states = {s.comb.index: s for s in campaign_states(spec, lookup)}
    summary = RunSummary(total=len(states) * spec.sampling.budget)
    summary.corrupt = lookup.corrupt
    for s in states.values():
        for rec in s.records.values():
            if rec.get("status") == "done":
                summary.done += 1
            elif rec.get("status") == "failed":
                summary.failed += 1
    pending = [t for s in states.values() for t in s.pending()]
    left = [max_trials if max_trials is not None else None]

    def _cap(trials):
        if left[0] is None:
            return trials
        trials = trials[:left[0]]
        left[0] -= len(trials)
        return trials

    def next_round(t: PlannedTrial, rec: dict | None, active) -> list:
        """After trial ``t`` is recorded: the next round of its combination once nothing of the
        current one is queued or running."""
        if rec is not None:
            lookup.add(t.trial_id, rec)
        comb = t.point.index
        if any(q.point.index == comb for q in active):
            return []
        states[comb] = combination_state(spec, states[comb].comb, lookup)
        return _cap(states[comb].pending())

    def _total():
        """Trials the campaign will have run: a stopped combination's planned ones, the budget
        of the others."""
        return sum(len(s.planned()) if s.stopped else spec.sampling.budget for s in states.values())

    summary.total = _total()
    pending = _cap(pending)
    if not pending:
        return summary
    _drive(spec, text, store, summary, pending, workers=workers, executor=executor,
           scheduler=scheduler, slurm=slurm, progress=progress, on_recorded=next_round)
    summary.total = _total()
    return summary


def _drive(spec: CampaignSpec, text: str, store: Store, summary: RunSummary, pending: list, *,
           workers, executor, scheduler, slurm, progress, on_recorded=None) -> RunSummary:
    """Run ``pending`` (and whatever ``on_recorded(trial, record, active)`` adds after each
    recorded trial) through the executor, writing each record as it comes back."""
    bar = tqdm(total=summary.total, initial=summary.done + summary.failed, unit="trial",
               disable=not progress, dynamic_ncols=True, desc=spec.name)
    ex = _DaskExecutor(workers, scheduler, slurm) if executor == "dask" else _LocalExecutor(workers)
    owner = runner_identity()   # whose claims the workers write; released on any exit
    root = str(store.root.resolve())
    in_flight: dict = {}
    queue = list(pending)
    # one submitted trial per worker slot, no more: a worker claims a trial when it starts it and
    # the driver releases the claim once it has written the record, so a trial queued behind a
    # running one would be claimed by its worker before the finished one's claim is released (two
    # claims for one worker, seen as 3 claims of 2 one-worker runners under load). The worker's
    # wait for its next trial is the driver's turnaround, milliseconds against a trial's minutes.
    depth = max(1, workers, getattr(ex, "capacity", 0))
    refreshed = time.monotonic()

    def _take(fut, t):
        """Record one finished future's trial (or note it lost / taken by another runner)."""
        try:
            rec = fut.result()
        except Exception as exc:  # worker died (e.g. killed): the trial stays pending
            store.release(t.trial_id, owner)
            bar.write(f"trial {t.trial_id[:12]} lost ({type(exc).__name__}: {exc}); rerun to resume")
            return None
        if "skipped" in rec:      # another runner's worker started it first
            summary.skipped_claimed += 1
            return None
        store.write_record(t.trial_id, rec)
        summary.ran += 1
        store.release(t.trial_id, owner)
        (store.checkpoints_dir / f"{t.trial_id}.ckpt").unlink(missing_ok=True)
        if rec.get("status") == "failed":
            summary.failed += 1
        else:
            summary.done += 1
        bar.update(1)
        bar.set_postfix(failed=summary.failed, running=len(store.running()))
        return rec

    def _after(t, rec):
        if on_recorded is not None and rec is not None:
            queue.extend(on_recorded(t, rec, list(queue) + list(in_flight.values())))

    try:
        while queue or in_flight:
            while queue and len(in_flight) < depth:
                t: PlannedTrial = queue.pop(0)
                if store.taken(t.trial_id, owner):
                    summary.skipped_claimed += 1
                    continue
                ckpt = str(store.checkpoints_dir.resolve() / f"{t.trial_id}.ckpt")
                fut = ex.submit(root, owner, text, t.trial_id, t.trial, t.point.params, t.seed, ckpt)
                in_flight[fut] = t
            if not in_flight:
                break
            ex.keep_alive()
            if time.monotonic() - refreshed > CLAIM_REFRESH_S:
                store.refresh_claims(owner)
                refreshed = time.monotonic()
            for fut in ex.wait_any(set(in_flight)):
                t = in_flight.pop(fut)
                _after(t, _take(fut, t))
    except KeyboardInterrupt:
        summary.interrupted = True
        # trials that finished before the interrupt are recorded, not rerun: the "interrupted"
        # count then equals what clog status shows
        for fut in [f for f in in_flight if f.done() and not f.cancelled()]:
            _take(fut, in_flight.pop(fut))
        ex.shutdown(kill=True)
        store.release_all(owner)
        bar.close()
        return summary
    ex.shutdown()
    bar.close()
    return summary
