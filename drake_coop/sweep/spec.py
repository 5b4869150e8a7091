"""Sweep specs: parameter grids and Monte Carlo draws over any scenario (``diagrams/sweeps``).

A spec is a YAML file read strictly, like scenarios (an unknown key, a wrong type or a bad value
gives ``file: dotted.key: reason``)::

    scenario: szewczyk_transport           # a name or a path
    duration: 4.0                          # optional override of simulation.duration [s]
    compute: [metrics, stability]          # the run's metrics, the linear analysis, or both
    overrides:                             # set on every point before the swept keys
      safety.consistency_monitor: false
    parameters:                            # a Cartesian grid over dotted scenario keys
      controller.distributed_impedance.arm1.y.damping: {values: [85, 200, 500, 1930]}
      controller.distributed_impedance.arm1.y.force_gain: {log_space: [1.0e-3, 1.0e-1], num: 4}
    samples: 64                            # Monte Carlo: draws per grid point
    seed: 7
    random:
      controller.distributed_impedance.internal_force: {uniform: [8.0, 16.0]}
      world.object_mass: {normal: [0.5, 0.05]}

Grid axes: ``values`` (a list), ``lin_space: [a, b]`` / ``log_space: [a, b]`` with ``num``;
``also: [other.key, ...]`` sets the same value on further keys (e.g. a target mass on both
components).
Random keys: ``uniform: [a, b]``, ``normal: [mean, sd]``, ``log_uniform: [a, b]``,
``choice: [v1, v2, ...]``; optional ``low``/``high`` clip the draw. With random draws, every
point's noise faults are seeded from the point's seed (each draw its own noise realization,
unless ``faults[i].seed`` is itself swept); a grid keeps the spec's noise seeds. The points are
the grid's Cartesian product (one empty point without a grid) times ``samples`` draws (1 without
``random``); the draws come from ``seed`` in point order in the driver, so they do not depend on
the number of workers. Keys are dotted paths into the scenario with list indices
(``faults[0].value``, ``world.object_offset[2]``); every key must exist in the scenario (after
``overrides``) and hold a number, and every point's scenario must validate — both are checked
before anything runs.

``stability`` options (with ``compute: [stability]``): ``shared_equilibrium`` (find the
nominal equilibrium once and Newton-refine it per point: for gains that do not move the static
equilibrium, the stability maps), ``expected_zeros`` (neutral modes the structure predicts),
``sampled`` (the sampled loop's period map instead of the continuous variant). ``plot``:
``x``/``y`` (two grid keys for the 2-D map), ``boundary`` (a named analytic boundary drawn over
it, see :data:`drake_coop.sweep.report.BOUNDARIES`), ``labels`` (axis labels by key).
"""

from __future__ import annotations

import copy
import dataclasses as dc
import hashlib
import itertools
import math
import pathlib
import re
from typing import Any

import numpy as np

from drake_coop.errors import ConfigError, DrakeCoopError, ScenarioError, check_finite

__all__ = [
    "Point",
    "SweepSpec",
    "apply_values",
    "get_key",
    "load_sweep",
    "load_sweep_text",
    "set_key",
]

COMPUTE = ("metrics", "stability")
DISTRIBUTIONS = ("uniform", "normal", "log_uniform", "choice")
_TOP = {
    "description",
    "scenario",
    "duration",
    "compute",
    "overrides",
    "parameters",
    "samples",
    "seed",
    "random",
    "stability",
    "plot",
}
_STABILITY = {"shared_equilibrium", "expected_zeros", "sampled"}
_PLOT = {"x", "y", "boundary", "labels"}
_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


# ------------------------------------------------------------------------- dotted keys


def _parts(key: str):
    out = []
    for part in key.split("."):
        m = _PART.match(part)
        if not m:
            raise ConfigError(f"{key}: not a dotted key (name or name[index] per part)")
        out.append(m.group(1))
        out.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return out


def _step(obj, part, key):
    if isinstance(part, int):
        if not isinstance(obj, list) or part >= len(obj):
            n = len(obj) if isinstance(obj, list) else "not a list"
            raise ConfigError(f"{key}: no entry [{part}] ({n})")
        return obj[part]
    if part == "distributed" and type(obj).__name__ == "ControllerConfig":
        raise ConfigError(f"{key}: the block is now 'controller.distributed_impedance'")
    if isinstance(obj, dict):  # a mapping of the scenario (per-arm gains by arm name)
        if part not in obj:
            raise ConfigError(f"{key}: no entry '{part}' here; entries: {sorted(obj)}")
        return obj[part]
    try:
        return getattr(obj, part)
    except AttributeError:
        raise ConfigError(f"{key}: the scenario has no field '{part}'") from None


