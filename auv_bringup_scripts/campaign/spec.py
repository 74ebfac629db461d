"""Campaign specs: the YAML file that names every run of a campaign.

::

    name: current-sweep          # required: letters, digits, '_', '-', '.'
    description: free text       # optional
    grid:                        # every list is a dimension, every scalar fixed
                                 # (or a list of such grids: their union)
      vehicle: auvdh
      controller: [smc, pid]
      current: ["0,0.5,0", "0,1.0,0"]
      seed: [0, 1, 2]
    random:                      # 'samples' draws, crossed with every grid point
      samples: 200
      seed: 1                    # of the sampler (a run's seed goes in the grid)
      current_speed: {uniform: [0, 1.5]}
    success: {position_error_final_m: {below: 0.25}}      # see criteria
    summary: {heatmap: [current_speed, mismatch.M]}       # see summary

The keys of ``grid`` and ``random`` are ``auv-sim``'s options (see
``options``); unknown keys are refused with the list of known ones. Two
lists are not dimensions: ``current`` given as three numbers is one vector
(a list of vectors is a dimension), and a mapping option is fixed when given
as a mapping (a list of mappings is a dimension). A spec makes
``product(len(list) for every grid list) x samples`` cases; cases that come
out the same (same id) run once.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from auv_bringup_scripts.campaign import options, recovery_cases
from auv_bringup_scripts.campaign.case import Case, make_case
from auv_bringup_scripts.campaign.criteria import Criteria, metric_names, parse_criteria
from auv_bringup_scripts.campaign.errors import CaseError, SpecError
from auv_bringup_scripts.campaign.sampling import Distribution, draw_samples, parse_distribution

TOP_KEYS = ("name", "description", "runner", "grid", "random", "success", "summary")
#: ``runner`` -> (key check, case maker): ``auv-sim`` runs (the default) or recovery runs.
RUNNERS: dict[str, tuple[Callable[[str], str], Callable[[Mapping[str, Any]], Case]]] = {
    "closed_loop": (options.check_key, make_case),
    recovery_cases.RUNNER: (recovery_cases.check_key, recovery_cases.make_recovery_case),
}
SUMMARY_KEYS = ("heatmap", "group_by", "metrics")
NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclass(frozen=True)
class Spec:
    """A loaded spec: its cases (unique ids, in grid-then-sample order) and settings."""

    name: str
    cases: tuple[Case, ...]
    dimensions: tuple[str, ...]  #: the grid's lists (with several grids, all their keys)
    random_keys: tuple[str, ...] = ()  #: the keys drawn at random
    success: Criteria = field(default_factory=Criteria)
    summary: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = "<spec>"
    text: str = ""  #: the YAML as read, kept next to the results
    duplicates: int = 0  #: cases dropped because an earlier one had the same id


def _is_dimension(key: str, value: Any) -> bool:
    if not isinstance(value, list):
        return False
    if options.base_key(key) == "current" and "." not in key:
        return not (len(value) == 3 and all(isinstance(v, int | float) for v in value))
    return True


def _grid(where: str, grid: Any, runner: str) -> tuple[dict[str, Any], dict[str, list[Any]]]:
    if grid is None:
        return {}, {}
    if not isinstance(grid, Mapping):
        raise SpecError(f"{where}: grid must be a mapping of option -> value or list")
    fixed: dict[str, Any] = {}
    dims: dict[str, list[Any]] = {}
    for key, value in grid.items():
        name = _key(where, "grid", key, runner)
        if _is_dimension(name, value):
            if not value:
                raise SpecError(f"{where}: grid.{key} is an empty list")
            dims[name] = value
        else:
            fixed[name] = value
    return fixed, dims


def _grids(where: str, grid: Any, runner: str
           ) -> list[tuple[dict[str, Any], dict[str, list[Any]]]]:
    """One grid, or the union of a list of grids."""
    if isinstance(grid, list):
        if not grid:
            raise SpecError(f"{where}: grid is an empty list of grids")
        return [_grid(f"{where}: grid {i}", g, runner) for i, g in enumerate(grid)]
    return [_grid(where, grid, runner)]


def _key(where: str, section: str, key: Any, runner: str) -> str:
    try:
        return RUNNERS[runner][0](str(key))
    except CaseError as exc:
        raise SpecError(f"{where}: {section}: {exc}") from exc


def _random(where: str, section: Any, runner: str
            ) -> tuple[dict[str, Distribution], int, int]:
    if section is None:
        return {}, 1, 0
    if not isinstance(section, Mapping):
        raise SpecError(f"{where}: random must be a mapping with samples, seed and keys")
    samples, seed = section.get("samples"), section.get("seed", 0)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise SpecError(f"{where}: random.samples must be an integer >= 1, got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"{where}: random.seed must be an integer >= 0, got {seed!r}")
    dists = {}
    for key, value in section.items():
        if key in ("samples", "seed"):
            continue
        name = _key(where, "random", key, runner)
        dists[name] = parse_distribution(f"{where}: random.{key}", value)
    return dists, samples, seed


def expand(fixed: Mapping[str, Any], dims: Mapping[str, Sequence[Any]],
           samples: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Every grid point crossed with every random sample (grid order, then samples)."""
    draws = samples or [{}]
    keys = list(dims)
    return [{**fixed, **dict(zip(keys, point, strict=True)), **draw}
            for point in itertools.product(*(dims[k] for k in keys)) for draw in draws]


