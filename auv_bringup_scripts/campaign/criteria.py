"""The success criterion of a campaign: which runs count as a success.

Written in the spec as metric -> bound::

    success:
      position_error_final_m: {below: 0.25}
      max_abs_roll_deg: {below: 5}
      settling_time_s: {at_most: 30}

Bounds: ``below`` (<), ``above`` (>), ``at_most`` (<=), ``at_least`` (>=), and
``is`` (``true`` / ``false``) for a yes-or-no figure such as a recovery's
``captured``; a metric may carry several. A run succeeds when it finished (``status`` ok) and
every bound holds; a missing or undefined figure (``None``, NaN: e.g. a
settling time that never came) fails its bound. Without a criterion, every
finished run is a success. The metric names are those of
:func:`auv_control.metrics.compute_metrics`, the navigation figures and
``rows.FINAL_FIGURES`` and the recovery runs' figures.
"""

from __future__ import annotations

import functools
import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_bringup_scripts.campaign.errors import SpecError
from auv_bringup_scripts.campaign.rows import FINAL_FIGURES, STATUS_OK
from auv_control.metrics import compute_metrics
from auv_control.recovery.monte_carlo import METRIC_KEYS as RECOVERY_METRIC_KEYS

BOUNDS: dict[str, Callable[[float, float], bool]] = {
    "below": operator.lt, "above": operator.gt, "at_most": operator.le, "at_least": operator.ge}
#: The bound of a yes-or-no figure.
IS = "is"


@functools.cache
def metric_names() -> tuple[str, ...]:
    """Every figure a row may carry: ``compute_metrics``'s (read off a two-sample run),
    the navigation figures and the campaign's final figures."""
    from auv_control.navigation import METRIC_KEYS

    x = np.zeros((2, 13))
    x[:, 3] = 1.0
    names = compute_metrics([0.0, 1.0], x, x, np.zeros((2, 6)), np.zeros((2, 0)))
    return (*names, *METRIC_KEYS, *FINAL_FIGURES, *RECOVERY_METRIC_KEYS)


@dataclass(frozen=True)
class Bound:
    """``metric <kind> value``."""

    metric: str
    kind: str
    value: float | bool

    def holds(self, row: Mapping[str, Any]) -> bool:
        """Whether the row's figure meets the bound (a missing figure does not)."""
        figure = row.get(self.metric)
        if self.kind == IS:
            return isinstance(figure, bool) and figure is self.value
        if figure is None or isinstance(figure, bool):
            return False
        figure = float(figure)
        return not math.isnan(figure) and BOUNDS[self.kind](figure, self.value)

    def __str__(self) -> str:
        if self.kind == IS:
            return f"{self.metric} is {'true' if self.value else 'false'}"
        return f"{self.metric} {self.kind.replace('_', ' ')} {self.value:g}"


@dataclass(frozen=True)
class Criteria:
    """All bounds of a spec; empty: every finished run succeeds."""

    bounds: tuple[Bound, ...] = ()

    def success(self, row: Mapping[str, Any]) -> bool:
        """The ``success`` column of a row."""
        return row.get("status") == STATUS_OK and all(b.holds(row) for b in self.bounds)

    def apply(self, row: Mapping[str, Any]) -> dict[str, Any]:
        """The row with its ``success`` set."""
        return {**row, "success": self.success(row)}

    def describe(self) -> str:
        """One line for people."""
        if not self.bounds:
            return "every run that finished"
        return "finished, and " + ", ".join(str(b) for b in self.bounds)


def parse_criteria(value: Any, where: str) -> Criteria:
    """The ``success`` section of a spec (``where`` names it in errors)."""
    if value is None:
        return Criteria()
    if not isinstance(value, Mapping):
        raise SpecError(f"{where}: success must map metric names to bounds, got {value!r}")
    bounds = []
    for metric, spec in value.items():
        if metric not in metric_names():
            raise SpecError(f"{where}: success: unknown metric '{metric}'; known: "
                            f"{', '.join(metric_names())}")
        if not (isinstance(spec, Mapping) and spec):
            raise SpecError(f"{where}: success.{metric} must be like {{below: 0.1}}, got {spec!r}")
        for kind, bound in spec.items():
            if kind == IS:
                if not isinstance(bound, bool):
                    raise SpecError(f"{where}: success.{metric}.is must be true or false, "
                                    f"got {bound!r}")
                bounds.append(Bound(str(metric), IS, bound))
                continue
            if kind not in BOUNDS:
                raise SpecError(f"{where}: success.{metric}: unknown bound '{kind}'; known: "
                                f"{', '.join((*BOUNDS, IS))}")
            if isinstance(bound, bool) or not isinstance(bound, int | float):
                raise SpecError(f"{where}: success.{metric}.{kind} must be a number, got "
                                f"{bound!r}")
            bounds.append(Bound(str(metric), kind, float(bound)))
    return Criteria(tuple(bounds))