def get_key(obj, key: str):
    """The value at a dotted key (``a.b[2].c``) of a scenario (or any dataclass tree)."""
    for part in _parts(key):
        obj = _step(obj, part, key)
    return obj


def set_key(obj, key: str, value) -> None:
    """Sets the value at a dotted key; the key must exist (see :func:`get_key`)."""
    parts = _parts(key)
    for part in parts[:-1]:
        obj = _step(obj, part, key)
    last = parts[-1]
    _step(obj, last, key)  # exists
    if isinstance(last, int) or isinstance(obj, dict):
        obj[last] = value
    else:
        setattr(obj, last, value)


def apply_values(scenario, values: dict):
    """A copy of ``scenario`` with ``values`` ({dotted key: value}) set (not validated)."""
    s = copy.deepcopy(scenario)
    for key, value in values.items():
        set_key(s, key, value)
    return s


# --------------------------------------------------------------------------------- the spec


@dc.dataclass
class Point:
    """One point of a sweep: its id, the swept values and its seed."""

    point_id: int
    values: dict
    seed: int


@dc.dataclass
class SweepSpec:
    """A loaded sweep spec (see the module docstring).

    Attributes:
        path: the file (or "<string>"). text: its text (saved as ``DIR/spec.yaml``).
        scenario: the base scenario (loaded, with ``overrides`` and ``duration`` applied).
        grid: {key: values}. random: {key: distribution dict}. samples, seed: Monte Carlo.
        compute: subset of ("metrics", "stability"). stability, plot: their options.
    """

    path: str
    text: str
    scenario: Any
    scenario_ref: str
    duration: float | None
    compute: tuple
    overrides: dict
    grid: dict
    random: dict
    samples: int
    seed: int
    stability: dict
    plot: dict
    description: str = ""
    links: dict = dc.field(default_factory=dict)

    @property
    def keys(self) -> list[str]:
        """The swept keys: grid keys, then random keys."""
        return list(self.grid) + list(self.random)

    @property
    def num_points(self) -> int:
        """The number of points (the grid's size times the draws), without generating them."""
        n = self.samples if self.random else 1
        for values in self.grid.values():
            n *= len(values)
        return n

    @property
    def digest(self) -> str:
        """A hash of the spec's text (a results folder holds one spec)."""
        return hashlib.sha256(self.text.encode()).hexdigest()[:16]

    def points(self) -> list[Point]:
        """Every point, in order (see :meth:`iter_points`)."""
        return list(self.iter_points())

    def iter_points(self):
        """The points one at a time, in order: the grid's product times the draws
        (reproducible: the draws and seeds come from ``seed`` in point order)."""
        grid = itertools.product(*self.grid.values()) if self.grid else iter([()])
        n = self.samples if self.random else 1
        rng = np.random.default_rng(self.seed)
        seeds = np.random.SeedSequence(self.seed).generate_state(self.num_points, dtype=np.uint32)
        for g, combo in enumerate(grid):
            for k in range(n):
                pid = g * n + k
                values = {key: _py(v) for key, v in zip(self.grid, combo)}
                for key, dist in self.random.items():
                    values[key] = _draw(rng, dist)
                yield Point(pid, values, int(seeds[pid]))

    def point_scenario(self, point: Point):
        """The scenario of one point (validated), linked keys (``also``) included."""
        values = dict(point.values)
        for key, others in self.links.items():
            for other in others:
                values[other] = values[key]
        s = apply_values(self.scenario, values)
        if self.random:
            # Monte Carlo: every draw is its own realization of the sensor noise, seeded by the
            # point's seed and the fault's index (a grid keeps the spec's noise seeds: the same
            # realization at every gain, so the points differ only by what is swept)
            for i, fault in enumerate(s.faults):
                if fault.kind == "noise" and f"faults[{i}].seed" not in values:
                    state = np.random.SeedSequence([point.seed, i]).generate_state(1)
                    fault.seed = int(state[0])
        s.validate()
        return s


def _py(v):
    return v.item() if isinstance(v, np.generic) else v