def _describe(values: Mapping[str, Any], keys: Sequence[str]) -> str:
    return ", ".join(f"{k}={values[k]!r}" for k in keys if k in values) or "the only case"


def _cases(where: str, raw: list[dict[str, Any]], varying: Sequence[str], runner: str
           ) -> tuple[tuple[Case, ...], int]:
    seen: dict[str, Case] = {}
    for index, values in enumerate(raw):
        try:
            case = RUNNERS[runner][1](values)
        except CaseError as exc:
            raise SpecError(f"{where}: case {index} ({_describe(values, varying)}): "
                            f"{exc}") from exc
        seen.setdefault(case.id, case)
    return tuple(seen.values()), len(raw) - len(seen)


def _summary(where: str, value: Any, cases: Sequence[Case]) -> dict[str, Any]:
    if value is None:
        return {}
    columns = {name for case in cases for name in case.columns}
    if not isinstance(value, Mapping) or set(value) - set(SUMMARY_KEYS):
        raise SpecError(f"{where}: summary takes the keys {', '.join(SUMMARY_KEYS)}, got "
                        f"{value!r}")
    out = {}
    for key, names in value.items():
        if not (isinstance(names, list) and all(isinstance(n, str) for n in names)):
            raise SpecError(f"{where}: summary.{key} must be a list of column names")
        if key == "heatmap" and len(names) != 2:
            raise SpecError(f"{where}: summary.heatmap names two columns, got {names}")
        known = set(metric_names()) if key == "metrics" else columns
        wrong = [n for n in names if n not in known]
        if wrong:
            raise SpecError(f"{where}: summary.{key}: unknown column(s) {wrong}; known: "
                            f"{', '.join(sorted(known))}")
        out[key] = tuple(names)
    return out


def parse_spec(data: Any, *, source: str = "<spec>", text: str = "") -> Spec:
    """A spec from its parsed YAML (``source`` names it in errors)."""
    if not isinstance(data, Mapping):
        raise SpecError(f"{source}: a spec is a YAML mapping with {', '.join(TOP_KEYS)}")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise SpecError(f"{source}: unknown top-level key(s) {unknown}; known: "
                        f"{', '.join(TOP_KEYS)}")
    name = data.get("name")
    if not (isinstance(name, str) and NAME_PATTERN.match(name)):
        raise SpecError(f"{source}: name must be letters, digits, '_', '-' or '.', got {name!r}")
    if data.get("grid") is None and data.get("random") is None:
        raise SpecError(f"{source}: a spec needs a grid, a random section or both")
    runner = data.get("runner", "closed_loop")
    if runner not in RUNNERS:
        raise SpecError(f"{source}: runner must be one of {', '.join(RUNNERS)}, got {runner!r}")
    dists, samples, seed = _random(source, data.get("random"), runner)
    draws = draw_samples(dists, samples, seed) if dists else []
    raw: list[dict[str, Any]] = []
    dimensions: dict[str, None] = {}
    grids = _grids(source, data.get("grid"), runner)
    for index, (fixed, dims) in enumerate(grids):
        both = sorted((set(fixed) | set(dims)) & set(dists))
        if both:
            raise SpecError(f"{source}: grid {index}: {both} in both grid and random")
        raw += expand(fixed, dims, draws)
        # with several grids, a fixed key may still differ from one grid to the next
        dimensions.update(dict.fromkeys([*dims, *(fixed if len(grids) > 1 else ())]))
    cases, duplicates = _cases(source, raw, (*dimensions, *dists), runner)
    summary = _summary(source, data.get("summary"), cases)
    return Spec(name=name, cases=cases, dimensions=tuple(dimensions), random_keys=tuple(dists),
                success=parse_criteria(data.get("success"), source), summary=summary,
                description=str(data.get("description") or ""), source=source, text=text,
                duplicates=duplicates)


def with_settings(data: Mapping[str, Any], settings: Mapping[str, Any]) -> dict[str, Any]:
    """The parsed YAML of a spec with ``settings`` fixed in every grid (a spec with only a
    random section gets one grid for them), replacing any value or distribution the spec
    had for those keys: e.g. ``{"duration": 2}`` for a quick run of a long spec."""
    out = copy.deepcopy(dict(data))
    grid = out.get("grid")
    grids = grid if isinstance(grid, list) else [grid if grid is not None else {}]
    for g in grids:
        if isinstance(g, dict):
            g.update(settings)
    out["grid"] = grids if isinstance(grid, list) else grids[0]
    if isinstance(out.get("random"), dict):
        for key in settings:
            out["random"].pop(key, None)
    return out


def settings_tag(settings: Mapping[str, Any]) -> str:
    """A short name for a set of settings (8 hex digits), the same however they are given."""
    text = json.dumps(dict(settings), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def load_spec(path: str | Path, settings: Mapping[str, Any] | None = None) -> Spec:
    """Read and check a spec file (with ``settings`` fixed: :func:`with_settings`)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SpecError(f"{path}: cannot read the spec: {exc}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SpecError(f"{path}: not valid YAML: {exc}") from exc
    if settings:
        if not isinstance(data, Mapping):
            raise SpecError(f"{path}: a spec is a YAML mapping")
        data = with_settings(data, settings)
        text += f"\n# with --set {json.dumps(dict(settings), sort_keys=True, default=str)}\n"
    return parse_spec(data, source=str(path), text=text)
