"""The campaign store: a directory per campaign, durable per-trial records, claims and the dataset.

Layout of ``runs/<name>/``::

    campaign.yaml      the campaign file as given (copied in when the store is created)
    campaign.sha256    its hash; a run with a different campaign (comments and layout aside) is refused (or --force-new)
    trials/<id>.json   one record per finished trial, written atomically (temp, fsync, rename)
    claims/<id>.claim  a trial a worker is running now (O_EXCL create by the worker; the runner's
                       token, pid and host, and the worker's pid and host inside)
    checkpoints/       in-trial checkpoints of long trials
    dataset.nc         written by ``collect``

A record carries the sha256 of its own payload, so a truncated or corrupted file is detected,
reported and rerun instead of used.
"""
from __future__ import annotations

import difflib
import json
import os
import socket
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

from .errors import CampaignError
from .spec import text_hash

RECORD_VERSION = 1


def default_store(name: str) -> Path:
    return Path("runs") / name


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically and durably (temp file, fsync, rename, fsync dir)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{time.monotonic_ns()}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


@dataclass
class Store:
    root: Path

    @property
    def trials_dir(self) -> Path:
        return self.root / "trials"

    @property
    def claims_dir(self) -> Path:
        return self.root / "claims"

    @property
    def checkpoints_dir(self) -> Path:
        return self.root / "checkpoints"

    @property
    def campaign_file(self) -> Path:
        return self.root / "campaign.yaml"

    def exists(self) -> bool:
        return (self.root / "campaign.sha256").is_file()

    # -- creation and the campaign check ---------------------------------------------------
    def check_campaign(self, text: str, force_new: bool = False) -> str:
        """Compare ``text`` with the store's campaign. Returns 'new', 'same' or 'replace'.

        A text that differs from the store's only in comments, blank lines or layout (the same
        YAML document) is the same campaign; the store keeps the text it was created with.
        Raises CampaignError naming the first difference unless ``force_new``. Writes nothing.
        """
        if not self.exists():
            if not (self.root.exists() and any(self.root.iterdir())):
                return "new"
            # non-empty: either not a store, or another runner's store renamed into place
            # between the two looks (the rename is atomic, so a second look tells them apart)
            if not self.exists():
                raise CampaignError("--store", f"{self.root} exists and is not a campaign store")
        old_hash = (self.root / "campaign.sha256").read_text().split()[0]
        if old_hash == text_hash(text):
            return "same"
        old_text = self.campaign_file.read_text(encoding="utf-8")
        if _same_document(old_text, text):
            return "same"
        if force_new:
            return "replace"
        old = old_text.splitlines()
        diff = [line for line in difflib.unified_diff(old, text.splitlines(), lineterm="", n=0)
                if line[:1] in "+-" and not line.startswith(("+++", "---"))]
        first = "; ".join(diff[:2]) if diff else "whitespace/ordering"
        raise CampaignError("--store", f"{self.root} holds a different campaign (differs: {first}); "
                            "use a new --store or --force-new to start over")

    def create(self, text: str, mode: str) -> None:
        """Create (or, with mode 'replace', reset) the store and copy the campaign in.

        A new store is built in a temporary sibling directory and renamed into place, so two
        runners starting at once cannot see a half-made store; the loser of the race checks the
        winner's campaign instead.
        """
        import shutil
        if mode == "replace":
            for sub in ("trials", "claims", "checkpoints"):
                shutil.rmtree(self.root / sub, ignore_errors=True)
            for f in ("dataset.nc", "fits.nc", "fits.csv"):
                (self.root / f).unlink(missing_ok=True)
        if mode == "new":
            self.root.parent.mkdir(parents=True, exist_ok=True)
            tmp = self.root.parent / f".{self.root.name}.{os.getpid()}.{time.monotonic_ns()}.tmp"
            tmp.mkdir()
            for sub in ("trials", "claims", "checkpoints"):
                (tmp / sub).mkdir()
            atomic_write(tmp / "campaign.yaml", text.encode("utf-8"))
            atomic_write(tmp / "campaign.sha256", (text_hash(text) + "\n").encode())
            try:
                os.rename(tmp, self.root)
            except OSError:
                shutil.rmtree(tmp, ignore_errors=True)
                if self.check_campaign(text) != "same":  # raises if it differs
                    raise CampaignError("--store", f"{self.root} could not be created")
            _fsync_dir(self.root.parent)
            return
        for sub in (self.trials_dir, self.claims_dir, self.checkpoints_dir):
            sub.mkdir(parents=True, exist_ok=True)
        if mode == "replace":
            atomic_write(self.campaign_file, text.encode("utf-8"))
            atomic_write(self.root / "campaign.sha256", (text_hash(text) + "\n").encode())

    def campaign_text(self) -> str:
        if not self.exists():
            raise CampaignError("DIR", f"{self.root} is not a campaign store (no campaign.sha256)")
        return self.campaign_file.read_text(encoding="utf-8")

    # -- records ---------------------------------------------------------------------------
    def record_path(self, trial_id: str) -> Path:
        return self.trials_dir / f"{trial_id}.json"

    def retire_failed(self, trial_id: str) -> Path:
        """Move a failed trial's record aside (``trials/<id>.failed-<k>``, k = 1, 2, …: every
        failed attempt kept) so the trial runs again (``clog run --retry-failed``)."""
        k = 1 + sum(1 for _ in self.trials_dir.glob(f"{trial_id}.failed-*"))
        dest = self.trials_dir / f"{trial_id}.failed-{k}"
        os.replace(self.record_path(trial_id), dest)
        return dest

    def write_record(self, trial_id: str, record: dict) -> None:
        payload = json.dumps(record, sort_keys=True, allow_nan=True)
        body = {"version": RECORD_VERSION, "trial_id": trial_id, "payload": payload,
                "sha256": text_hash(payload)}
        atomic_write(self.record_path(trial_id), json.dumps(body).encode("utf-8"))

    def read_record(self, trial_id: str) -> dict | None:
        """The trial's record, None if absent. A corrupt record raises CorruptRecord."""
        path = self.record_path(trial_id)
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            return None
        try:
            body = json.loads(raw)
            ok = (body.get("trial_id") == trial_id and body.get("version") == RECORD_VERSION
                  and text_hash(body["payload"]) == body["sha256"])
            if ok:
                return json.loads(body["payload"])
        except (ValueError, KeyError, TypeError, AttributeError):
            pass
        raise CorruptRecord(path)

    def finished(self, trial_ids, on_corrupt=None) -> dict[str, dict]:
        """Records of the finished trials among ``trial_ids``; corrupt ones are moved aside."""
        out = {}
        present = {p.stem for p in self.trials_dir.glob("*.json")} if self.trials_dir.exists() else set()
        for tid in trial_ids:
            if tid not in present:
                continue
            try:
                rec = self.read_record(tid)
            except CorruptRecord as exc:
                bad = exc.path.with_suffix(".corrupt")
                os.replace(exc.path, bad)
                if on_corrupt:
                    on_corrupt(tid, bad)
                continue
            if rec is not None:
                out[tid] = rec
        return out

    # -- claims: no trial runs twice, even with two runners on one store ----------------------
    # A claim is made by the worker when it starts the trial (so `clog status` shows what really
    # runs and a second runner takes the queued trials) and released by the runner (driver) once
    # it has written the record. ``pid``/``host`` name that driver, the process that owes the
    # record: the claim is stale when it is gone. ``worker_pid``/``worker_host`` say who runs it.
    def claim(self, trial_id: str, owner: dict | None = None) -> bool:
        """Claim ``trial_id`` for ``owner`` (a :func:`runner_identity`; default this process).

        False if a live claim of another runner or the trial's record exists. A claim of the same
        runner is taken over: the executor re-runs a trial whose worker was lost (a cancelled
        batch job), and that runner submits each trial once."""
        owner = owner or runner_identity()
        path = self.claims_dir / f"{trial_id}.claim"
        info = json.dumps(dict(owner, worker_pid=os.getpid(), worker_host=socket.gethostname(),
                               time=time.time())).encode()
        for _ in range(2):
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                held = _read_claim(path)
                if held is not None and held.get("runner") == owner["runner"]:
                    atomic_write(path, info)
                elif self._stale(path):
                    try:
                        path.unlink()
                    except FileNotFoundError:
                        pass
                    continue
                else:
                    return False
            else:
                with os.fdopen(fd, "wb") as fh:
                    fh.write(info)
                    fh.flush()
                    os.fsync(fh.fileno())
            # a record written by another runner between our scan and this claim: not ours to run
            if self.record_path(trial_id).exists():
                self.release(trial_id, owner)
                return False
            return True
        return False

    def taken(self, trial_id: str, owner: dict) -> bool:
        """Recorded, or claimed by a live runner other than ``owner`` (a runner's pre-check)."""
        if self.record_path(trial_id).exists():
            return True
        path = self.claims_dir / f"{trial_id}.claim"
        held = _read_claim(path)
        if held is None:
            return path.exists() and not self._stale(path)
        return held.get("runner") != owner["runner"] and not self._stale(path)

    def release(self, trial_id: str, owner: dict | None = None) -> None:
        """Remove the claim; with ``owner``, only if that runner holds it."""
        path = self.claims_dir / f"{trial_id}.claim"
        if owner is not None:
            held = _read_claim(path)
            if held is None or held.get("runner") != owner["runner"]:
                return
        path.unlink(missing_ok=True)

    def _own_claims(self, owner: dict) -> list[Path]:
        if not self.claims_dir.exists():
            return []
        return [p for p in self.claims_dir.glob("*.claim")
                if (_read_claim(p) or {}).get("runner") == owner["runner"]]

    def release_all(self, owner: dict) -> None:
        """Remove every claim ``owner`` holds (a runner that stops)."""
        for p in self._own_claims(owner):
            p.unlink(missing_ok=True)

    def refresh_claims(self, owner: dict) -> None:
        """Touch ``owner``'s claims: the heartbeat that runners on other hosts read (CLAIM_TTL_S)."""
        for p in self._own_claims(owner):
            try:
                os.utime(p)
            except FileNotFoundError:
                pass

    @staticmethod
    def _stale(path: Path) -> bool:
        """A claim whose runner is gone: on this host its process has ended; on another host
        (a store on a shared filesystem) it has not been refreshed for CLAIM_TTL_S. Unreadable
        claims older than a minute too."""
        info = _read_claim(path)
        try:
            age = time.time() - path.stat().st_mtime
        except FileNotFoundError:
            return True
        if info is None:
            return age > 60
        if info.get("host") != socket.gethostname():
            return age > CLAIM_TTL_S
        pid = int(info.get("pid", -1))
        if pid == os.getpid():
            return False
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        except PermissionError:
            return False
        return _is_zombie(pid)

    def clear_stale(self) -> None:
        """Remove the claims of runners that are gone (e.g. killed between writing a record and
        releasing its claim)."""
        if self.claims_dir.exists():
            for p in self.claims_dir.glob("*.claim"):
                if self._stale(p):
                    p.unlink(missing_ok=True)

    def running(self) -> set[str]:
        if not self.claims_dir.exists():
            return set()
        return {p.stem for p in self.claims_dir.glob("*.claim") if not self._stale(p)}


