"""Generate ``etg_drake/model/_generated.py``: exact derivatives of the TG's error function.

Development-time only (needs sympy: ``pip install -e .[codegen]``); the
package imports the generated module and never sympy.  Run

    python tools/generate_model.py            # rewrite the module
    python tools/generate_model.py --check    # exit 1 if it is stale

What is generated, for the default column split R = {x_c, y_c, θ, q₁, q₂, q₃},
F = {φ₁, φ₂, q₄} of Eq. (9):

* the objective H = H_μ + Σκ (Eqs. 7, 8) on the arm joints, its gradient g,
  Hessian G and third derivative contracted twice with the arm velocity v;
* the arm rows Z_a of the null-space basis Z = [−𝒥_R⁻¹𝒥_F; I] of 𝒥 = [J; A],
  their Jacobian and second directional derivative along v;
* the transversality condition T = Zᵀ H_q = H_F − (𝒥_R⁻¹ 𝒥_F)ᵀ H_R (Eq. 9),
  its Jacobian (3×4 on q₁…q₄) and D²T[v, v];
* k(q) (Eq. 24), its nonzero Jacobian entries and D²k[q̇, q̇].

Each piece is differentiated by sympy and simplified by common-subexpression
elimination; the pieces are then chained with the product rule in plain
scalar code, which keeps the generated function small (see docs/paper-notes.md).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

OUT = Path(__file__).resolve().parents[1] / "etg_drake" / "model" / "_generated.py"


class _Printer(PythonCodePrinter):
    """Python printer that writes small integer powers as products (faster in CPython)."""

    def _print_Pow(self, expr, rational=False):  # type: ignore[no-untyped-def]
        base, exp = expr.as_base_exp()
        b = self.parenthesize(base, 100)
        if exp == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        if exp == -sp.Rational(1, 2):
            return f"(1.0/sqrt({self._print(base)}))"
        if exp.is_Integer and 1 < exp <= 4:
            return "(" + "*".join([b] * int(exp)) + ")"
        if exp.is_Integer and -4 <= exp < 0:
            return "(1.0/(" + "*".join([b] * int(-exp)) + "))"
        return super()._print_Pow(expr, rational=rational)


_PR = _Printer({"fully_qualified_modules": False, "standard": "python3"})


def _block(exprs: list[sp.Expr], prefix: str) -> tuple[list[str], list[str]]:
    """CSE a list of expressions; return code lines and the printed reduced outputs."""
    repl, red = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), optimizations="basic")
    lines = [f"    {s} = {_PR.doprint(e)}" for s, e in repl]
    return lines, [_PR.doprint(e) for e in red]


def _typed(signature: str) -> str:
    return ", ".join(f"{name.strip()}: float" for name in signature.split(","))


def build() -> str:
    a = sp.symbols("a1:5", real=True)  # q1..q4
    v = sp.symbols("v1:5", real=True)  # q1dot..q4dot
    th, thd = sp.symbols("th thd", real=True)
    r, d, x_r, y_r, l1, l2, l3, l4 = sp.symbols("r d x_r y_r l1 l2 l3 l4", real=True)
    wts = sp.symbols("w1:5", real=True)  # penalty weight of each arm joint
    lo = sp.symbols("lo1:5", real=True)
    hi = sp.symbols("hi1:5", real=True)
    a1, a2, a3, a4 = a

    # ---- arm geometry (Eq. 24 in the arm's vertical plane)
    rho = l1 + l2 * sp.cos(a2) + l3 * sp.cos(a2 + a3) + l4 * sp.cos(a2 + a3 + a4)
    # ∂ρ/∂q_j and ∂ζ/∂q_j, j = 2, 3, 4
    r2 = -(l2 * sp.sin(a2) + l3 * sp.sin(a2 + a3) + l4 * sp.sin(a2 + a3 + a4))
    r3 = -(l3 * sp.sin(a2 + a3) + l4 * sp.sin(a2 + a3 + a4))
    r4 = -(l4 * sp.sin(a2 + a3 + a4))
    z2 = -(l2 * sp.cos(a2) + l3 * sp.cos(a2 + a3) + l4 * sp.cos(a2 + a3 + a4))
    z3 = -(l3 * sp.cos(a2 + a3) + l4 * sp.cos(a2 + a3 + a4))
    z4 = -(l4 * sp.cos(a2 + a3 + a4))

    # ---- objective H (Eqs. 7, 8).  det(J_a J_aᵀ) = ρ² det(P Pᵀ) with P the planar
    # Jacobian of (ρ, ζ); by Cauchy–Binet det(P Pᵀ) is the sum of its squared 2×2
    # minors, which depend on q₃, q₄ only.  ρ > 0 on the whole workspace.
    m23 = l2 * l3 * sp.sin(a3) + l2 * l4 * sp.sin(a3 + a4)
    m24 = l2 * l4 * sp.sin(a3 + a4) + l3 * l4 * sp.sin(a4)
    m34 = l3 * l4 * sp.sin(a4)
    h_mu = -rho * sp.sqrt(m23**2 + m24**2 + m34**2)
    kappa = sum(
        w_j * (1 / (q - lo_j) + 1 / (hi_j - q)) for q, w_j, lo_j, hi_j in zip(a, wts, lo, hi, strict=True)
    )
    h = h_mu + kappa
    g = [sp.diff(h, q) for q in a]
    hess = [[sp.diff(g[i], q) for q in a] for i in range(4)]
    hv = [sum(hess[i][j] * v[j] for j in range(4)) for i in range(4)]
    c3 = [sum(sp.diff(hv[i], q) * v[j] for j, q in enumerate(a)) for i in range(4)]
    hess_upper = [hess[i][j] for i in range(4) for j in range(i, 4)]

    # ---- arm rows of Z = [−𝒥_R⁻¹ 𝒥_F; I] for F = (φ₁, φ₂, q₄).
    # A unit of φ₁ (φ₂) drives the platform forward by r/2 and turns it by ±r/(2d);
    # q₁ cancels the tangential tip motion, (q₂, q₃) the radial one (ζ unchanged).
    det12 = r2 * z3 - r3 * z2
    c1, s1 = sp.cos(a1), sp.sin(a1)
    # The two wheel columns are generated in the sum/difference basis (pure
    # forward motion ds = r, pure turning dθ = r/d), whose entries are simpler;
    # the assembly below recombines them: Z_φ₁ = (Z₊ + Z₋)/2, Z_φ₂ = (Z₊ − Z₋)/2.
    zcols: list[list[sp.Expr]] = []
    for ds, dth in ((r, sp.Integer(0)), (sp.Integer(0), r / d)):
        dq1 = dth + (ds * s1 + dth * (x_r * c1 - y_r * s1)) / rho
        radial = -(ds * c1 - dth * (y_r * c1 + x_r * s1))
        zcols.append([dq1, radial * z3 / det12, -radial * z2 / det12, sp.Integer(0)])
    zcols.append([sp.Integer(0), -(z3 * r4 - r3 * z4) / det12, -(r2 * z4 - z2 * r4) / det12, sp.Integer(1)])
    z_entries = [zcols[f][j] for f in range(3) for j in range(3) if not zcols[f][j].is_number]
    dz = [[sp.diff(e, q) for q in a] for e in z_entries]
    zdot = [sum(dz[i][j] * v[j] for j in range(4)) for i in range(len(z_entries))]
    d2z = [sum(sp.diff(zdot[i], q) * v[j] for j, q in enumerate(a)) for i in range(len(z_entries))]

    # ---- kinematics: k (Eq. 24), J's θ and arm columns, D²k[q̇, q̇]
    x_c, y_c = sp.symbols("x_c y_c", real=True)
    z_base = sp.symbols("z_base", real=True)  # z_c + z_r
    zeta = -(l2 * sp.sin(a2) + l3 * sp.sin(a2 + a3) + l4 * sp.sin(a2 + a3 + a4))
    psi = th - a1
    kin = sp.Matrix(
        [
            x_c + x_r * sp.cos(th) - y_r * sp.sin(th) + rho * sp.cos(psi),
            y_c + x_r * sp.sin(th) + y_r * sp.cos(th) + rho * sp.sin(psi),
            z_base + zeta,
        ]
    )
    kq = [th, *a]
    kv = [thd, *v]
    jk = kin.jacobian(kq)  # columns θ, q1..q4 (x_c, y_c columns are the identity)
    kdot = jk * sp.Matrix(kv)
    k2 = [sum(sp.diff(kdot[i], q) * kv[j] for j, q in enumerate(kq)) for i in range(3)]

    piece_a = [*g, *hess_upper, *c3]
    piece_z = [*z_entries, *[x for row in dz for x in row], *d2z]
    piece_k = [*list(kin), *list(jk), *k2]
    # One CSE over all three pieces, so that shared trigonometry is computed once.
    lines_all, out_all = _block([*piece_a, *piece_z, *piece_k], "x")
    out_a = out_all[: len(piece_a)]
    out_z = out_all[len(piece_a) : len(piece_a) + len(piece_z)]
    out_k = out_all[len(piece_a) + len(piece_z) :]
    lines_a, lines_k = lines_all, []
    lines_z = []
    zlines, zout = _block(piece_z, "xz")

    # Names for the piece outputs, then the product-rule assembly in scalars.
    ng = [f"g{i + 1}" for i in range(4)]
    idx = [(i, j) for i in range(4) for j in range(i, 4)]
    nh = {}
    for i, j in idx:
        nh[(i, j)] = nh[(j, i)] = f"h{i + 1}{j + 1}"
    nc = [f"c{i + 1}" for i in range(4)]
    nz = [f"zn{i}" for i in range(len(z_entries))]
    ndz = [[f"dz{i}_{j + 1}" for j in range(4)] for i in range(len(z_entries))]
    nd2z = [f"ddz{i}" for i in range(len(z_entries))]

    body: list[str] = []
    body += lines_a
    body += [f"    {n} = {e}" for n, e in zip([*ng, *[nh[p] for p in idx], *nc], out_a, strict=True)]
    body += lines_z
    flat_dz = [x for row in ndz for x in row]
    body += [f"    {n} = {e}" for n, e in zip([*nz, *flat_dz, *nd2z], out_z, strict=True)]
    body += [f"    gv{i + 1} = " + " + ".join(f"{nh[(i, j)]}*v{j + 1}" for j in range(4)) for i in range(4)]

    # Symbolic map from (column f, arm row j) to names of Z, DZ, D²Z entries.
    cell: dict[tuple[int, int], tuple[str, list[str], str] | str] = {}
    it = 0
    for f in range(3):
        for j in range(4):
            e = zcols[f][j]
            if e.is_number:
                cell[(f, j)] = str(int(e))
            else:
                cell[(f, j)] = (nz[it], ndz[it], nd2z[it])
                it += 1
    t_out, dt_out, d2t_out = [], [], []
    for f in range(3):
        t_terms, d2_terms = [], []
        dt_terms: list[list[str]] = [[] for _ in range(4)]
        for j in range(4):
            c = cell[(f, j)]
            if c == "0":
                continue
            if c == "1":
                t_terms.append(ng[j])
                for k in range(4):
                    dt_terms[k].append(nh[(j, k)])
                d2_terms.append(nc[j])
                continue
            assert isinstance(c, tuple)
            zn, dzn, d2zn = c
            t_terms.append(f"{ng[j]}*{zn}")
            for k in range(4):
                dt_terms[k].append(f"{nh[(j, k)]}*{zn} + {ng[j]}*{dzn[k]}")
            zd = " + ".join(f"{dzn[k]}*v{k + 1}" for k in range(4))
            d2_terms.append(f"{nc[j]}*{zn} + 2.0*gv{j + 1}*({zd}) + {ng[j]}*{d2zn}")
        t_out.append(" + ".join(t_terms))
        dt_out += [" + ".join(ts) for ts in dt_terms]
        d2t_out.append(" + ".join(d2_terms))
    # T, DT, D²T in the (sum, difference, q₄) basis, then back to (φ₁, φ₂, q₄).
    for f in range(3):
        body.append(f"    Tb{f} = {t_out[f]}")
        body.append(f"    TTb{f} = {d2t_out[f]}")
        for k in range(4):
            body.append(f"    DTb{f}_{k + 1} = {dt_out[4 * f + k]}")
    pairs = [(lambda f: f"T{f}", lambda f: f"Tb{f}"), (lambda f: f"TT{f}", lambda f: f"TTb{f}")]
    pairs += [(lambda f, k=k: f"DT{f}_{k + 1}", lambda f, k=k: f"DTb{f}_{k + 1}") for k in range(4)]
    for out_name, basis_name in pairs:
        body.append(f"    {out_name(0)} = 0.5*({basis_name(0)} + {basis_name(1)})")
        body.append(f"    {out_name(1)} = 0.5*({basis_name(0)} - {basis_name(1)})")
        body.append(f"    {out_name(2)} = {basis_name(2)}")
    body += lines_k
    nk = ["kx", "ky", "kz"]
    njk = [f"J{i}_{j}" for i in range(3) for j in range(5)]
    nk2 = ["kk0", "kk1", "kk2"]
    body += [f"    {n} = {e}" for n, e in zip([*nk, *njk, *nk2], out_k, strict=True)]
    outs = (
        nk
        + njk
        + nk2
        + [f"T{f}" for f in range(3)]
        + [f"DT{f}_{k + 1}" for f in range(3) for k in range(4)]
        + [f"TT{f}" for f in range(3)]
    )
    args = "x_c, y_c, th, a1, a2, a3, a4, thd, v1, v2, v3, v4, r, d, x_r, y_r, z_base, l1, l2, l3, l4, "
    args += "w1, w2, w3, w4, lo1, lo2, lo3, lo4, hi1, hi2, hi3, hi4"
    # tg_terms_into reads q, q̇ from the state x = [q; q̇] (18) and the constants from one array p,
    # and writes the outputs into ``out``: one call with three arrays, no argument or result tuples
    state_names = args.split(", ")[:12]
    state_index = (0, 1, 2, 5, 6, 7, 8, 11, 14, 15, 16, 17)  # x_c y_c θ q1..q4, θ̇ q̇1..q̇4 in [q; q̇]
    const_names = args.split(", ")[12:]
    into_unpack = [
        "    " + ", ".join(state_names) + " = " + ", ".join(f"x[{i}]" for i in state_index),
        "    " + ", ".join(const_names) + " = " + ", ".join(f"p[{i}]" for i in range(len(const_names))),
    ]
    into_body = [*into_unpack, *body, *[f"    out[{i}] = {name}" for i, name in enumerate(outs)]]

    zsig = "a1, a2, a3, a4, v1, v2, v3, v4, r, d, x_r, y_r, l1, l2, l3, l4"
    zbody = [*zlines, "    return (" + ", ".join(zout) + ")"]
    lines_h, out_h = _block([h, *g, *hess_upper, *c3], "xh")
    hbody = [*lines_h, "    return (" + ", ".join(out_h) + ")"]
    hsig = "a1, a2, a3, a4, v1, v2, v3, v4, l1, l2, l3, l4, w1, w2, w3, w4, "
    hsig += "lo1, lo2, lo3, lo4, hi1, hi2, hi3, hi4"

    src = Path(__file__).read_text()
    digest = hashlib.sha256(src.encode()).hexdigest()[:16]
    header = [
        "# Generated by tools/generate_model.py -- do not edit by hand.",
        f"# generator sha256[:16] = {digest}",
        '"""Exact derivatives of k, H and the transversality condition (see tools/generate_model.py)."""',
        "# ruff: noqa",
        "from math import cos, sin, sqrt",
        "",
        f'GENERATOR_DIGEST = "{digest}"',
        f"N_Z_ENTRIES = {len(z_entries)}",
        "",
        "",
        f"TG_STATE = {tuple(state_names)!r}",
        '"""The entries of [q; q̇] that ``tg_terms_into`` reads, by name, at TG_STATE_INDEX."""',
        f"TG_STATE_INDEX = {state_index!r}",
        "",
        f"TG_CONSTANTS = {tuple(const_names)!r}",
        '"""The entries of ``tg_terms_into``\'s constant array ``p``, in order."""',
        "",
        "",
        "def tg_terms_into(x, p, out):  # type: ignore[no-untyped-def]",
        '    """At x = [q; q̇] (18) with the constants p (TG_CONSTANTS), write into ``out`` (39):',
        "    k (3), J columns θ,q1..q4 (3x5 row-major), D²k[q̇,q̇] (3),",
        '    T (3), DT on q1..q4 (3x4 row-major), D²T[v,v] (3)."""',
        *into_body,
        "",
        "",
        f"def null_space_terms({_typed(zsig)}) -> tuple[float, ...]:",
        '    """Nonconstant arm entries z of Z_a over (forward, turning, q4) columns,',
        '    their gradients (row-major) and D²z[v,v]."""',
        *zbody,
        "",
        "",
        f"def objective_terms({_typed(hsig)}) -> tuple[float, ...]:",
        '    """H, gradient g (4), Hessian upper triangle (10, row-major),',
        '    third derivative contracted with v twice (4)."""',
        *hbody,
        "",
    ]
    return "\n".join(header)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the committed module is stale")
    args = parser.parse_args(argv)
    text = build()
    if args.check:
        if not OUT.exists() or OUT.read_text() != text:
            print(f"{OUT} is stale: run python tools/generate_model.py", file=sys.stderr)
            return 1
        print(f"{OUT} is up to date")
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT} ({len(text.splitlines())} lines)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
