"""The committed generated module matches tools/generate_model.py, and its compiled form agrees."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from etg_drake.model import _kernels

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("tool", ["generate_model.py", "generate_rigid_dynamics.py"])
def test_generated_module_is_up_to_date(tool: str) -> None:
    """Each generator's --check: the TG's derivatives match the generator's text; the rigid
    dynamics were generated for the current default model (regenerate after changing it)."""
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tools" / tool), "--check"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr


def _random_arguments(name: str, rng: np.random.Generator) -> list[float]:
    n_args = _kernels.interpreted(name).__code__.co_argcount
    return rng.uniform(0.2, 1.2, size=n_args).tolist()


@pytest.mark.parametrize("name", _kernels.KERNELS)
def test_compiled_kernels_equal_the_interpreted_generated_code(name: str) -> None:
    """numba compiles the same straight-line code: results agree to rounding at random arguments."""
    compiled = _kernels.compiled(name)
    reference = _kernels.interpreted(name)
    rng = np.random.default_rng(7)
    for _ in range(20):
        args = _random_arguments(name, rng)
        np.testing.assert_allclose(compiled(*args), reference(*args), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", _kernels.ARRAY_KERNELS)
def test_array_kernels_equal_the_tuple_kernel(name: str) -> None:
    """tg_terms_into (state and constant arrays in, output array written) is tg_terms, compiled and
    interpreted, at random arguments."""
    from etg_drake.model._generated import TG_CONSTANTS

    assert name == "tg_terms_into"
    reference = _kernels.interpreted("tg_terms")
    state_index = [0, 1, 2, 5, 6, 7, 8, 11, 14, 15, 16, 17]  # tg_terms' q, q̇ arguments in [q; q̇]
    rng = np.random.default_rng(8)
    for fn in (_kernels.compiled(name), _kernels.interpreted(name)):
        for _ in range(20):
            args = _random_arguments("tg_terms", rng)
            x = rng.uniform(0.2, 1.2, size=18)
            x[state_index] = args[:12]
            p = np.array(args[12:])
            assert p.size == len(TG_CONSTANTS)
            out = np.full(39, np.nan)
            fn(x, p, out)
            np.testing.assert_allclose(out, reference(*args), rtol=1e-12, atol=1e-12)


def test_a_compiled_division_by_zero_raises_as_in_python() -> None:
    """The callers rely on ZeroDivisionError to report a singular 𝒥_R (numba's error_model="python")."""
    args = _random_arguments("tg_terms", np.random.default_rng(0))
    # l2 = l3 = l4 = 0 (arguments 19..21 of tg_terms) makes the arm reach and the elbow term zero
    args[18:21] = [0.0, 0.0, 0.0]
    with pytest.raises(ZeroDivisionError):
        _kernels.interpreted("tg_terms")(*args)
    with pytest.raises(ZeroDivisionError):
        _kernels.compiled("tg_terms")(*args)


def test_jit_switch_selects_the_interpreted_code() -> None:
    """ETG_DRAKE_JIT=0: the package runs without compiling (and gives the same acceleration)."""
    code = (
        "import numpy as np, sys\n"
        "from etg_drake.model import _kernels, tg_acceleration\n"
        "from etg_drake.params import RobotParams, ControllerParams\n"
        "q = np.array([0.1, 0.2, 0.3, 0, 0, 0.1, -0.4, 0.5, 0.2]); v = np.linspace(-1, 1, 9)\n"
        "a = tg_acceleration(q, v, np.array([2.0, 1.0, 0.3]), RobotParams(), ControllerParams())\n"
        "print(repr(a.tolist())); print('numba' in sys.modules, type(_kernels.tg_terms).__name__)\n"
    )
    outs = {}
    for flag in ("0", "1"):
        env = {**os.environ, _kernels.JIT_ENV: flag}
        proc = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300
        )
        assert proc.returncode == 0, proc.stderr
        accel, loaded = proc.stdout.strip().splitlines()
        outs[flag] = (np.array(eval(accel)), loaded)
    assert outs["0"][1] == "False function"
    assert outs["1"][1] == "True CPUDispatcher"
    np.testing.assert_allclose(outs["0"][0], outs["1"][0], rtol=1e-12, atol=1e-12)


def test_the_model_and_block_tests_also_pass_interpreted() -> None:
    """Every kernel (generated or hand-written) runs interpreted too: the same tests, ETG_DRAKE_JIT=0."""
    env = {**os.environ, _kernels.JIT_ENV: "0"}
    files = ["tests/test_model.py", "tests/test_systems.py", "tests/test_virtual_control.py"]
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *files],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-3000:]
