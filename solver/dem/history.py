"""Tangential-history slots (layout in :mod:`solver.dem.state`): an evaluation reads each
contact's spring ξ from the slots of the last evaluation and writes the contacts it finds into a
fresh :class:`~solver.dem.kernel_args.History`, which then replaces the old slots — a contact
that has ended loses its spring."""
from __future__ import annotations

import numpy as np
from numba import njit

from .kernel_args import History, kernel
from .state import EMPTY


@njit(cache=True)
def new_history(hist_partner, hist_xi):
    """Empty slots of the shape of ``hist_partner`` / ``hist_xi``."""
    return History(np.full(hist_partner.shape, EMPTY, np.int64), np.zeros(hist_xi.shape),
                   np.zeros(hist_partner.shape[0], np.int64))


@kernel
def lookup(hist_partner, hist_xi, i, code, xi):
    """Copy particle i's spring with partner ``code`` into ``xi`` (zero for a new contact)."""
    for k in range(hist_partner.shape[1]):
        if hist_partner[i, k] == code:
            xi[0] = hist_xi[i, k, 0]
            xi[1] = hist_xi[i, k, 1]
            xi[2] = hist_xi[i, k, 2]
            return
    xi[0] = 0.0
    xi[1] = 0.0
    xi[2] = 0.0


@kernel
def store(new, i, code, xi):
    """Append particle i's contact with partner ``code`` and spring ``xi`` to ``new``."""
    k = new.count[i]
    if k >= new.partner.shape[1]:
        raise ValueError("DEM: more simultaneous contacts on one particle than history slots")
    new.partner[i, k] = code
    new.xi[i, k, 0] = xi[0]
    new.xi[i, k, 1] = xi[1]
    new.xi[i, k, 2] = xi[2]
    new.count[i] = k + 1


@njit(cache=True)
def replace(hist_partner, hist_xi, new):
    """The slots of this evaluation replace those of the last."""
    hist_partner[:, :] = new.partner
    hist_xi[:, :, :] = new.xi
