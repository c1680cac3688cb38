"""Baselines of ``PackIceNavigation-v0``: the straight course and an ice-aware planner.

Both act on the observation only (the ``"state"`` entries unscaled and looked up by name in
:data:`iceship_env.navigation.NAVIGATION_OBS_FIELDS`, and the ``"ice_map"``) and steer with
the transit's course keeper (:class:`agents.course_keeper.CourseKeeper`: LOS guidance, PID
heading loop, PI speed loop), fed the errors against a desired course chi_d:

* ``straight``: the course keeper on the line from the start to the goal point (the channel's
  centre line, world +x): chi_d = -atan(offset / Delta), the transit's LOS.
* ``planner``: a receding-horizon A* over the map of the ice ahead (:func:`plan`), replanned
  every ``replan_every`` control steps (5 s), its path kept in the channel frame between
  replans and followed by pure pursuit: chi_d the bearing of the first path point at least
  ``lookahead`` (160 m) ahead, kept within ``max_course`` (0.2 rad) of the axis. The grid's
  nodes are the map's cells (rows along the ship's x, columns across); from row i the path
  steps to row i + 1 in the same column or one to either side (a lattice of 0 and +-45
  deg), never into a cell less than wholly inside the channel or whose centre lies within
  ``bank_margin`` (30 m) of a bank; the cost of entering a cell is the step's length times
  ``1 + w_c c + w_v c H`` (c the concentration, H the ice's mean thickness [m], so c H is
  the ice volume per area the hull must push aside, the kinetic energy lost in AUTO-IceNav's
  terms up to a factor; w_c = w_v = 4), plus ``lateral`` (60 m) for a step aside (a 100 m
  ship pays for every turn in ice: its hull sweeps a wider track); the heuristic is the rows
  left times the row length (admissible), ties broken by (f, g, row, column):
  deterministic. Tuned on 3 moderate seeds (the first three benchmark seeds; docs/navigation.md).

Both hold the preset's speed over ground (:data:`iceship_env.navigation_presets.NAVIGATION_SPEEDS`).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iceship_env import observation as obs_mod
from iceship_env.navigation import NAVIGATION_OBS_FIELDS
from iceship_env.transit import TRANSIT_OBS_FIELDS

from .course_keeper import CourseKeeper

_NAMES = ("u", "v", "r", "goal_x", "heading", "course", "speed", "channel_offset")
#: The state entries the baselines read (index in the ``"state"`` vector).
INDEX = {k: obs_mod.index_of(k, NAVIGATION_OBS_FIELDS) for k in _NAMES}
_TRANSIT_NAMES = (
    "u",
    "v",
    "r",
    "course_err",
    "heading_err",
    "speed_err",
    "speed_cmd",
    "cross_track",
)
_T = {k: obs_mod.index_of(k, TRANSIT_OBS_FIELDS) for k in _TRANSIT_NAMES}

#: The classical agents of the navigation (``--agent``).
NAVIGATION_AGENTS = ("straight", "planner")


def plan(
    cost: np.ndarray, start: int, dx: float, dy: float, lateral: float = 0.0
) -> tuple[list[tuple[int, int]], float]:
    """The least-cost path from (0, start) to any cell of the last row (grid A*).

    Args:
        cost: (rows, cols) cost per metre of entering each cell (>= 1; ``inf``: forbidden).
        start: the start column.
        dx: the cells' length along the rows [m]; dy: across [m].
        lateral: extra cost of each step to a neighbouring column [m] (>= 0: a smoother
            path; the heuristic stays admissible).

    Returns:
        (the path's cells (row, column) from the start to the last row, its cost); ([], inf)
        when no path exists.
    """
    rows, cols = cost.shape
    if not math.isfinite(cost[0, start]):
        return [], math.inf
    diag = math.hypot(dx, dy)
    g = np.full((rows, cols), math.inf)
    g[0, start] = 0.0
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [((rows - 1) * dx, 0.0, 0, start)]
    done = np.zeros((rows, cols), dtype=bool)
    while heap:
        _, gc, i, j = heapq.heappop(heap)
        if done[i, j]:
            continue
        done[i, j] = True
        if i == rows - 1:
            path = [(i, j)]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            return path[::-1], gc
        for dj in (-1, 0, 1):
            k = j + dj
            if k < 0 or k >= cols or done[i + 1, k]:
                continue
            c = cost[i + 1, k]
            if not math.isfinite(c):
                continue
            ng = gc + ((diag * c + lateral) if dj else dx * c)
            if ng < g[i + 1, k]:
                g[i + 1, k] = ng
                parent[(i + 1, k)] = (i, j)
                heapq.heappush(heap, (ng + (rows - 2 - i) * dx, ng, i + 1, k))
    return [], math.inf


def map_cost(ice_map: np.ndarray, w_c: float, w_v: float, thickness_scale: float) -> np.ndarray:
    """(rows, cols) cost per metre of each cell of a navigation map (3, rows, cols).

    ``1 + w_c c + w_v c H`` (H = channel 1 times ``thickness_scale`` [m]); ``inf`` where the
    cell is not wholly inside the channel (channel 2 below 1).
    """
    c = ice_map[0].astype(np.float64)
    h = ice_map[1].astype(np.float64) * thickness_scale
    cost = 1.0 + w_c * c + w_v * c * h
    cost[ice_map[2] < 1.0 - 1e-6] = math.inf
    return cost


@dataclass
class NavigationKeeper:
    """The course keeper steering at a desired course from the channel axis (module notes).

    Attributes:
        scales: (n,) the physical scale of each ``"state"`` entry.
        keeper: the transit's course keeper (its scales all 1: fed physical values).
        speed: the speed over ground to hold [m/s].
        lookahead: LOS lookahead distance Delta on the straight line [m].
    """

    scales: np.ndarray
    keeper: CourseKeeper
    speed: float
    lookahead: float

    def reset(self) -> None:
        """At an episode's start."""
        self.keeper.reset()

    def state(self, obs: Any) -> np.ndarray:
        """The physical ``"state"`` of an observation (a dict or its state)."""
        s = obs["state"] if isinstance(obs, dict) else obs
        return np.asarray(s, dtype=np.float64) * self.scales

    def command(
        self, x: np.ndarray, chi_d: float, cross_track: float = 0.0, speed: float | None = None
    ) -> np.ndarray:
        """The propulsion command (2,) float32 steering the course chi_d [rad] (from the axis).

        ``cross_track``: the offset from the line to keep (0: chi_d is the course itself).
        ``speed``: the speed over ground to hold [m/s] (None: :attr:`speed`).
        """
        speed = self.speed if speed is None else float(speed)
        chi, psi = float(x[INDEX["course"]]), float(x[INDEX["heading"]])
        t = np.zeros(len(TRANSIT_OBS_FIELDS))
        t[_T["u"]], t[_T["v"]], t[_T["r"]] = x[INDEX["u"]], x[INDEX["v"]], x[INDEX["r"]]
        t[_T["course_err"]] = obs_mod.wrap_angle(chi - chi_d)
        t[_T["heading_err"]] = obs_mod.wrap_angle(psi - chi_d)
        along = float(x[INDEX["speed"]]) * math.cos(chi - chi_d)
        t[_T["speed_err"]] = along - speed
        t[_T["speed_cmd"]] = speed
        t[_T["cross_track"]] = cross_track
        return self.keeper(t)

    @classmethod
    def from_env(cls, env: Any) -> NavigationKeeper:
        """The keeper of a navigation env (a wrapper is fine)."""
        u = env.unwrapped
        scales = np.array([u.scales[f.scale] for f in u.obs_fields], dtype=np.float64)
        keeper = CourseKeeper.from_env(env)
        keeper.scales = np.ones(len(TRANSIT_OBS_FIELDS))
        return cls(scales, keeper, float(u.navigation.target_speed), keeper.lookahead)


@dataclass
class Straight:
    """``straight``: the course keeper on the line from the start to the goal point."""

    nav: NavigationKeeper

    def reset(self) -> None:
        """At an episode's start."""
        self.nav.reset()

    def __call__(self, obs: Any) -> np.ndarray:
        """The propulsion command (2,) float32."""
        return self.steer(obs)

    def steer(self, obs: Any, course: float = 0.0, speed: float | None = None) -> np.ndarray:
        """The propulsion command (2,) float32 for a course and a speed other than the line's.

        Args:
            obs: the env's observation (a dict or its ``"state"``).
            course: the desired course chi_d from the channel axis [rad]; with the LOS pull
                back to the line, a constant chi_d holds the ship at a cross-track offset
                Delta tan(chi_d) from it (Delta the lookahead).
            speed: the speed over ground to hold [m/s] (None: the preset's).
        """
        x = self.nav.state(obs)
        return self.nav.command(x, course, float(x[INDEX["channel_offset"]]), speed)

    def describe(self) -> dict[str, Any]:
        """What the controller is (JSON-able)."""
        return {"name": "straight", "speed_mps": self.nav.speed, **self.nav.keeper.describe()}


@dataclass
class Planner:
    """``planner``: receding-horizon A* over the ice map, followed by pure pursuit.

    Attributes:
        nav: the course keeper.
        x_edges: (rows + 1,) the map's cell edges along the ship's x [m].
        y_edges: (cols + 1,) across, starboard to port [m].
        thickness_scale: the map's thickness channel unit [m].
        half_width: the channel's half width [m].
        replan_every: control steps between replans.
        lookahead: pure-pursuit distance ahead along the path [m].
        w_c, w_v: the cost's weights on concentration and on ice volume per area [1/m].
        lateral: the extra cost of a step aside [m] (:func:`plan`).
        bank_margin: cells whose centre lies within this of a bank are forbidden [m].
        max_course: the desired course is kept within this of the channel axis [rad].
    """

    nav: NavigationKeeper
    x_edges: np.ndarray
    y_edges: np.ndarray
    thickness_scale: float
    half_width: float
    replan_every: int = 5
    lookahead: float = 160.0
    w_c: float = 4.0
    w_v: float = 4.0
    lateral: float = 60.0
    bank_margin: float = 30.0
    max_course: float = 0.2
    _path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), init=False)
    _count: int = field(default=0, init=False)

    @classmethod
    def from_env(cls, env: Any, **kwargs: Any) -> Planner:
        """The planner of a navigation env (its map's geometry)."""
        u = env.unwrapped
        m = u.transit.ice_map
        return cls(NavigationKeeper.from_env(env), m.x_edges, m.y_edges, m.thickness_scale,
                   float(u.navigation.half_width), **kwargs)  # fmt: skip

    def reset(self) -> None:
        """At an episode's start: no path."""
        self.nav.reset()
        self._path = np.zeros((0, 2))
        self._count = 0

    def replan(self, x: np.ndarray, ice_map: np.ndarray) -> np.ndarray:
        """The map's least-cost path from the ship, (k, 2) in the channel frame [m].

        The frame: x along the axis from the goal line, y the offset from the centre line;
        empty when no path exists.
        """
        cost = map_cost(np.asarray(ice_map), self.w_c, self.w_v, self.thickness_scale)
        yc = 0.5 * (self.y_edges[:-1] + self.y_edges[1:])
        xc = 0.5 * (self.x_edges[:-1] + self.x_edges[1:])
        psi = float(x[INDEX["heading"]])
        c, s = math.cos(psi), math.sin(psi)
        x0, y0 = -float(x[INDEX["goal_x"]]), float(x[INDEX["channel_offset"]])
        # the banks' margin: the ship's half beam and its overshoot in a turn
        offset = y0 + s * xc[:, None] + c * yc[None, :]
        cost[np.abs(offset) > self.half_width - self.bank_margin] = math.inf
        start = int(np.argmin(np.abs(yc)))
        if not math.isfinite(cost[0, start]):  # the ship is where it is
            cost[0, start] = 1.0
        dx = float(xc[1] - xc[0]) if xc.size > 1 else 1.0
        dy = float(yc[1] - yc[0]) if yc.size > 1 else 1.0
        cells, _ = plan(cost, start, dx, dy, self.lateral)
        if not cells:
            return np.zeros((0, 2))
        ij = np.array(cells)
        px, py = xc[ij[:, 0]], yc[ij[:, 1]]
        return np.column_stack([x0 + c * px - s * py, y0 + s * px + c * py])

    def __call__(self, obs: Any) -> np.ndarray:
        """The propulsion command (2,) float32."""
        x = self.nav.state(obs)
        if self._count % self.replan_every == 0:
            self._path = self.replan(x, obs["ice_map"])
        self._count += 1
        x0, y0 = -float(x[INDEX["goal_x"]]), float(x[INDEX["channel_offset"]])
        if self._path.shape[0] == 0:  # no way through the map: the straight line
            return self.nav.command(x, 0.0, y0)
        ahead = self._path[:, 0] - x0
        far = np.flatnonzero(ahead >= self.lookahead)
        px, py = self._path[far[0]] if far.size else self._path[-1]
        chi_d = min(max(math.atan2(py - y0, px - x0), -self.max_course), self.max_course)
        return self.nav.command(x, chi_d)

    def describe(self) -> dict[str, Any]:
        """What the controller is (JSON-able)."""
        return {
            "name": "planner",
            "speed_mps": self.nav.speed,
            "replan_every_steps": self.replan_every,
            "lookahead_m": self.lookahead,
            "cost_weights": [self.w_c, self.w_v],
            "lateral_m": self.lateral,
            "bank_margin_m": self.bank_margin,
            "max_course_rad": self.max_course,
        }


def make_policy(name: str, env: Any, **kwargs: Any) -> Straight | Planner:
    """A navigation policy by name ("straight", "planner").

    Raises:
        ValueError: an unknown name.
    """
    if name == "straight":
        return Straight(NavigationKeeper.from_env(env))
    if name == "planner":
        return Planner.from_env(env, **kwargs)
    raise ValueError(f"unknown navigation agent {name!r}; known: {NAVIGATION_AGENTS}")