#: A claim of a runner on another host that has not been refreshed for this long is abandoned
#: (its runner refreshes its claims every CLAIM_REFRESH_S while it lives).
CLAIM_TTL_S = 600.0
CLAIM_REFRESH_S = 60.0


def runner_identity() -> dict:
    """Who owes a claimed trial's record: a unique runner token and its process and host."""
    return {"runner": uuid.uuid4().hex, "pid": os.getpid(), "host": socket.gethostname()}


def _read_claim(path: Path) -> dict | None:
    try:
        info = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    return info if isinstance(info, dict) else None


def _is_zombie(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] == "Z"
    except (OSError, IndexError):
        return False


class CorruptRecord(Exception):
    def __init__(self, path: Path):
        self.path = path
        super().__init__(f"corrupt or partial trial record {path}")


def open_store(dir_):
    """(spec, campaign text, Store) of the store at ``dir_``: its own copy of the campaign,
    validated; a one-line CampaignError when ``dir_`` is not a store."""
    from .spec import parse_campaign
    store = Store(Path(dir_))
    text = store.campaign_text()
    return parse_campaign(text, source=str(store.campaign_file)), text, store


def _same_document(a: str, b: str) -> bool:
    """Whether two campaign texts are the same YAML document (comments and layout aside)."""
    import yaml
    try:
        return yaml.safe_load(a) == yaml.safe_load(b)
    except yaml.YAMLError:
        return False
