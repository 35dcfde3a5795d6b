"""``synthetic-logistic``: a statistical model of clogging, for planning and testing. Not physics.

P(clog) = 1/(1 + exp(−(φ̄ − φ̄50)/s)). The clog distance D̄ is drawn exponentially (a Poisson
process in D̄) with rate λ = −ln(1 − P)/D̄_stop, so the probability of clogging before the stop
distance is exactly P; time follows as t = D̄ d/⟨v⟩. Every dataset made with it is labelled
``synthetic``.
"""
from __future__ import annotations

import math
import time

import numpy as np

from solver.trial.derive import mean_velocity_from_stokes, mean_velocity_from_gradient

NAME = "synthetic-logistic"
FIDELITY = "synthetic"
N_SAMPLES = 50


def _value(v, params) -> float:
    if isinstance(v, (int, float)):
        return float(v)
    return float(np.interp(params[v.by], v.x, v.y))


def probability(spec, params: dict) -> float:
    s = spec.synthetic
    phi50, width = _value(s.phi50, params), _value(s.width, params)
    return 1.0 / (1.0 + math.exp(-(params["phi"] - phi50) / width))


def _v_mean(spec, params) -> float:
    sc = spec.scene
    d = params.get("d", sc.d)
    if "G" in params:
        return mean_velocity_from_gradient(params["G"], params["w_d"] * d, sc.rho_f, sc.nu)
    return mean_velocity_from_stokes(params["St"], sc.nu, sc.density_ratio, d)


def derive(spec, params: dict) -> dict:
    s = spec.synthetic
    return {"P_true": probability(spec, params), "phi50_true": _value(s.phi50, params),
            "width_true": _value(s.width, params), "v_mean_si": _v_mean(spec, params)}


def run(spec, params: dict, seed: int, checkpoint=None) -> dict:
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    P = probability(spec, params)
    D_stop = spec.scene.stop_D
    d = params.get("d", spec.scene.d)
    v = _v_mean(spec, params)
    if P >= 1.0:
        D_clog = 0.0
    elif P <= 0.0:
        D_clog = math.inf
    else:
        lam = -math.log1p(-P) / D_stop
        D_clog = rng.exponential(1.0 / lam)
    clogged = D_clog < D_stop
    D_end = D_clog if clogged else D_stop
    # Time series: exits as a Poisson process in D̄ (rate ∝ φ̄) that stops at the clog.
    D = np.linspace(0.0, D_end, N_SAMPLES)
    rate = 5.0 * params["phi"] / 0.1
    exits = np.cumsum(rng.poisson(rate * np.diff(D, prepend=0.0)))
    vel = np.full(N_SAMPLES, v)
    if clogged:
        vel[-1] = 0.0
    if spec.synthetic.cost_seconds > 0:
        time.sleep(spec.synthetic.cost_seconds)
    return {
        "status": "done", "clogged": bool(clogged), "failure_reason": "",
        "D_clog": float(D_clog) if clogged else math.nan,
        "t_clog": float(D_clog * d / v) if clogged else math.nan,
        "D_end": float(D_end), "t_end": float(D_end * d / v),
        "phi_achieved": float(params["phi"]), "n_sub": 0,
        "series": {"D": D.tolist(), "t": (D * d / v).tolist(), "exits": exits.astype(float).tolist(),
                   "v": vel.tolist()},
        "wall_time": time.perf_counter() - t0,
        "provenance": {"model": NAME, "note": "synthetic statistical model, not a simulation"},
    }


def cost_seconds(spec, params: dict, derived: dict) -> float:
    """Configured wall time of one synthetic trial (``synthetic.cost_seconds``)."""
    return float(spec.synthetic.cost_seconds)