def _draw(rng, dist):
    kind = dist["kind"]
    if kind == "uniform":
        v = rng.uniform(*dist["args"])
    elif kind == "normal":
        v = rng.normal(*dist["args"])
    elif kind == "log_uniform":
        a, b = dist["args"]
        v = math.exp(rng.uniform(math.log(a), math.log(b)))
    else:
        return _py(dist["args"][int(rng.integers(len(dist["args"])))])
    v = float(v)
    if dist.get("low") is not None:
        v = max(v, dist["low"])
    if dist.get("high") is not None:
        v = min(v, dist["high"])
    return v


def _number(where, v):
    return float(check_finite(where, v, None))


def _mapping(where, v, allowed=None):
    if not isinstance(v, dict):
        raise ConfigError(f"{where}: expected a mapping, got {type(v).__name__}")
    if allowed is not None:
        for k in v:
            if k not in allowed:
                raise ConfigError(f"{where}.{k}: unknown key; valid keys here: {sorted(allowed)}")
    return v


def _axis(key, spec) -> list:
    where = f"parameters.{key}"
    spec = _mapping(where, spec, {"values", "lin_space", "log_space", "num", "also"})
    modes = [m for m in ("values", "lin_space", "log_space") if m in spec]
    if len(modes) != 1:
        raise ConfigError(f"{where}: expected one of values, lin_space or log_space, got {modes}")
    mode = modes[0]
    if mode == "values":
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            raise ConfigError(f"{where}.values: expected a non-empty list, got {vals!r}")
        if "num" in spec:
            raise ConfigError(f"{where}.num: only with lin_space or log_space")
        return [_number(f"{where}.values[{i}]", v) for i, v in enumerate(vals)]
    ends = spec[mode]
    if not isinstance(ends, list) or len(ends) != 2:
        raise ConfigError(f"{where}.{mode}: expected [start, stop], got {ends!r}")
    a, b = (_number(f"{where}.{mode}[{i}]", v) for i, v in enumerate(ends))
    num = spec.get("num")
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise ConfigError(f"{where}.num: expected an integer >= 1, got {num!r}")
    if mode == "log_space":
        if not (a > 0 and b > 0):
            raise ConfigError(f"{where}.log_space: expected positive ends, got {ends}")
        return [float(v) for v in np.geomspace(a, b, num)]
    return [float(v) for v in np.linspace(a, b, num)]


def _axis_size(key, spec) -> int:
    """The number of values of a grid axis, without generating them (checked by _axis)."""
    if isinstance(spec, dict):
        if isinstance(spec.get("values"), list):
            return max(1, len(spec["values"]))
        num = spec.get("num")
        if isinstance(num, int) and not isinstance(num, bool) and num >= 1:
            return num
    return 1


def _integer_key(section: str, key: str, grid: dict, random: dict) -> None:
    """A key the scenario holds as an integer (a count, a seed, an index): grid values and
    ``choice`` draws must be whole numbers (made ints); continuous draws are refused."""
    where = f"{section}.{key}"
    if key in random:
        dist = random[key]
        if dist["kind"] != "choice":
            raise ConfigError(
                f"{where}: the scenario holds an integer there; draw it with choice: [...], not "
                f"{dist['kind']}"
            )
        values = dist["args"]
    elif key in grid:
        values = grid[key]
    else:
        return
    for i, v in enumerate(values):
        if float(v) != int(v):
            raise ConfigError(f"{where}: the scenario holds an integer there, got {v!r}")
        values[i] = int(v)


def _distribution(key, spec) -> dict:
    where = f"random.{key}"
    spec = _mapping(where, spec, set(DISTRIBUTIONS) | {"low", "high"})
    kinds = [k for k in DISTRIBUTIONS if k in spec]
    if len(kinds) != 1:
        raise ConfigError(f"{where}: expected one of {list(DISTRIBUTIONS)}, got {sorted(spec)}")
    kind = kinds[0]
    args = spec[kind]
    if not isinstance(args, list):
        raise ConfigError(f"{where}.{kind}: expected a list, got {args!r}")
    out: dict[str, Any] = {"kind": kind}
    for bound in ("low", "high"):
        if bound in spec:
            out[bound] = _number(f"{where}.{bound}", spec[bound])
    if "low" in out and "high" in out and not out["low"] < out["high"]:
        raise ConfigError(
            f"{where}: expected low < high, got low = {out['low']:g}, high = {out['high']:g}"
        )
    if kind == "choice":
        if not args:
            raise ConfigError(f"{where}.choice: expected a non-empty list")
        out["args"] = [_number(f"{where}.choice[{i}]", v) for i, v in enumerate(args)]
        return out
    if len(args) != 2:
        raise ConfigError(f"{where}.{kind}: expected two numbers, got {args!r}")
    a, b = (_number(f"{where}.{kind}[{i}]", v) for i, v in enumerate(args))
    if kind == "normal" and not b > 0:
        raise ConfigError(f"{where}.normal: expected [mean, sd] with sd > 0, got {args}")
    if kind in ("uniform", "log_uniform") and not a < b:
        raise ConfigError(f"{where}.{kind}: expected [low, high] with low < high, got {args}")
    if kind == "log_uniform" and not a > 0:
        raise ConfigError(f"{where}.log_uniform: expected positive bounds, got {args}")
    out["args"] = [a, b]
    return out


