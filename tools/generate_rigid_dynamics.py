"""Generate ``etg_drake/plant/_generated_rigid.py``: M(q) and C(q, q̇)q̇ − τ_g(q) of the rigid model.

Development-time only (needs sympy: ``pip install -e .[codegen]``).  Run

    python tools/generate_rigid_dynamics.py                 # rewrite the module
    python tools/generate_rigid_dynamics.py --check         # exit 1 if the model changed since
    python tools/generate_rigid_dynamics.py --check --full  # also regenerate and compare the text

The expressions come from Drake itself: the controller's rigid
MultibodyPlant (:class:`etg_drake.plant.rigid_model.RigidModel` for the
default RobotParams and nominal PlantParams) converted with
``MultibodyPlant.ToSymbolic()``, evaluated at symbolic (q, q̇) with
``CalcMassMatrix``, ``CalcBiasTerm`` and ``CalcGravityGeneralizedForces``,
converted to sympy (``pydrake.symbolic.to_sympy``) and reduced by
common-subexpression elimination (about 1,900 operations in all).  The
generated function writes M (paper order, symmetric) and C q̇ − τ_g into
caller-supplied arrays, so numba compiles it to one call; nothing else is in
the module: the wheel friction, N(q) and P M, P c are the plain functions of
:mod:`etg_drake.plant.friction`, :mod:`etg_drake.model.constraints` and
:mod:`etg_drake.model.dynamic_model` (see :mod:`etg_drake.plant.rigid_model`).

The constants (masses, inertias, offsets) are those of the default model; the
module records a fingerprint of the model (the rendered SDFormat text and
the planar joint's height), and ``RigidModel`` uses the generated code only
when its own fingerprint matches, otherwise Drake's MultibodyPlant.  The
``--check`` (what the tests run, in a second) compares the fingerprint, and
checks that the module is exactly :func:`render`'s template around lines of
the generated form (CSE temporaries, entries of M and c), so nothing written
by hand can sit in it; ``--check --full`` regenerates and compares the text
(sympy's CSE depends on hash order, so the tool runs with PYTHONHASHSEED=0
and the text is reproducible; the printed expressions may still differ
between Drake or sympy versions while meaning the same).  The tests compare
the generated values with the MultibodyPlant at random states.
"""

from __future__ import annotations

import argparse
import ast
import os
import re
import subprocess
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "etg_drake" / "plant" / "_generated_rigid.py"

Q_NAMES = ("x_c", "y_c", "th", "p1", "p2", "a1", "a2", "a3", "a4")
V_NAMES = ("xd", "yd", "thd", "p1d", "p2d", "a1d", "a2d", "a3d", "a4d")


def build() -> str:
    import sympy as sp
    from pydrake.symbolic import Variable, to_sympy
    from sympy.printing.pycode import PythonCodePrinter

    from etg_drake.plant.rigid_model import RigidModel, model_fingerprint

    class Printer(PythonCodePrinter):
        def _print_Pow(self, expr, rational=False):  # type: ignore[no-untyped-def]
            base, exp = expr.as_base_exp()
            b = self.parenthesize(base, 100)
            if exp.is_Integer and 1 < exp <= 4:
                return "(" + "*".join([b] * int(exp)) + ")"
            return super()._print_Pow(expr, rational=rational)

    printer = Printer({"fully_qualified_modules": False, "standard": "python3"})
    model = RigidModel()
    plant = model.plant.ToSymbolic()
    ctx = plant.CreateDefaultContext()
    n = len(Q_NAMES)
    q_vars = [Variable(name) for name in Q_NAMES]
    v_vars = [Variable(name) for name in V_NAMES]
    # Drake's coordinate perm[i] is the paper's coordinate i
    q_drake = [None] * n
    v_drake = [None] * n
    for i, j in enumerate(model.perm.tolist()):
        q_drake[j] = q_vars[i]
        v_drake[j] = v_vars[i]
    plant.SetPositions(ctx, q_drake)
    plant.SetVelocities(ctx, v_drake)
    m = plant.CalcMassMatrix(ctx)
    bias = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
    perm = model.perm.tolist()
    upper = [(i, j) for i in range(n) for j in range(i, n)]
    exprs = [to_sympy(m[perm[i], perm[j]]) for i, j in upper] + [to_sympy(bias[perm[i]]) for i in range(n)]
    # to_sympy names a variable "_<name>": give the symbols back their plain names
    names = set(Q_NAMES) | set(V_NAMES)
    free = set().union(*(e.free_symbols for e in exprs))
    rename = {sym: sp.Symbol(str(sym).removeprefix("_"), real=True) for sym in free}
    unknown = {str(new) for new in rename.values()} - names
    if unknown:
        raise RuntimeError(f"unexpected symbols in the rigid model: {sorted(unknown)}")
    exprs = [e.xreplace(rename) for e in exprs]
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    body = [f"    {s} = {printer.doprint(e)}" for s, e in repl]
    for (i, j), e in zip(upper, reduced[: len(upper)], strict=True):
        text = printer.doprint(e)
        body.append(f"    m[{i}, {j}] = {text}" if i == j else f"    m[{i}, {j}] = m[{j}, {i}] = {text}")
    for i, e in enumerate(reduced[len(upper) :]):
        body.append(f"    c[{i}] = {printer.doprint(e)}")
    ops = sum(sp.count_ops(e) for _, e in repl) + sum(sp.count_ops(e) for e in reduced)
    return render(model_fingerprint(model.robot, model.params), ops, body)


