"""``clog run --executor dask --slurm JSON``: the options of the SLURM worker jobs, checked before
anything is submitted, and the dask-jobqueue cluster made from them.

The JSON keys are dask-jobqueue's ``SLURMCluster`` arguments (same names, same meaning) plus
``jobs`` and ``scheduler_host``. An unknown key or a wrong type is a one-line error naming the key.
The Dask scheduler that the cluster starts in the driver listens only at ``scheduler_host`` (or
the address of ``interface``; default this host's name, which the compute nodes must reach),
and serves no dashboard.
"""
from __future__ import annotations

import json
import socket
import time

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import CampaignError

#: How often the driver asks the cluster to bring the job count back to ``jobs`` (a job that was
#: cancelled or reached its walltime is replaced).
RESCALE_S = 5.0


class SlurmOptions(BaseModel):
    """One SLURM job per ``jobs``; each runs ``processes`` Dask workers on ``cores`` cores."""

    model_config = ConfigDict(extra="forbid", strict=True)

    jobs: int = Field(1, ge=1, description="SLURM jobs (each a batch allocation of workers)")
    queue: str | None = Field(None, description="partition (#SBATCH -p)")
    account: str | None = Field(None, description="account (#SBATCH -A)")
    cores: int = Field(1, ge=1, description="cores per job")
    processes: int = Field(1, ge=1, description="Dask worker processes per job (one trial each)")
    memory: str = Field("2GB", description="memory per job, e.g. '16GB'")
    walltime: str | None = Field(None, pattern=r"^(\d+-)?\d{1,3}(:\d{2}){0,2}$",
                                 description="time limit per job, e.g. '04:00:00'")
    job_extra_directives: list[str] = Field(default_factory=list,
                                            description="extra #SBATCH lines, e.g. ['--qos=long']")
    job_script_prologue: list[str] = Field(default_factory=list,
                                           description="shell lines run before the worker starts")
    interface: str | None = Field(None, description="network interface of workers and scheduler")
    scheduler_host: str | None = Field(None, description="address the scheduler listens at")
    local_directory: str | None = Field(None, description="worker scratch directory")
    log_directory: str | None = Field(None, description="where the jobs' stdout/stderr go")
    python: str | None = Field(None, description="the workers' Python (default: the driver's)")


def parse_slurm_json(text: str) -> SlurmOptions:
    """The ``--slurm`` JSON as checked options; a CampaignError naming the key otherwise."""
    try:
        raw = json.loads(text)
    except ValueError as exc:
        raise CampaignError("--slurm", f"not valid JSON ({exc})") from None
    if not isinstance(raw, dict):
        raise CampaignError("--slurm", "must be a JSON object, e.g. "
                            '\'{"jobs": 2, "cores": 4, "memory": "8GB", "walltime": "01:00:00"}\'')
    try:
        return SlurmOptions(**raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(x) for x in err["loc"]) or "--slurm"
        if err["type"] == "extra_forbidden":
            allowed = ", ".join(SlurmOptions.model_fields)
            raise CampaignError(f"--slurm.{key}", f"unknown key; allowed: {allowed}") from None
        raise CampaignError(f"--slurm.{key}", f"{err['msg']} (got {err.get('input')!r})") from None


def scheduler_address(opts: SlurmOptions) -> dict:
    """The scheduler's listening options: one address, no dashboard."""
    if opts.scheduler_host:
        where = {"host": opts.scheduler_host}
    elif opts.interface:
        where = {"interface": opts.interface}
    else:
        where = {"host": socket.gethostname()}
    return dict(where, dashboard_address=None)


class SlurmJobs:
    """A dask-jobqueue SLURMCluster of ``opts.jobs`` jobs, kept at that size while it runs."""

    def __init__(self, opts: SlurmOptions):
        from dask_jobqueue import SLURMCluster
        kwargs = opts.model_dump(exclude={"jobs", "scheduler_host"}, exclude_none=True)
        self.jobs = opts.jobs
        self.capacity = opts.jobs * opts.processes
        self.cluster = SLURMCluster(scheduler_options=scheduler_address(opts), **kwargs)
        self.cluster.scale(jobs=self.jobs)
        self._rescaled = time.monotonic()

    def keep_alive(self) -> None:
        """Resubmit jobs that ended (scancel, walltime): their workers' trials are rescheduled."""
        if time.monotonic() - self._rescaled > RESCALE_S:
            self.cluster.scale(jobs=self.jobs)
            self._rescaled = time.monotonic()