#: The most points a sweep may have unless ``max_points`` says otherwise (``--max-points``):
#: every point's scenario is validated before anything runs, about a millisecond each.
MAX_POINTS = 10_000


def load_sweep_text(
    text: str, *, filename: str = "<string>", max_points: int = MAX_POINTS
) -> SweepSpec:
    """Parses and checks a sweep spec (see the module docstring).

    The point count is checked against ``max_points`` before any axis or point is generated.

    Raises:
        ScenarioError: ``filename: key: reason`` for a bad spec, a key the scenario does not
            have, too many points, or a point whose scenario does not validate.
    """
    import yaml

    from drake_coop._yaml_guard import checked_yaml_text
    from drake_coop.scenario import load_scenario

    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 1:
        raise ScenarioError(f"--max-points: expected an integer >= 1, got {max_points!r}")
    try:
        checked_yaml_text(text, filename)  # no aliases, duplicate keys or deep nesting
    except ConfigError as err:
        raise ScenarioError(str(err)) from None
    try:
        raw = yaml.safe_load(text) if text.strip() else None
    except yaml.YAMLError as err:
        raise ScenarioError(f"{filename}: not valid YAML: {str(err).splitlines()[0]}") from None
    try:
        if raw is None:
            raise ConfigError("empty sweep spec; expected at least 'scenario' and 'parameters'")
        raw = _mapping("<top>", raw, _TOP)
        ref = raw.get("scenario")
        if not isinstance(ref, str):
            raise ConfigError(f"scenario: expected a scenario name or path, got {ref!r}")
        # a path (with a folder or a suffix) is taken from the spec's folder only, never from
        # the current folder or the shipped scenarios; a bare name is a shipped scenario
        is_path = len(pathlib.PurePath(ref).parts) > 1 or pathlib.PurePath(ref).suffix
        base = pathlib.Path(filename).parent / ref
        scenario = load_scenario(str(base) if is_path else ref)
        compute = raw.get("compute", ["metrics"])
        if not isinstance(compute, list) or not compute or any(c not in COMPUTE for c in compute):
            raise ConfigError(
                f"compute: expected a non-empty list of {list(COMPUTE)}, got {compute!r}"
            )
        duration = raw.get("duration")
        if duration is not None:
            duration = _number("duration", duration)
            if not duration > 0:
                raise ConfigError(f"duration: expected > 0 [s], got {duration}")
            scenario.simulation.duration = duration
        overrides = _mapping("overrides", raw.get("overrides") or {})
        for key, value in overrides.items():
            if key == "faults":  # a list of fault blocks (the scenario's ``faults``)
                from drake_coop.systems.fault_injector import FaultConfig

                if not isinstance(value, list) or not all(isinstance(f, dict) for f in value):
                    raise ConfigError("overrides.faults: expected a list of fault mappings")
                try:
                    scenario.faults = [FaultConfig(**f) for f in value]
                except TypeError as err:
                    raise ConfigError(f"overrides.faults: {err}") from None
                continue
            try:
                set_key(scenario, key, value)
            except ConfigError as err:
                raise ConfigError(f"overrides.{err}") from None
        grid_raw = _mapping("parameters", raw.get("parameters") or {})
        random_raw = _mapping("random", raw.get("random") or {})
        if not grid_raw and not random_raw:
            raise ConfigError("parameters: expected a grid (parameters) or draws (random)")
        size = 1
        for key, spec in grid_raw.items():
            size *= _axis_size(key, spec)
        samples = raw.get("samples", 1 if not random_raw else None)
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ConfigError(f"samples: expected an integer >= 1, got {samples!r}")
        if size * samples > max_points:
            raise ConfigError(
                f"parameters: {size * samples:,} points ({size:,} grid points x {samples} "
                f"samples) exceed the limit of {max_points:,} (--max-points)"
            )
        grid = {key: _axis(key, spec) for key, spec in grid_raw.items()}
        links = {}
        for key, axis in grid_raw.items():
            also = axis.get("also", [])
            if not isinstance(also, list) or not all(isinstance(a, str) for a in also):
                raise ConfigError(f"parameters.{key}.also: expected a list of dotted keys")
            if also:
                links[key] = list(also)
        random = {key: _distribution(key, spec) for key, spec in random_raw.items()}
        linked = {k: None for ks in links.values() for k in ks}
        for section, keys in (("parameters", grid), ("random", random), ("parameters", linked)):
            for key in keys:
                try:
                    current = get_key(scenario, key)
                except ConfigError as err:
                    raise ConfigError(f"{section}.{err}") from None
                if current is not None and (
                    isinstance(current, bool) or not isinstance(current, (int, float))
                ):
                    raise ConfigError(
                        f"{section}.{key}: sweeps set numbers; the scenario holds "
                        f"{type(current).__name__} ({current!r}) there"
                    )
                if isinstance(current, int) and not isinstance(current, bool):
                    if key in linked:
                        source = next(k for k, ks in links.items() if key in ks)
                        _integer_key(section, source, grid, random)
                    else:
                        _integer_key(section, key, grid, random)
        both = set(grid) & set(random)
        if both:
            raise ConfigError(f"random.{sorted(both)[0]}: also a grid key in parameters")
        if samples > 1 and not random:
            raise ConfigError("samples: only with random draws (random)")
        seed = raw.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"seed: expected an integer >= 0, got {seed!r}")
        stability = _mapping("stability", raw.get("stability") or {}, _STABILITY)
        plot = _mapping("plot", raw.get("plot") or {}, _PLOT)
        for axis in ("x", "y"):
            if axis in plot and plot[axis] not in grid:
                raise ConfigError(f"plot.{axis}: expected one of the grid keys {list(grid)}")
        spec = SweepSpec(
            path=filename,
            text=text,
            scenario=scenario,
            scenario_ref=ref,
            duration=duration,
            compute=tuple(compute),
            overrides=dict(overrides),
            grid=grid,
            random=random,
            samples=samples,
            seed=seed,
            stability=dict(stability),
            plot=dict(plot),
            description=str(raw.get("description", "")),
            links=links,
        )
        for point in spec.iter_points():
            try:
                spec.point_scenario(point)
            except ConfigError as err:
                values = ", ".join(f"{k} = {v:.4g}" for k, v in point.values.items())
                raise ConfigError(f"point {point.point_id} ({values}): {err}") from None
    except DrakeCoopError as err:
        msg = str(err)
        raise ScenarioError(
            msg if msg.startswith(f"{filename}:") else f"{filename}: {msg}"
        ) from None
    return spec


