"""``solve``: polynomial systems by homotopy continuation (the paper's App. D, and beyond).

A solve is described by a :class:`SolvePlan` — plain data: the compiled target, the variable
groups, the start system kind, the seed and the options.  From a plan any process rebuilds the
same homotopy (:meth:`SolvePlan.homotopy`) and tracks any subset of its paths
(:func:`track_paths`), so path-tracking tasks can be cut and sent anywhere and the merged result
does not depend on how they were cut.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from typing import Sequence

import numpy as np

from ..errors import InvalidInputError
from .endgame import EndgameOptions, EndStatus, endgame
from .evaluation import LANES, CompiledSystem
from .execution import Batch, TaskKind, check_executor, run_on
from .homotopy import parameter_homotopy, straight_line
from .path_result import PathResult, ReturnCode, path_columns, path_results
from .phc import as_system
from .plain import pack_array, unpack_array
from .polynomial import PolynomialSystem
from .refine import classify
from .result import SolveResult, merge
from .start.bezout import MultiHomogeneousStart, TotalDegreeStart, bezout_number
from .start.polyhedral import PolyhedralStart
from .start.root_counts import choose, partition_count, root_counts
from .tracker import PRESETS, LineSegment, TrackerOptions, TrackStatus, track

START_SYSTEMS = ("total_degree", "multihomogeneous", "polyhedral", "auto")
MAX_PATHS = 10_000_000      # start paths a solve may have unless told otherwise
DETOURS = 6                 # routes through a random complex point tried for a sweep's failed paths


@dataclass
class SolvePlan:
    """Everything needed to track any path of a solve, deterministically.

    Attributes:
        system: the affine target, compiled; parameters (if any) already fixed, except for a
            parameter homotopy, where they are the last columns.
        groups: the variable groups (one group for a total-degree or polyhedral start).
        start_system: ``"total_degree"``, ``"multihomogeneous"``, ``"polyhedral"`` or ``"parameter"``.
        seed: seeds γ, the patches and the random linear forms.
        start_solutions, start_parameters, target_parameters: for a parameter homotopy.
        polyhedral: the polyhedral start (:func:`.polyhedral.polyhedral_data`): supports,
            generic coefficients, lifting and mixed cells.
        root_counts: the counts computed when the start was chosen (reported, not used).
        mixed_cell_seconds: the time those counts took.
    """

    system: CompiledSystem
    groups: list
    start_system: str
    seed: int
    tracker: TrackerOptions = field(default_factory=TrackerOptions)
    endgame: EndgameOptions = field(default_factory=EndgameOptions)
    start_solutions: np.ndarray | None = None
    start_parameters: np.ndarray | None = None
    target_parameters: np.ndarray | None = None
    polyhedral: dict | None = None
    root_counts: dict | None = None
    mixed_cell_seconds: float | None = None

    def __post_init__(self):
        self._built = None

    @property
    def n_variables(self) -> int:
        return self.system.n_variables

    def build(self):
        """``(homotopy, start)`` — built once per process, in a fixed order from the seed."""
        if self._built is None:
            rng = np.random.default_rng(self.seed)
            target = self.system.homogenize(self.groups)
            if self.start_system == "parameter":
                start = None
                homotopy = parameter_homotopy(target, self.n_variables, self.groups, self.start_parameters,
                                              self.target_parameters, rng)
            else:
                if self.start_system == "total_degree":
                    start = TotalDegreeStart(self.system.degrees())
                elif self.start_system == "polyhedral":
                    start = PolyhedralStart(self.polyhedral, self.seed)
                else:
                    start = MultiHomogeneousStart(self.groups, self._multidegrees(), rng)
                gamma = np.exp(2j * np.pi * rng.random())
                homotopy = straight_line(target, start, gamma, rng)
            self._built = (homotopy, start)
        return self._built

    def _multidegrees(self) -> np.ndarray:
        return np.stack([self.system.degrees(g) for g in self.groups], axis=1)

    def path_count(self) -> int:
        """The number of paths, counted without building the start system."""
        if self.start_system == "parameter":
            return len(self.start_solutions)
        if self.start_system == "total_degree":
            return int(np.prod(self.system.degrees(), dtype=object))
        if self.start_system == "polyhedral":
            return int(self.polyhedral["counts"]["paths"])
        return bezout_number(self._multidegrees(), [len(g) for g in self.groups])

    @property
    def n_paths(self) -> int:
        if self.start_system == "parameter":
            return len(self.start_solutions)
        return self.build()[1].n_paths

    def start_points(self, path_numbers: np.ndarray, options: TrackerOptions | None = None) -> np.ndarray:
        """Start solutions of the given paths on the patches, ``(len, n + k)`` (a polyhedral
        start tracks them from its cells, with ``options``)."""
        homotopy, start = self.build()
        if self.start_system == "parameter":
            x = self.start_solutions[path_numbers]
            X = np.concatenate([x, np.ones((len(x), len(self.groups)), dtype=np.complex128)], axis=1)
        elif self.start_system == "polyhedral":
            X = start.solutions(path_numbers, options or self.tracker)
        else:
            X = start.solutions(path_numbers)
        return homotopy.patches.project(X)

    def to_dict(self) -> dict:
        """Plain data (see :mod:`.plain`): what a worker needs to rebuild the plan."""
        def optional(a):
            return None if a is None else pack_array(a)

        return {"system": self.system.to_dict(), "groups": [list(map(int, g)) for g in self.groups],
                "start_system": self.start_system, "seed": self.seed,
                "tracker": asdict(self.tracker), "endgame": asdict(self.endgame),
                "start_solutions": optional(self.start_solutions),
                "start_parameters": optional(self.start_parameters),
                "target_parameters": optional(self.target_parameters), "polyhedral": self.polyhedral}

    @classmethod
    def from_dict(cls, d: dict) -> "SolvePlan":
        def optional(p):
            return None if p is None else unpack_array(p)

        return cls(CompiledSystem.from_dict(d["system"]), [list(g) for g in d["groups"]], d["start_system"],
                   int(d["seed"]), TrackerOptions(**d["tracker"]), EndgameOptions(**d["endgame"]),
                   optional(d["start_solutions"]), optional(d["start_parameters"]),
                   optional(d["target_parameters"]), d.get("polyhedral"))

    def retarget(self, target_parameters) -> "SolvePlan":
        """The same parameter homotopy towards other target parameters (same γ, same patches)."""
        return replace(self, target_parameters=np.asarray(target_parameters, dtype=np.complex128))

    def affine_target(self) -> CompiledSystem:
        """The target system in affine coordinates, parameters fixed at their target values."""
        if self.start_system == "parameter":
            cols = range(self.n_variables, self.system.n_columns)
            return self.system.substitute(cols, self.target_parameters)
        return self.system


def track_paths(plan: SolvePlan, path_numbers: Sequence[int], options: TrackerOptions | None = None) -> list[PathResult]:
    """Track the given paths of ``plan`` from ``t = 0`` to their endpoints, as one batch.

    The main segment runs to ``t = 1 - r`` (``r`` the endgame radius); :func:`.endgame.endgame`
    finishes each path; the endpoints are refined and classified.
    """
    homotopy, _ = plan.build()
    topts = options or plan.tracker
    numbers = np.asarray(path_numbers, dtype=np.int64)
    B = numbers.size
    X0 = plan.start_points(numbers, topts)
    t_end = 1.0 - plan.endgame.start_radius
    main = track(homotopy, X0, LineSegment(np.zeros(B), np.full(B, t_end)), topts)
    arrived = np.flatnonzero(main.status == TrackStatus.DONE)
    X = np.full_like(main.X, np.nan)
    status = np.full(B, EndStatus.FAILED, dtype=np.int8)
    winding = np.zeros(B, dtype=np.int64)
    if arrived.size:
        end = endgame(homotopy, main.X[arrived], main.dXdt[arrived], plan.endgame, topts)
        X[arrived], status[arrived], winding[arrived] = end.X, end.status, end.winding
        main.steps[arrived] += end.steps
    return classify(plan.affine_target(), homotopy.columns, numbers, X, status, winding, main.steps,
                    plan.endgame.infinity_tol)


def suspect_paths(results: list[PathResult]) -> list[int]:
    """Paths to re-track with the conservative preset: the failed ones, and every path of a
    regular root that more than one path reached (one of them jumped; which one is unknown)."""
    solutions, duplicates = merge(results)
    duplicates = set(duplicates)
    suspects = duplicates | {r.path_number for r in results if r.return_code is ReturnCode.FAILED}
    for sol in solutions:
        if duplicates.intersection(sol.paths):
            suspects |= set(sol.paths)
    return sorted(suspects)


def settle(results: list[PathResult], redone: list[PathResult]) -> list[PathResult]:
    """Replace results by their re-tracked versions; a collision that survives is resolved by
    keeping one path on the root and failing the others.  Ordered by path number."""
    by_number = {r.path_number: r for r in results}
    by_number.update({r.path_number: r for r in redone})
    _, still = merge(list(by_number.values()))
    for p in still:
        r = by_number[p]
        by_number[p] = replace(r, return_code=ReturnCode.FAILED, solution=np.full_like(r.solution, np.nan))
    return sorted(by_number.values(), key=lambda r: r.path_number)


def track_items(plan: SolvePlan, items: dict, options: dict) -> dict:
    """The task of kind ``"track"``: the paths ``items["paths"]`` of ``plan``, each with its own
    target parameters ``items["targets"]`` in a sweep (and its own start parameters
    ``items["starts"]``, where given); the paths sharing both are tracked as one batch (a
    path's arithmetic never depends on its batch-mates)."""
    tracker = PRESETS[options["preset"]] if options.get("preset", "default") != "default" else None
    paths = items["paths"]
    results: list = [None] * len(paths)
    if "targets" in items:
        k = items["targets"].shape[1]
        ends = np.hstack([items["targets"], items.get("starts", np.zeros((len(paths), 0), np.complex128))])
        pairs, where = np.unique(ends, axis=0, return_inverse=True)
        groups = [(replace(plan.retarget(e[:k]), start_parameters=e[k:]) if len(e) > k else plan.retarget(e),
                   np.flatnonzero(where.reshape(-1) == g)) for g, e in enumerate(pairs)]
    else:
        groups = [(plan, np.arange(len(paths)))]
    for p, rows in groups:
        for r, result in zip(rows, track_paths(p, paths[rows], tracker)):
            results[r] = result
    return path_columns(results, plan.n_variables)


TRACK = TaskKind("track", SolvePlan, track_items, min_items=2 * LANES)   # fewer paths: lanes part-empty


def make_plan(system, *, seed: int = 0, start_system: str = "auto", variable_groups=None,
              parameters=None, start_solutions=None, start_parameters=None, target_parameters=None,
              tracker_options: TrackerOptions | None = None, endgame_options: EndgameOptions | None = None,
              max_paths: int = MAX_PATHS, executor=None) -> tuple[PolynomialSystem, SolvePlan]:
    """Validate the arguments of :func:`solve` and build its plan (see there); the mixed cells
    of a polyhedral count are searched on ``executor`` where given."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise InvalidInputError(f"seed: expected a non-negative integer, got {seed!r}")
    if not isinstance(max_paths, (int, np.integer)) or isinstance(max_paths, bool) or max_paths < 1:
        raise InvalidInputError(f"max_paths: expected a positive integer, got {max_paths!r}")
    system = as_system(system)
    n = system.n_variables
    if system.n_equations != n:
        system.require_square()
    compiled = system.compile()
    if start_solutions is not None:
        if not system.parameters:
            raise InvalidInputError("start_solutions: a parameter homotopy needs a system with parameters")
        p0, p1 = (_vector(v, len(system.parameters), name) for v, name in
                  ((start_parameters, "start_parameters"), (target_parameters, "target_parameters")))
        S = np.atleast_2d(np.asarray(start_solutions, dtype=np.complex128))
        if S.shape[1] != n or not np.isfinite(S).all():
            raise InvalidInputError(f"start_solutions: expected finite rows of {n} coordinates, got shape {S.shape}")
        # the variables' groups, homogenized apart: a path that diverges in one group alone
        # then ends at infinity in that group's coordinates instead of failing
        groups = [list(range(n))] if variable_groups is None else _groups(system, variable_groups)
        plan = SolvePlan(compiled, groups, "parameter", int(seed), start_solutions=S,
                         start_parameters=p0, target_parameters=p1)
    else:
        system.require_square()
        if system.parameters:
            values = _vector(parameters, len(system.parameters), "parameters")
            compiled = compiled.substitute(range(n, compiled.n_columns), values)
        compiled = compiled.normalized()
        if start_system not in START_SYSTEMS:
            raise InvalidInputError(f"start_system: expected one of {', '.join(START_SYSTEMS)}, got {start_system!r}")
        plan = _start_plan(system, compiled, start_system, variable_groups, int(seed), executor)
        start_system = plan.start_system
        count = plan.path_count()
        if count > max_paths:
            raise InvalidInputError(f"max_paths: the {start_system.replace('_', '-')} start system has {count} "
                                    f"paths, more than the limit of {max_paths} (raise it with max_paths=, "
                                    f"--max-paths)")
    if tracker_options is not None:
        plan.tracker = tracker_options
    if endgame_options is not None:
        plan.endgame = endgame_options
    return system, plan


def _start_plan(system: PolynomialSystem, compiled: CompiledSystem, start_system: str, variable_groups,
                seed: int, executor=None) -> SolvePlan:
    """The plan of a solve from scratch; ``auto`` and ``polyhedral`` count the roots first
    (:func:`.root_counts.root_counts`), ``multihomogeneous`` without groups takes the best
    partition found."""
    n = system.n_variables
    if start_system == "total_degree":
        return SolvePlan(compiled, [list(range(n))], start_system, seed)
    if start_system == "multihomogeneous" and variable_groups is not None:
        return SolvePlan(compiled, _groups(system, variable_groups), start_system, seed)
    rng = np.random.default_rng([seed, 1])
    if start_system == "multihomogeneous":
        counts = root_counts(compiled, rng, polyhedral=False)
    elif start_system == "polyhedral":
        counts = root_counts(compiled, rng, executor=executor)
    else:
        counts = root_counts(compiled, rng, bounded=True, executor=executor)
    if variable_groups is not None:
        given = _groups(system, variable_groups)
        count = partition_count(compiled, given)
        if count < counts["multihomogeneous"]:
            counts.update(multihomogeneous=count, groups=given)
    if start_system == "polyhedral" and counts["polyhedral"] is None:
        raise InvalidInputError(f"start_system: the polyhedral start is out of reach for this system "
                                f"({counts['polyhedral_refused']}); take 'multihomogeneous' or 'auto'")
    if start_system == "auto":
        start_system = choose(counts)
    groups = counts["groups"] if start_system == "multihomogeneous" else [list(range(n))]
    plan = SolvePlan(compiled, groups, start_system, seed,
                     polyhedral=counts["polyhedral"] if start_system == "polyhedral" else None)
    plan.root_counts = {k: int(counts[k]) for k in ("total_degree", "multihomogeneous", "mixed_volume",
                                                    "stable_mixed_volume") if k in counts}
    plan.mixed_cell_seconds = counts["mixed_cell_seconds"]
    return plan


def _vector(values, size: int, name: str) -> np.ndarray:
    if values is None:
        raise InvalidInputError(f"{name}: the system has {size} parameter(s); give their values")
    try:
        v = np.asarray(values, dtype=np.complex128).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name}: expected {size} numbers, got {values!r}") from exc
    if v.size != size or not np.isfinite(v).all():
        raise InvalidInputError(f"{name}: expected {size} finite numbers, got {values!r}")
    return v


def _groups(system: PolynomialSystem, variable_groups) -> list[list[int]]:
    names = system.variable_names
    groups = []
    for group in variable_groups:
        idx = []
        for v in group:
            name = str(v)
            if name not in names:
                raise InvalidInputError(f"variable_groups: {name!r} is not a variable of the system")
            idx.append(names.index(name))
        groups.append(idx)
    flat = sorted(i for g in groups for i in g)
    if flat != list(range(len(names))) or any(not g for g in groups):
        raise InvalidInputError("variable_groups: the groups must partition the variables, each variable once")
    return groups


def solve(system, *, executor=None, backend: str = "serial", workers: int | None = None, seed: int = 0,
          scheduler: str | None = None, checkpoint=None,
          start_system: str = "auto", variable_groups=None, parameters=None,
          start_solutions=None, start_parameters=None, target_parameters=None,
          tracker_options: TrackerOptions | None = None, endgame_options: EndgameOptions | None = None,
          max_paths: int = MAX_PATHS, progress: bool = False) -> SolveResult:
    """Solve a square polynomial system, or move solutions along a parameter homotopy.

    Args:
        system: a :class:`PolynomialSystem`, a list of equations (sympy or strings), or the
            path of a PHCpack file.
        executor: where the paths are tracked (:func:`aspect_dist.executor`); default this
            process, or the executor that ``backend``, ``workers`` and ``scheduler`` name, opened
            for this call alone: ``"serial"`` (this process), ``"processes"`` (a local pool),
            ``"dask"`` (a ``LocalCluster``, or the cluster at ``scheduler``), ``"mpi"`` (under
            ``mpiexec -n N``; rank 0 schedules).
        seed: seeds every random choice; the same seed gives the same result, bit for bit, on
            every backend and any number of workers.
        checkpoint: a file that records each finished task; a rerun resumes from it.
        start_system: ``"total_degree"`` (Bézout number of paths), ``"multihomogeneous"``
            (with ``variable_groups``, a partition of the variables by name, or else the best
            partition found), ``"polyhedral"`` (one path per unit of mixed volume, or of stable
            mixed volume where roots may have zero coordinates), or ``"auto"``: the one with
            the fewest paths (:mod:`.start.root_counts`; ``variable_groups`` then joins the
            partitions it compares).  The counts computed are in ``result.root_counts``.
        parameters: values of the system's parameters, for a total-degree or multi-homogeneous solve.
        start_solutions, start_parameters, target_parameters: a parameter homotopy that moves
            the solutions of the system at ``start_parameters`` to ``target_parameters``.
        tracker_options, endgame_options: override the defaults.
        max_paths: refuse a start system with more paths than this, before any work.
        progress: show a progress bar over paths (on a terminal).

    Returns:
        A :class:`SolveResult`; with an executor given, under MPI, None on the other ranks
        (with ``backend="mpi"`` the result on every rank, ``stats["rank"]`` telling which).

    Raises:
        SystemFormatError: the system is invalid (see :class:`PolynomialSystem`) or not square.
        InvalidInputError: another argument is invalid (a backend, a worker count, an
            unreachable scheduler, a checkpoint that is corrupt or belongs to another solve, a
            start system with more than ``max_paths`` paths).
        SolveError: a task kept failing; what was checkpointed stays in the checkpoint.
    """
    if executor is not None:
        check_executor(executor)
    # the roots are counted on the executor given (its workers search the mixed cells)
    counting = executor if executor is not None and executor.is_root else None
    system, plan = make_plan(system, seed=seed, start_system=start_system, variable_groups=variable_groups,
                             parameters=parameters, start_solutions=start_solutions,
                             start_parameters=start_parameters, target_parameters=target_parameters,
                             tracker_options=tracker_options, endgame_options=endgame_options,
                             max_paths=max_paths, executor=counting)
    return solve_plan(system, plan, executor=executor, backend=backend, workers=workers, scheduler=scheduler,
                      checkpoint=checkpoint, progress=progress)


def solve_plan(system: PolynomialSystem, plan: SolvePlan, *, executor=None, backend: str = "serial",
               workers: int | None = None, scheduler: str | None = None, checkpoint=None,
               progress: bool = False) -> SolveResult:
    """:func:`solve` with the plan :func:`make_plan` made (the command line validates the
    arguments, and counts the roots, before it opens an executor)."""

    def work(ex):
        started = time.perf_counter()
        results, stats = track_all(ex, plan, np.arange(plan.n_paths), checkpoint=checkpoint,
                                   progress="paths" if progress else None)
        result = SolveResult(system.variable_names, results[0], plan.seed, plan.start_system, plan.root_counts)
        result.stats = dict(stats, wall_seconds=time.perf_counter() - started)
        if plan.mixed_cell_seconds is not None:
            result.stats["mixed_cell_seconds"] = plan.mixed_cell_seconds
        return result

    return run_on(work, executor, backend, workers, scheduler, scheduled=checkpoint is not None or progress)


def track_all(ex, plan: SolvePlan, paths: np.ndarray, targets=None, checkpoint=None, progress=None, starts=None):
    """Every path of ``plan`` in ``paths`` — to each row of ``targets`` in turn, for a sweep,
    and from its own row of ``starts`` where given — tracked on ``ex``, then the suspect ones
    again with the conservative preset.

    Returns ``(results, stats)``: one list of path results per target (one list without
    targets), and the run's counts.
    """
    K = 1 if targets is None else len(targets)
    items = {"paths": np.tile(paths, K)}
    if targets is not None:
        items["targets"] = np.repeat(np.asarray(targets, dtype=np.complex128).reshape(K, -1), len(paths), axis=0)
    if starts is not None:
        items["starts"] = np.tile(np.asarray(starts, dtype=np.complex128).reshape(len(paths), -1), (K, 1))
    batch = Batch(TRACK, plan, items, {"preset": "default"}, checkpoint, progress)
    found = path_results(ex.gather(batch))
    groups = [found[k * len(paths):(k + 1) * len(paths)] for k in range(K)]
    suspects = [(k, p) for k, g in enumerate(groups) for p in suspect_paths(g)]
    redone = [[] for _ in range(K)]
    seconds = batch.stats.get("seconds", 0.0)
    if suspects:
        again = {"paths": np.array([p for _, p in suspects], dtype=np.int64)}
        if targets is not None:
            again["targets"] = items["targets"][[k * len(paths) for k, _ in suspects]]
        if starts is not None:
            again["starts"] = items["starts"][[k * len(paths) + list(paths).index(p) for k, p in suspects]]
        retrack = Batch(TRACK, plan, again, {"preset": "conservative"})
        for (k, _), r in zip(suspects, path_results(ex.gather(retrack))):
            redone[k].append(r)
        seconds += retrack.stats.get("seconds", 0.0)
    stats = {"backend": ex.name, "workers": ex.n_workers, "rank": ex.rank,
             "paths_tracked": batch.n_items - batch.stats.get("resumed", 0),
             "paths_resumed": batch.stats.get("resumed", 0), "paths_retracked": len(suspects),
             "tracking_seconds": seconds}
    return [settle(g, r) for g, r in zip(groups, redone)], stats


def _detours(ex, plan: SolvePlan, groups: list[list[PathResult]], targets: np.ndarray) -> None:
    """Each failed path of a sweep tracked again by way of a random complex point ``via``,
    in place in ``groups`` (one list of results per target): the straight segment from the
    start parameters to a target passed next to a point where two solutions meet, and a bent
    route — the parameter homotopy's γ trick — misses it; a route that ends on another path's
    root fails again (:func:`settle`).  Up to :data:`DETOURS` routes."""
    rng = np.random.default_rng([plan.seed, 3])
    p0 = plan.start_parameters
    for _ in range(DETOURS):
        failed = [(k, i) for k, g in enumerate(groups) for i, r in enumerate(g) if r.return_code is ReturnCode.FAILED]
        if not failed:
            return
        ends = targets[[k for k, _ in failed]]
        shift = rng.normal(size=len(p0)) + 1j * rng.normal(size=len(p0))
        via = (p0 + ends.mean(axis=0)) / 2 + shift * np.abs(ends - p0).max() / 2
        first, _ = track_all(ex, plan, np.array(sorted({groups[k][i].path_number for k, i in failed})), targets=[via])
        at_via = {r.path_number: r.solution for r in first[0] if r.return_code is ReturnCode.NONSINGULAR}
        again = [(k, i) for k, i in failed if groups[k][i].path_number in at_via]
        if not again:
            continue
        second = replace(plan, start_solutions=np.array([at_via[groups[k][i].path_number] for k, i in again]))
        items = {"paths": np.arange(len(again)), "targets": targets[[k for k, _ in again]],
                 "starts": np.repeat(via[None, :], len(again), axis=0)}
        redone = [[] for _ in groups]
        for (k, i), r in zip(again, path_results(ex.gather(Batch(TRACK, second, items, {"preset": "conservative"})))):
            redone[k].append(replace(r, path_number=groups[k][i].path_number))
        groups[:] = [settle(g, r) for g, r in zip(groups, redone)]


def sweep(system, start_solutions, start_parameters, targets, *, executor, seed: int = 0,
          tracker_options: TrackerOptions | None = None, variable_groups=None) -> list[SolveResult]:
    """The solutions at ``start_parameters`` moved to each row of ``targets``, as one batch of
    tasks on ``executor`` (every start to every target, with ``tracker_options`` if given, in
    the coordinates of ``variable_groups`` homogenized apart if given); one
    :class:`SolveResult` per target."""
    targets = np.asarray(targets, dtype=np.complex128).reshape(len(targets), -1)
    system, plan = make_plan(system, seed=seed, start_solutions=start_solutions,
                             start_parameters=start_parameters, target_parameters=targets[0],
                             tracker_options=tracker_options, variable_groups=variable_groups)
    groups, stats = track_all(executor, plan, np.arange(plan.n_paths), targets=targets)
    _detours(executor, plan, groups, targets)
    out = []
    for results in groups:
        result = SolveResult(system.variable_names, results, plan.seed, plan.start_system)
        result.stats = stats
        out.append(result)
    return out
