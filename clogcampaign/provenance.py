"""Provenance of results: the code version (package version plus git commit when run from a
checkout) and a one-line description of the machine, for generated pages and records."""
from __future__ import annotations

import functools
import os
import subprocess
from pathlib import Path

from . import __version__


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    root = Path(__file__).resolve().parent.parent
    try:
        rev = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty"],
                             capture_output=True, text=True, timeout=5)
        if rev.returncode == 0 and rev.stdout.strip():
            return f"{__version__}+g{rev.stdout.strip()}"
    except (OSError, subprocess.SubprocessError):
        pass
    return __version__


def commit_with_dirty(path: str = ".") -> str:
    """Short commit of the checkout, plus " + uncommitted <path> changes" when tracked files under
    ``path`` differ from it; "?" outside a git checkout."""
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, timeout=10).stdout.strip() or "?"
        if subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no",
                           "--", path], capture_output=True, text=True, timeout=10).stdout.strip():
            commit += f" + uncommitted {path} changes"
    except (OSError, subprocess.SubprocessError):
        commit = "?"
    return commit


def machine_description() -> str:
    """"<OS> <arch> <CPU model>" of this machine (the CPU model from /proc/cpuinfo where it exists)."""
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), "")
    except OSError:
        cpu = ""
    return f"{os.uname().sysname} {os.uname().machine} {cpu}".strip()
