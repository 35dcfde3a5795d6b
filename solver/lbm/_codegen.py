"""Generator of the unrolled D3Q19 per-node functions and fused kernels.

Run ``python -m solver.lbm._codegen`` to rewrite ``equilibrium.py``, ``collision.py``,
``forcing.py``, ``psm_node.py``, ``kernels.py`` and ``kernels_sc3.py`` (the same kernels with the
SC3 PSM node). The generated files are committed; edit this
generator, not them. Unrolling by hand (19 scalar variables, each population its own 3-D array) is
what lets LLVM vectorise the inner z loop; a 4-D array or a loop over a tuple index does not.
"""
from __future__ import annotations

import os

from solver.lbm._jit import FASTMATH, JIT_OPTIONS  # noqa: F401  (one definition of the options)
from solver.lbm._codegen_node import (HEADER, UNROLL, gen_collision, gen_equilibrium,  # noqa: F401
                                      gen_forcing, gen_psm_node)
from solver.lbm._codegen_kernels import gen_kernels

HERE = os.path.dirname(os.path.abspath(__file__))

#: the per-node physics: plain functions, compiled by a backend (solver.lbm.cpu for the CPU)
PER_NODE = ("equilibrium.py", "collision.py", "forcing.py", "psm_node.py")


def render() -> dict[str, str]:
    """The generated modules, {file name in solver/lbm: source text}, as ``main`` writes them."""
    files = {
        "equilibrium.py": gen_equilibrium(),
        "collision.py": gen_collision(),
        "forcing.py": gen_forcing(),
        "psm_node.py": gen_psm_node(),
        "kernels.py": gen_kernels(),
        "kernels_sc3.py": gen_kernels("sc3"),
    }
    for name, text in files.items():
        # FMA contraction and reassociation (Numba's default forbids contracting a*b + c)
        fm = "{" + ", ".join(repr(x) for x in sorted(FASTMATH)) + "}"
        # error_model='numpy': 1/ρ gives inf instead of raising ZeroDivisionError; the raise is an
        # early loop exit that stops LLVM vectorising the z loop (measured: all-scalar code without)
        if name in PER_NODE:     # backend-neutral: no decorator (solver.lbm.cpu compiles them)
            text = text.replace("@njit(cache=True)\n", "")
            assert "njit" not in text, name
        text = text.replace("@njit(cache=True)", f"@njit(cache=True, error_model='numpy', fastmath={fm})")
        text = text.replace("@njit(cache=True, parallel=True)",
                            f"@njit(cache=True, parallel=True, error_model='numpy', fastmath={fm})")
        files[name] = text
    return files


def stale() -> list[str]:
    """Names of the committed generated files that differ from :func:`render` (or are missing)."""
    out = []
    for name, text in render().items():
        path = os.path.join(HERE, name)
        if not os.path.exists(path) or open(path, encoding="utf-8").read() != text:
            out.append(name)
    return out


def main(argv=None) -> int:
    """Write the generated files; with ``--check``, write nothing and exit 1 if any differs."""
    import sys
    args = sys.argv[1:] if argv is None else list(argv)
    if args not in ([], ["--check"]):
        print("usage: python -m solver.lbm._codegen [--check]", file=sys.stderr)
        return 2
    if args == ["--check"]:
        bad = stale()
        if bad:
            print("solver/lbm: generated files differ from solver/lbm/_codegen.py: "
                  + ", ".join(bad) + " (regenerate: python -m solver.lbm._codegen)", file=sys.stderr)
            return 1
        print("solver/lbm: generated files are up to date")
        return 0
    for name, text in render().items():
        with open(os.path.join(HERE, name), "w", encoding="utf-8") as fh:
            fh.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
