"""``clog``: the command-line interface (click), one module per family of commands.

- :mod:`.common`   the group, the one-line user-error wrapper, store and dataset loaders;
- :mod:`.campaign` plan, run, status, collect;
- :mod:`.analysis` analyze, report;
- :mod:`.solver`   verify, trial, bench;
- :mod:`.calibrate` calibrate (the hydrodynamic-radius table).
"""
from . import analysis, calibrate, campaign, solver  # noqa: F401  (register the commands)
from .common import main

__all__ = ["main"]

if __name__ == "__main__":
    main()