def render(fingerprint: str, ops: int, body: list[str]) -> str:
    """The module's text around the generated ``body`` lines: everything in it but them is this template."""
    unpack = [f"    {', '.join(Q_NAMES)} = q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8]"]
    unpack.append(f"    {', '.join(V_NAMES)} = v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]")
    text = "\n".join(
        [
            "# Generated by tools/generate_rigid_dynamics.py -- do not edit by hand.",
            '"""M(q) and C(q, q̇)q̇ − τ_g(q) of the default rigid model (tools/generate_rigid_dynamics.py)."""',
            "# ruff: noqa",
            "from math import cos, sin",
            "",
            f'MODEL_FINGERPRINT = "{fingerprint}"',
            f"N_OPERATIONS = {ops}",
            "",
            "",
            "def rigid_dynamics_into(q, v, m, c):  # type: ignore[no-untyped-def]",
            '    """M(q) (9×9, symmetric) into ``m`` and C(q, q̇) q̇ − τ_g(q) (9) into ``c``, paper order."""',
            *unpack,
            *body,
            "",
        ]
    )
    ast.parse(text)
    return text


_BODY_LINE = re.compile(r"    (x\d+|m\[\d, \d\]( = m\[\d, \d\])?|c\[\d\]) = [^=]+$")
"""A line the generator writes: a CSE temporary, an entry of M (and its mirror) or of c."""


def rerendered(text: str) -> str:
    """``text`` rendered again from its own fingerprint, count and generated lines: equal to ``text``
    exactly when nothing but expressions was written between the template's lines (no hand-written code)."""
    lines = text.splitlines()
    fingerprint = re.search(r'^MODEL_FINGERPRINT = "(\w+)"$', text, re.M)
    ops = re.search(r"^N_OPERATIONS = (\d+)$", text, re.M)
    if fingerprint is None or ops is None:
        return ""
    body = [line for line in lines if _BODY_LINE.fullmatch(line)]
    return render(fingerprint.group(1), int(ops.group(1)), body)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 if the module is not the template around generated lines, or the model changed",
    )
    parser.add_argument(
        "--full", action="store_true", help="with --check: regenerate (about 30 s) and compare the text"
    )
    args = parser.parse_args(argv)
    if (not args.check or args.full) and os.environ.get("PYTHONHASHSEED") != "0":
        # sympy's CSE orders terms by hash: a fixed seed makes the output reproducible
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        return subprocess.run([sys.executable, __file__, *sys.argv[1:]], env=env, check=False).returncode
    if args.check:
        from etg_drake.plant.rigid_model import RigidModel, model_fingerprint

        model = RigidModel()
        text = OUT.read_text()
        if rerendered(text) != text:
            print(f"{OUT} holds more than generated expressions: regenerate it", file=sys.stderr)
            return 1
        if f'MODEL_FINGERPRINT = "{model_fingerprint(model.robot, model.params)}"' not in text:
            print(f"{OUT} is stale: run python tools/generate_rigid_dynamics.py", file=sys.stderr)
            return 1
        if args.full and build() != text:
            print(f"{OUT} differs from a regeneration: run tools/generate_rigid_dynamics.py", file=sys.stderr)
            return 1
        print(f"{OUT} matches the default model" + (" and a regeneration" if args.full else ""))
        return 0
    text = build()
    OUT.write_text(text)
    print(f"wrote {OUT} ({len(text.splitlines())} lines)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
