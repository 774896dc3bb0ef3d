"""The motion generators: one registry, one module per online generator.

Every choice of generator goes through this registry: the command line's ``--generator`` and
``--only`` choices, a scenario's ``generator`` field, ``compare``'s list of contenders, the colours
and labels of every figure, the benchmarks.  An entry (:class:`GeneratorSpec`) names the generator,
its label, its colour, its kind and, for an online generator, the module that builds its blocks.

* **online** generators are state feedbacks built into the controller's diagram.  Their module
  (``etg_drake.generators.tg``, ``.etg``, ``.etg_timewarp``) defines a config dataclass ``Config``
  (a scenario's ``generator: !<Config's class name> {...}``; a bare ``generator: etg`` means that
  generator's defaults) and ``add(config, loop, inputs) -> GeneratorOutputs``
  (:mod:`etg_drake.generators.base`), which adds its blocks to the diagram.
* **offline** generators plan a q(t) once on the model (``etg-drake compare``'s TOPP-RA, Ruckig and
  input-shaped retimings, :mod:`etg_drake.compare.planning`), which the robot then tracks.

Adding an online generator is one module and one :func:`register` call (or one line in
:data:`_BUILT_IN`).  This module imports neither pydrake nor the generators' modules, so that the
command line lists the names without loading Drake.
"""

from __future__ import annotations

import dataclasses
import importlib
from types import ModuleType
from typing import Literal

Kind = Literal["online", "offline"]


@dataclasses.dataclass(frozen=True)
class GeneratorSpec:
    """One generator of the registry."""

    name: str
    """The name a scenario, ``--generator`` and ``--only`` use, and the label of its runs."""
    label: str
    """How figures and tables name it."""
    colour: str
    """Its colour in every figure (a matplotlib colour)."""
    kind: Kind
    """``online`` (a state feedback in the diagram) or ``offline`` (a plan, tracked)."""
    summary: str
    """One line for ``--help`` and the docs."""
    module: str = ""
    """An online generator's module (``Config``, ``add``); empty for an offline one."""

    def load(self) -> ModuleType:
        """The online generator's module (imports pydrake)."""
        if self.kind != "online":
            raise ValueError(f"generator {self.name!r} is {self.kind}: it has no diagram module")
        return importlib.import_module(self.module)


_BUILT_IN = (
    GeneratorSpec("tg", "TG", "#d62728", "online", "the paper's trajectory generator (Eq. 12, Fig. 1), u ≡ 1",
                  "etg_drake.generators.tg"),
    GeneratorSpec("etg", "ETG", "#1f77b4", "online",
                  "the paper's extended generator (Fig. 2): u(t) keeps the wheel torques in their margins",
                  "etg_drake.generators.etg"),
    GeneratorSpec("etg_timewarp", "ETG time warp", "#17becf", "online",
                  "not in the paper: the time-warped ETG: it brakes, runs faster than the TG, looks ahead",
                  "etg_drake.generators.etg_timewarp"),
    GeneratorSpec("etg_fast", "ETG fast", "#e6ab02", "online",
                  "not in the paper: the TG's path as fast as a stopping bound allows, torque ramps shaped",
                  "etg_drake.generators.etg_fast"),
    GeneratorSpec("time_optimal", "time-optimal", "#2ca02c", "offline",
                  "the TG's path retimed time-optimally by TOPP-RA under the torque margins"),
    GeneratorSpec("jerk_limited", "jerk-limited", "#9467bd", "offline",
                  "the same path retimed by Ruckig with a jerk limit from the lowest mode"),
    GeneratorSpec("jerk_sweep", "jerk sweep", "#7f7f7f", "offline",
                  "jerk_limited for several jerk limits (the Pareto sweep)"),
    GeneratorSpec("shaped", "shaped (ZVD)", "#ff7f0e", "offline",
                  "the time-optimal s(t) convolved with ZVD shapers of the identified modes"),
    GeneratorSpec("shaped_ei", "shaped (EI)", "#8c564b", "offline",
                  "the time-optimal s(t) convolved with EI shapers of the identified modes"),
)  # fmt: skip

_REGISTRY: dict[str, GeneratorSpec] = {spec.name: spec for spec in _BUILT_IN}


def register(spec: GeneratorSpec) -> GeneratorSpec:
    """Add ``spec`` (or replace the entry of its name); returns it."""
    if spec.kind not in ("online", "offline"):
        raise ValueError(f"generator {spec.name!r}: kind must be 'online' or 'offline', got {spec.kind!r}")
    if spec.kind == "online" and not spec.module:
        raise ValueError(f"online generator {spec.name!r} needs the module that builds its blocks")
    _REGISTRY[spec.name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove the entry ``name`` (a test's own generator, after the test)."""
    _REGISTRY.pop(name, None)


def names(kind: Kind | None = None) -> tuple[str, ...]:
    """Every generator's name in the registry's order (only those of ``kind`` when given)."""
    return tuple(n for n, s in _REGISTRY.items() if kind is None or s.kind == kind)


def spec(name: str) -> GeneratorSpec:
    """The entry ``name``; a ``KeyError`` that lists the names when there is none."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown generator {name!r}; known: {', '.join(_REGISTRY)}") from None


def config_types() -> tuple[type, ...]:
    """The online generators' config dataclasses, in the registry's order (imports their modules)."""
    return tuple(s.load().Config for s in _REGISTRY.values() if s.kind == "online")


def config_of(name: str) -> object:
    """The default config of the online generator ``name`` (what a bare ``generator: name`` means)."""
    return spec(name).load().Config()


def colour(name: str, default: str = "#7f7f7f") -> str:
    """The generator's colour, or ``default`` for a name that is not a generator (a sweep point)."""
    entry = _REGISTRY.get(name)
    return entry.colour if entry is not None else default


def rgb(name: str, default: str = "#7f7f7f") -> tuple[float, float, float]:
    """The generator's colour as (r, g, b) in [0, 1] (for Meshcat), from its ``#rrggbb``."""
    hexa = colour(name, default)
    return (int(hexa[1:3], 16) / 255.0, int(hexa[3:5], 16) / 255.0, int(hexa[5:7], 16) / 255.0)


def label(name: str) -> str:
    """The generator's label, or ``name`` itself for a name that is not a generator."""
    entry = _REGISTRY.get(name)
    return entry.label if entry is not None else name


__all__ = [
    "GeneratorSpec",
    "Kind",
    "colour",
    "config_of",
    "config_types",
    "label",
    "names",
    "register",
    "rgb",
    "spec",
    "unregister",
]
