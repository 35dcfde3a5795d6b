"""Trial-state ↔ bytes: bit-exact round trip, Generator continuation, corruption refused."""
import math

import numpy as np
import pytest

from solver.trial.checkpoint import CheckpointError, dumps, loads
from solver.trial.injection import InjectionRegion, inject


def _same_array(a, b):
    return (type(a) is type(b) and a.dtype == b.dtype and a.shape == b.shape
            and a.flags.f_contiguous == b.flags.f_contiguous and a.tobytes() == b.tobytes())


def _tree_equal(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_tree_equal(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray):
        return _same_array(a, b)
    return type(a) is type(b) and a == b


def _state():
    rng = np.random.default_rng(2024)
    f = rng.standard_normal((5, 3))
    f[0, 0], f[0, 1], f[0, 2], f[1, 0] = np.nan, np.inf, -0.0, 5e-324
    return {
        "positions": f,
        "vel32": rng.standard_normal((4, 3)).astype(np.float32),
        "fortran": np.asfortranarray(rng.standard_normal((3, 4))),
        "ids": np.arange(7, dtype=np.int64) * (2 ** 40),
        "u64": np.array([2 ** 64 - 1], dtype=np.uint64),
        "mask": rng.random(9) > 0.5,
        "cplx": np.array([1 + 2j, -0.0 - 1j]),
        "empty": np.zeros((0, 3)),
        "zero_d": np.array(3.25),
        "big_int": 2 ** 100 + 1,
        "neg_int": -17,
        "py_nan": math.nan, "py_negzero": -0.0, "py_tiny": 5e-324, "py_third": 1.0 / 3.0,
        "np_f32": np.float32(1.1), "np_i64": np.int64(-5), "np_bool": np.bool_(True),
        "flag": True, "name": "w/d = 1.8 — φ̄", "nothing": None,
        "nested": {"list": [1, 2.5, "x", [np.arange(3)]], "tuple": (1, (2, 3))},
        "rng": rng,
    }


def test_round_trip_bit_exact():
    """Every array comes back with the same dtype, shape, memory order and bytes; every scalar
    with the same type and value (NaN, −0.0, subnormals, 2**100 included)."""
    s = _state()
    r = loads(dumps(s))
    assert list(r) == list(s)
    for k, v in s.items():
        w = r[k]
        if isinstance(v, np.ndarray):
            assert _same_array(v, w), k
        elif isinstance(v, np.generic):
            assert type(w) is type(v) and np.asarray(w).tobytes() == np.asarray(v).tobytes(), k
        elif isinstance(v, float):
            assert type(w) is float and w.hex() == v.hex(), k
        elif k in ("rng", "nested"):
            continue
        else:
            assert type(w) is type(v) and w == v, k
    assert r["nested"]["list"][:3] == [1, 2.5, "x"] and _same_array(r["nested"]["list"][3][0], np.arange(3))
    assert r["nested"]["tuple"] == (1, (2, 3)) and isinstance(r["nested"]["tuple"][1], tuple)


@pytest.mark.parametrize("bitgen", ["PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64"])
def test_generator_continues_the_same_stream(bitgen):
    """A Generator saved mid-stream continues bit-identically (random, normal, integers)."""
    g = np.random.Generator(getattr(np.random, bitgen)(77))
    g.random(13)
    g.standard_normal()           # leaves a cached half-state for some generators
    h = loads(dumps({"g": g}))["g"]
    assert type(h.bit_generator) is type(g.bit_generator)
    assert _tree_equal(h.bit_generator.state, g.bit_generator.state)
    for _ in range(3):
        assert g.random(5).tobytes() == h.random(5).tobytes()
        assert g.standard_normal(4).tobytes() == h.standard_normal(4).tobytes()
        assert np.array_equal(g.integers(0, 2 ** 62, 6), h.integers(0, 2 ** 62, 6))


def test_interrupted_injection_sequence_is_identical():
    """inject → checkpoint (positions + Generator) → restore → inject gives the same second
    insertion as the uninterrupted run (the injection's reproducibility survives a restart)."""
    reg = InjectionRegion.channel(1.8, 0.1, 15.0, 20.0)
    g = np.random.default_rng(5)
    a = inject(np.zeros((0, 3)), 0.5, reg, 0.2, g).positions
    moved = a.copy()
    moved[::3, 2] += 3.0
    blob = dumps({"pos": moved, "rng": g})
    b_ref = inject(moved, 0.5, reg, 0.2, g).positions
    st = loads(blob)
    b = inject(st["pos"], 0.5, reg, 0.2, st["rng"]).positions
    assert len(b) > 0 and b.tobytes() == b_ref.tobytes()


def test_corrupted_or_foreign_bytes_refused():
    blob = dumps(_state())
    with pytest.raises(CheckpointError):
        loads(blob[: len(blob) // 2])
    bad = bytearray(blob)
    i = blob.find(b"a0.npy") + 200           # inside the first array's data
    bad[i] ^= 0xFF
    with pytest.raises(CheckpointError):
        loads(bytes(bad))
    with pytest.raises(CheckpointError):
        loads(b"not a checkpoint")
    import io
    buf = io.BytesIO()
    np.savez(buf, x=np.arange(3))
    with pytest.raises(CheckpointError):
        loads(buf.getvalue())


def test_unsupported_objects_rejected():
    with pytest.raises(TypeError):
        dumps({"o": np.array([object()], dtype=object)})
    with pytest.raises(TypeError):
        dumps({"s": {1, 2}})
    with pytest.raises(TypeError):
        dumps({1: 2})


def test_scene_identity_is_its_repr_less_late_fields_at_their_neutral_value(monkeypatch):
    """A checkpoint names its scene by Scene.identity(): a field added later, at the value that
    leaves a trial as it was, must not change it, or checkpoints written before it would not
    resume."""
    import dataclasses
    from solver.trial import scene as sc
    s = sc.Scene(w_d=1.8, phi=0.1, St=0.3, resolution=6, h_d=3.0, l_d=6.0, ridge_count=1)
    # the real table: walls came after checkpoints existed; at bounce_back it is left out
    assert "walls=" not in s.identity()
    assert "walls='subgrid'" in dataclasses.replace(s, walls="subgrid", collision="bgk").identity()
    monkeypatch.setattr(sc, "LATE_FIELDS", {})
    assert s.identity() == repr(s)
    monkeypatch.setitem(sc.LATE_FIELDS, "mapping", "linear")
    monkeypatch.setitem(sc.LATE_FIELDS, "apply_torque", True)      # not at that value: kept
    want = repr(s).replace("mapping='linear', ", "")
    assert "mapping=" not in s.identity() and s.identity() == want
    assert "apply_torque=False" in s.identity()
    other = dataclasses.replace(s, mapping="exact")
    assert "mapping='exact'" in other.identity()