def load_sweep(path, *, max_points: int = MAX_POINTS) -> SweepSpec:
    """Loads a sweep spec file: a path, or a name in ``diagrams/sweeps/`` (a path that does not
    exist is an error, never a fall-back to a shipped spec of the same name)."""
    from drake_coop.errors import UnknownNameError
    from drake_coop.resources import diagrams_dir

    p = pathlib.Path(path)
    if p.exists() and not p.is_file():
        raise UnknownNameError(f"sweep: {str(path)!r} is not a file (a folder?)")
    if not p.exists():
        names = sorted(q.stem for q in (diagrams_dir() / "sweeps").glob("*.yaml"))
        shipped = diagrams_dir() / "sweeps" / f"{p.stem}.yaml"
        if len(p.parts) > 1 or p.suffix:
            hint = f" (the shipped sweep of that name is '{p.stem}')" if shipped.exists() else ""
            raise UnknownNameError(f"sweep: no file {str(path)!r}{hint}")
        if not shipped.exists():
            raise UnknownNameError(
                f"sweep: no file {str(path)!r} and no shipped sweep of that name {names}"
            )
        p = shipped
    from drake_coop._yaml_guard import read_yaml_file

    try:
        text = read_yaml_file(p)
    except ConfigError as err:
        raise ScenarioError(str(err)) from None
    return load_sweep_text(text, filename=str(p), max_points=max_points)
