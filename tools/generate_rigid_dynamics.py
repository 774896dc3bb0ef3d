"""Generate ``etg_drake/plant/_generated_rigid.py``: M(q) and C(q, q̇)q̇ − τ_g(q) of the rigid model.

Development-time only (needs sympy: ``pip install -e .[codegen]``).  Run

    python tools/generate_rigid_dynamics.py            # rewrite the module
    python tools/generate_rigid_dynamics.py --check    # exit 1 if the model changed since

The expressions come from Drake itself: the controller's rigid
MultibodyPlant (:class:`etg_drake.plant.rigid_model.RigidModel` for the
default RobotParams and nominal PlantParams) converted with
``MultibodyPlant.ToSymbolic()``, evaluated at symbolic (q, q̇) with
``CalcMassMatrix``, ``CalcBiasTerm`` and ``CalcGravityGeneralizedForces``,
converted to sympy (``pydrake.symbolic.to_sympy``) and reduced by
common-subexpression elimination (about 1,900 operations in all).  The
generated function writes M (paper order, symmetric) and c without friction
into caller-supplied arrays, so numba compiles it to one call (see
:mod:`etg_drake.plant.rigid_model`).

The constants (masses, inertias, offsets) are those of the default model; the
module records a fingerprint of the model (the rendered SDFormat text and
the planar joint's height), and ``RigidModel`` uses the generated code only
when its own fingerprint matches, otherwise Drake's MultibodyPlant.  The
``--check`` compares fingerprints rather than text, because the printed
expressions may differ between Drake versions while meaning the same; the
tests compare the generated values with the MultibodyPlant at random states.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

# Appended to the generated M and c: friction (Eq. 26, plant/friction.py), N(q) (model/constraints.py)
# and the projections P M, P c with P = Nᵀ (Eq. 15).  The tests compare all of it with those modules.
CONTROLLER_TAIL = """\
    f1 = coulomb * tanh(gain * p1d) + viscous * p1d
    f2 = coulomb * tanh(gain * p2d) + viscous * p2d
    c[3] += f1
    c[4] += f2
    hc = 0.5 * r * cos(th)
    hs = 0.5 * r * sin(th)
    w = r / (2.0 * d)
    for i in range(9):
        for j in range(6):
            n[i, j] = 0.0
    n[0, 0] = n[0, 1] = hc
    n[1, 0] = n[1, 1] = hs
    n[2, 0] = w
    n[2, 1] = -w
    n[3, 0] = n[4, 1] = 1.0
    for k in range(4):
        n[5 + k, 2 + k] = 1.0
    for j in range(9):
        pm[0, j] = hc * m[0, j] + hs * m[1, j] + w * m[2, j] + m[3, j]
        pm[1, j] = hc * m[0, j] + hs * m[1, j] - w * m[2, j] + m[4, j]
        for k in range(4):
            pm[2 + k, j] = m[5 + k, j]
    pc[0] = hc * c[0] + hs * c[1] + w * c[2] + c[3]
    pc[1] = hc * c[0] + hs * c[1] - w * c[2] + c[4]
    for k in range(4):
        pc[2 + k] = c[5 + k]
"""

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
    body += CONTROLLER_TAIL.splitlines()
    ops = sum(sp.count_ops(e) for _, e in repl) + sum(sp.count_ops(e) for e in reduced)
    unpack = [f"    {', '.join(Q_NAMES)} = q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8]"]
    unpack.append(f"    {', '.join(V_NAMES)} = v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]")
    text = "\n".join(
        [
            "# Generated by tools/generate_rigid_dynamics.py -- do not edit by hand.",
            '"""M(q) and C(q, q̇)q̇ − τ_g(q) of the default rigid model (tools/generate_rigid_dynamics.py)."""',
            "# ruff: noqa",
            "from math import cos, sin, tanh",
            "",
            f'MODEL_FINGERPRINT = "{model_fingerprint(model.robot, model.params)}"',
            f"N_OPERATIONS = {ops}",
            "",
            "",
            "def controller_dynamics_into(  # type: ignore[no-untyped-def]",
            "    q, v, r, d, coulomb, gain, viscous, m, c, n, pm, pc",
            "):",
            '    """M(q) (9×9) into ``m``, c(q, q̇) = C q̇ − τ_g + friction (9) into ``c``,',
            "    N(q) (9×6) into ``n``, P M = Nᵀ M (6×9) into ``pm`` and P c = Nᵀ c (6) into ``pc``;",
            "    all in the paper's order.",
            "",
            "    Friction r μ_c tanh(r φ̇ / v_s) + r² μ_v φ̇ on the wheels is (coulomb, gain, viscous)",
            "    = (r μ_c, r / v_s, r² μ_v); N is that of etg_drake.model.constraints.null_space_basis.",
            '    """',
            *unpack,
            *body,
            "",
        ]
    )
    ast.parse(text)
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the model changed since generation")
    args = parser.parse_args(argv)
    if args.check:
        from etg_drake.plant import _generated_rigid
        from etg_drake.plant.rigid_model import RigidModel, model_fingerprint

        model = RigidModel()
        if _generated_rigid.MODEL_FINGERPRINT != model_fingerprint(model.robot, model.params):
            print(f"{OUT} is stale: run python tools/generate_rigid_dynamics.py", file=sys.stderr)
            return 1
        print(f"{OUT} matches the default model")
        return 0
    text = build()
    OUT.write_text(text)
    print(f"wrote {OUT} ({len(text.splitlines())} lines)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
