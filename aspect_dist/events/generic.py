"""Generic data per degree: each event curve's critical system solved once, for one random
surface of the degree, and every surface of that degree then moved from it.

The coefficient-parameter theorem (Morgan & Sommese 1989; Sommese & Wampler, *The Numerical
Solution of Systems of Polynomials*, ch. 7): the critical system of an event curve (App. C's
``P = 0, J v = 0, a · v = 1``, :func:`critical_system`) depends polynomially on the surface's
coefficients; a generic surface of degree ``d`` has some number ``N`` of isolated regular
solutions, and the ``N`` paths from a generic surface to *any* surface of degree ``d``, along a
generic complex path of surfaces, end at every isolated solution of its system.  So the start
system's paths (35,776 BKK paths for a quartic's tangent crossings) are paid once per degree
(:func:`precompute`), and each surface then costs ``2N`` paths (:func:`moved_critical_points`).

* The generic surface ``F_0`` has random integer coefficients (its systems are built exactly,
  and fast, in a polynomial ring); a random real point of the coefficient space lies off the
  proper algebraic set where the count drops, with probability one.  That it is generic is
  checked where a closed form is known: the parabolic curve's ``20 d (d - 2)^2`` critical points
  (the critical points of a generic linear form on the complete intersection of degrees ``d``
  and ``4 (d - 2)``, ``a b (a + b - 2)``).
* The path to a surface ``F_1`` is ``F_0 + τ (F_1 - F_0)``, with ``τ`` moving from 0 to a
  random complex ``τ_m`` and on to 1: a real segment could cross the discriminant, which meets
  the complex line of ``τ`` in finitely many points that a random complex detour misses.
* Completeness of the generic data: every start path accounted for (ending finite and regular,
  at infinity, or on a singular solution); a path lost is recovered by monodromy loops through
  random surfaces, which move most of the fibre, and the data is complete when as many new
  regular solutions are found as paths were lost.
* A formulation hash (of the systems built for a fixed integer surface) ties the data to the
  equations: data of another formulation is refused.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import msgpack
import numpy as np
import sympy
from sympy.polys.rings import ring

from ..continuation.polynomial import PolynomialSystem
from ..continuation.solve import solve, sweep
from ..continuation.start.root_counts import best_partition, partition_count
from ..curves.witness import CURVE_TRACKING, distinct_rows
from ..errors import InvalidInputError
from ..surfaces.implicit import XYZ
from .equations import EVENT_BUILDERS, MINIMUM_DEGREE

FORMAT = 1
SWEEP = 0                  # the sweep coordinate of every trace: x
TAU = sympy.Symbol("_tau")  # the homotopy's position between the generic surface and the target
COEFFICIENT_RANGE = 99     # the generic surface's coefficients: random integers in [-99, 99]
MONODROMY_LOOPS = 12       # loops without a new solution before a lost path counts as lost
PACKAGED = Path(__file__).resolve().parents[1] / "data"
# the critical points' counts known in closed form, for a generic surface of degree d
CLOSED_FORMS = {"parabolic": lambda d: 20 * d * (d - 2) ** 2}
CLOSED_FORMS_TEXT = {"parabolic": "20 d (d - 2)^2"}
# the sign changes of a curve's variables that map its points to points: V and -V are views of
# one event (with mu, nu, w, u changing sign with V, X_2 = X_1 + mu V and the others stay put)
MIRRORS = {"flecnodal": (1, 1, 1, -1, -1, -1), "tangent_crossing": (1, 1, 1, -1, -1, -1, -1),
           "cusp_crossing": (1, 1, 1, -1, -1, -1, -1, -1), "triple_point": (1, 1, 1, -1, -1, -1, -1, -1, -1, -1)}


def cache_folder() -> Path:
    """Where computed generic data is kept: ``$ASPECT_DIST_CACHE``, else the user's cache."""
    if os.environ.get("ASPECT_DIST_CACHE"):
        return Path(os.environ["ASPECT_DIST_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "aspect-dist"


def data_name(degree: int, seed: int) -> str:
    return f"generic-{degree}-{seed}.msgpack"


def generic_surface(degree: int, seed: int = 0) -> sympy.Expr:
    """The generic surface of ``degree``: every monomial of degree at most ``degree`` in ``x, y, z``
    with a random integer coefficient in ``[-99, 99]`` (drawn from ``degree`` and ``seed``)."""
    rng = np.random.default_rng([degree, seed])
    monomials = sorted(sympy.itermonomials(XYZ, degree), key=sympy.default_sort_key)
    return sympy.Add(*(int(c) * m for c, m in zip(rng.integers(-COEFFICIENT_RANGE, COEFFICIENT_RANGE + 1,
                                                                size=len(monomials)), monomials)))


def reference_surface(degree: int) -> sympy.Expr:
    """A fixed integer surface of ``degree``, on which the formulation is hashed."""
    monomials = sorted(sympy.itermonomials(XYZ, degree), key=sympy.default_sort_key)
    return sympy.Add(*((k % 7 - 3) * m for k, m in enumerate(monomials)))


def event_curves(degree: int) -> list[str]:
    """The event curves a surface of ``degree`` can have (:data:`MINIMUM_DEGREE`)."""
    return [name for name, d in MINIMUM_DEGREE.items() if degree >= d]


def _curve(name: str, F):
    """The :class:`~aspect_dist.events.equations.EventCurve` of ``F`` (its box does not matter
    to the critical points, complex as they are)."""
    return EVENT_BUILDERS[name](SimpleNamespace(F=F, box=(-np.ones(3), np.ones(3)), bounded=True))


def critical_system(equations, variables, sweep_index: int, a, parameters=()) -> PolynomialSystem:
    """App. C's critical system of the sweep coordinate on the curve ``equations = 0``:
    ``P = 0``, ``J v = 0`` (``J`` the Jacobian in the other variables) and ``a · v = 1``, in the
    variables then ``v``; built in a polynomial ring (the sympy Jacobian of a multilocal event
    costs seconds, tens of seconds with a parameter)."""
    n = len(equations)
    vs = sympy.symbols(f"_v0:{n}")
    gens = list(variables) + list(vs) + list(parameters)
    R = ring(gens, sympy.Poly(sympy.Add(*equations), *gens).domain.get_field())[0]
    P = [R(e) for e in equations]
    others = [R(v) for j, v in enumerate(variables) if j != sweep_index]
    V = [R(v) for v in vs]
    rows = [sum((p.diff(x) * v for x, v in zip(others, V)), R.zero) for p in P]
    patch = sum((sympy.Rational(float(c)).limit_denominator(10 ** 6) * v for c, v in zip(a, V)), R.zero) - 1
    polys = [sympy.Poly.from_dict(dict(p.terms()), *gens, domain=R.domain) for p in P + rows + [patch]]
    return PolynomialSystem.from_polys(polys, list(variables) + list(vs), list(parameters) or None)


def _patch(n: int, seed: int) -> np.ndarray:
    """The patch ``a`` of ``a · v = 1``, drawn from the seed alone."""
    return np.random.default_rng([seed, n, 7]).normal(size=n)


@functools.lru_cache(maxsize=None)
def formulation_hash(degree: int) -> str:
    """A hash of every event curve's critical system built for :func:`reference_surface`: the
    same formulation gives the same systems, exactly."""
    digest = hashlib.sha256()
    for name in event_curves(degree):
        curve = _curve(name, reference_surface(degree))
        system = critical_system(curve.equations, curve.variables, SWEEP, _patch(len(curve.equations), 0))
        digest.update(name.encode())
        for e in system.equations:
            digest.update(sympy.srepr(e.as_expr()).encode())
    return digest.hexdigest()[:16]


@dataclass
class CriticalData:
    """The critical points of one event curve's system at the generic surface.

    Attributes:
        variables: the curve's variables, then ``v``.
        solutions: ``(N, n)`` complex, every finite regular solution.
        paths: the start paths tracked, and how each ended (``nonsingular``, ``singular``,
            ``at_infinity``, ``failed``); ``recovered`` regular solutions found by monodromy
            for the failed ones.
        complete: every path accounted for.
        start_system, seconds: how it was solved.
    """

    variables: list
    solutions: np.ndarray
    paths: dict
    complete: bool
    start_system: str
    seconds: float
    how: str = ""

    def to_dict(self) -> dict:
        return {"variables": self.variables, "re": self.solutions.real.tolist(), "im": self.solutions.imag.tolist(),
                "paths": self.paths, "complete": self.complete, "start_system": self.start_system,
                "seconds": self.seconds, "how": self.how}

    @classmethod
    def from_dict(cls, d: dict) -> "CriticalData":
        X = np.array(d["re"], dtype=float) + 1j * np.array(d["im"], dtype=float)
        return cls(list(d["variables"]), X.reshape(-1, len(d["variables"])), dict(d["paths"]), bool(d["complete"]),
                   d["start_system"], float(d["seconds"]), d.get("how", ""))


@dataclass
class GenericData:
    """Generic data of one degree: the surface, the formulation it was computed for, and each
    event curve's :class:`CriticalData`."""

    degree: int
    seed: int
    formulation: str
    curves: dict = field(default_factory=dict)

    @property
    def surface(self) -> sympy.Expr:
        return generic_surface(self.degree, self.seed)

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        document = {"format": FORMAT, "degree": self.degree, "seed": self.seed, "formulation": self.formulation,
                    "curves": {k: c.to_dict() for k, c in self.curves.items()}}
        part = path.with_suffix(".part")
        part.write_bytes(msgpack.packb(document))
        part.replace(path)

    @classmethod
    def load(cls, path: Path) -> "GenericData":
        """Raises InvalidInputError: the file is not generic data, or is of another formulation."""
        try:
            d = msgpack.unpackb(Path(path).read_bytes(), strict_map_key=False)
            data = cls(int(d["degree"]), int(d["seed"]), str(d["formulation"]),
                       {k: CriticalData.from_dict(c) for k, c in d["curves"].items()})
            assert d["format"] == FORMAT
        except Exception as exc:
            raise InvalidInputError(f"generic data: {path} is not generic data of this version ({exc})") from exc
        expected = formulation_hash(data.degree)
        if data.formulation != expected:
            raise InvalidInputError(f"generic data: {path} was computed for another formulation of the event "
                                    f"systems ({data.formulation}, this one is {expected}); compute it again with "
                                    f"aspect-dist precompute --degree {data.degree}")
        return data


def find_generic_data(degree: int, seed: int = 0) -> GenericData | None:
    """The generic data of ``degree``: shipped with the package, or computed into the cache."""
    for folder in (PACKAGED, cache_folder()):
        path = folder / data_name(degree, seed)
        if path.exists():
            return GenericData.load(path)
    return None


def generic_system(curve, seed: int = 0) -> tuple[PolynomialSystem, list, int]:
    """The critical system :func:`precompute` solves for ``curve`` (an
    :class:`~aspect_dist.events.equations.EventCurve`), the variable groups of its
    multihomogeneous start and that start's number of paths.

    The start is multihomogeneous: the mixed cells of a dense system of this size are out of
    reach (a quartic's tangent crossings: 2.2 TiB of constraints).  Its partition is the
    curve's groups and ``v``, or the best one found where it has fewer paths (the same quartic:
    74,592 paths with ``mu`` among ``x, y, z``, against 92,448)."""
    system = critical_system(curve.equations, curve.variables, SWEEP, _patch(len(curve.equations), seed))
    groups = _groups(curve, system)
    compiled = system.compile()
    count = partition_count(compiled, [[system.variable_names.index(v) for v in g] for g in groups])
    best_count, best = best_partition(compiled)
    if best_count < count:
        count, groups = best_count, [[system.variable_names[j] for j in g] for g in best]
    return system, groups, count


def _accounted(result) -> dict:
    """How the paths of a solve ended, path by path."""
    kinds = [r.return_code.value for r in result.path_results]
    out = {k: kinds.count(k) for k in ("nonsingular", "singular", "at_infinity", "failed")}
    out["total"] = len(kinds)
    return out


def precompute(degree: int, *, executor, seed: int = 0, kinds=None, folder: Path | None = None, report=None) -> GenericData:
    """Solve every event curve's critical system at the generic surface of ``degree`` on
    ``executor``, and write the data (msgpack) after each curve into ``folder`` (default the
    cache, :func:`cache_folder`).  A run resumes: curves already in the file are kept, and each
    solve checkpoints its paths beside it.  Runs of one degree for different ``kinds`` (jobs
    side by side) merge their curves into the one file.

    Raises:
        InvalidInputError: ``degree`` is below 2, or ``kinds`` names a curve the degree rules out.
    """
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)) or degree < 2:
        raise InvalidInputError(f"degree: expected an integer >= 2, got {degree!r}")
    names = event_curves(degree) if kinds is None else [str(k) for k in kinds]
    wrong = [k for k in names if k not in event_curves(degree)]
    if wrong:
        raise InvalidInputError(f"kinds: {', '.join(wrong)} not among the event curves of degree {degree} "
                                f"({', '.join(event_curves(degree))})")
    folder = cache_folder() if folder is None else Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / data_name(degree, seed)
    data = GenericData.load(path) if path.exists() else GenericData(degree, seed, formulation_hash(degree))
    say = report or (lambda line: None)
    F0 = generic_surface(degree, seed)
    for name in names:
        if name in data.curves:
            say(f"{name}: kept from {path}")
            continue
        curve = _curve(name, F0)
        started = time.perf_counter()
        system, groups, count = generic_system(curve, seed)
        checkpoint = folder / f"{data_name(degree, seed)}.{name}.checkpoint"
        say(f"{name}: {count:,} start paths (multihomogeneous, {' | '.join(', '.join(g) for g in groups)})"
            + (f", resumed from {checkpoint}" if checkpoint.exists() else ""))
        result = solve(system, executor=executor, seed=seed, start_system="multihomogeneous", variable_groups=groups,
                       tracker_options=CURVE_TRACKING, checkpoint=checkpoint,
                       max_paths=10 ** 7)
        paths = _accounted(result)
        X = result.solutions(only_nonsingular=True)
        lost = paths["failed"] + paths["nonsingular"] - len(X)   # failed, or ending where another path did
        if name in MIRRORS:
            mirrors = _mirror_images(system, X, MIRRORS[name], _patch(len(curve.equations), seed))
            paths["mirrored"] = len(mirrors)     # reached by a path taken for one at infinity
            X = np.concatenate([X, mirrors])
        expected = CLOSED_FORMS[name](degree) if name in CLOSED_FORMS else None
        how = "every start path accounted for" if not lost else f"{lost} paths lost"
        if paths.get("mirrored"):
            how += (f"; {paths['mirrored']} points added as the mirror images (V -> -V) of others, each "
                    f"reached by a path that was taken for one at infinity")
        complete = lost == 0
        if lost and len(X) != expected:
            more = _monodromy(X, F0, name, executor, seed, expected, say)
            paths["recovered"] = len(more)
            X = np.concatenate([X, more])
            how += f", {len(more)} points recovered by monodromy loops through random surfaces"
            complete = len(more) >= lost
        if expected is not None:
            how += f"; the closed form {CLOSED_FORMS_TEXT[name]} gives {expected}"
            complete = len(X) == expected      # every regular solution, whatever became of a lost path
        data.curves[name] = CriticalData(system.variable_names, X, paths, complete, result.start_system,
                                         time.perf_counter() - started, how)
        data = _merged_save(data, path)
        if checkpoint.exists():
            checkpoint.unlink()
        say(f"{name}: {len(X)} critical points from {paths['total']} paths ({result.start_system}; "
            f"{paths['at_infinity']} at infinity, {paths['singular']} singular, {paths['failed']} failed) "
            f"in {time.perf_counter() - started:.0f} s")
    return data


def _merged_save(data: GenericData, path: Path) -> GenericData:
    """``data`` written to ``path`` with the curves that another run of the same degree and seed
    (a job for other kinds) wrote there meanwhile, under a lock beside it; what was written."""
    with open(path.with_name(path.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():
            data.curves = {**GenericData.load(path).curves, **data.curves}
        data.save(path)
    return data


def _segments(F_from, F_to, name: str, seed: int, key) -> tuple[PolynomialSystem, complex, list]:
    """The critical system along ``F_from + τ (F_to - F_from)`` and the random complex ``τ_m``
    the path detours by.  ``F_to`` is first scaled to the size of ``F_from``'s coefficients (the
    same surface): the systems are homogeneous in them, of degree up to 4, and a path along
    which they shrink a hundredfold would shrink its equations 10^8 times, below the tracker's
    tolerances."""
    size = lambda F: max(abs(c) for c in sympy.Poly(F, *XYZ).coeffs())
    F_to = sympy.expand(F_to * sympy.Rational(size(F_from)) / sympy.Rational(size(F_to)))
    F = sympy.expand(F_from + TAU * (F_to - F_from))
    curve = _curve(name, F)
    system = critical_system(curve.equations, curve.variables, SWEEP, _patch(len(curve.equations), seed), [TAU])
    rng = np.random.default_rng(key)
    tau_m = complex(0.5 + rng.uniform(-0.2, 0.2), rng.choice([-1, 1]) * rng.uniform(0.3, 0.6))
    return system, tau_m, _groups(curve, system)


def _moved(system, X, tau_m: complex, executor, seed: int, groups):
    """The solutions ``X`` at ``τ = 0`` moved to ``τ = 1`` by way of ``τ_m``, in the coordinates
    of the variable ``groups`` homogenized apart: the result at 1, and the paths lost on the way
    to ``τ_m`` (where every point is generic)."""
    if not len(X):
        return None, 0
    options = dict(executor=executor, seed=seed, tracker_options=CURVE_TRACKING, variable_groups=groups)
    (middle,) = sweep(system, X, [0], [[tau_m]], **options)
    Y = middle.solutions(only_nonsingular=True)
    (end,) = sweep(system, Y, [tau_m], [[1]], **options)
    return end, len(X) - len(Y)


def _groups(curve, system) -> list:
    """The variable groups of a critical system: the curve's, then ``v``."""
    return [list(g) for g in curve.groups] + [system.variable_names[len(curve.variables):]]


def _monodromy(X, F0, name: str, executor, seed: int, expected: int | None, say=None) -> np.ndarray:
    """New regular solutions of the generic system found by monodromy: loops ``0 → p_1 → p_2 → 0``
    of random complex points in the plane of surfaces ``F_0 + α G_a + β G_b`` (``G_a, G_b``
    random integer surfaces; a generic plane section of the coefficient space carries its
    whole monodromy group, by Zariski's theorem), until :data:`MONODROMY_LOOPS` loops in a row
    find none, or ``expected`` points are known; ``say`` gets a line per loop."""
    degree = sympy.Poly(F0, *XYZ).total_degree()
    alpha, beta = sympy.symbols("_alpha _beta")
    Ga, Gb = (generic_surface(degree, 1000 * (seed + 1) + k) for k in (1, 2))
    curve = _curve(name, sympy.expand(F0 + alpha * Ga + beta * Gb))
    system = critical_system(curve.equations, curve.variables, SWEEP, _patch(len(curve.equations), seed),
                             [alpha, beta])
    rng = np.random.default_rng([seed, degree, 11])
    known = np.array(X)
    found = np.zeros((0, known.shape[1]), dtype=complex)
    quiet = loops = 0
    while quiet < MONODROMY_LOOPS and (expected is None or len(known) < expected):
        loops += 1
        loop = [np.zeros(2, complex)] + [rng.normal(size=2) + 1j * rng.normal(size=2) for _ in range(2)]
        Y = known
        for start, target in zip(loop, loop[1:] + loop[:1]):
            if not len(Y):
                break
            (end,) = sweep(system, Y, start, [target], executor=executor, seed=seed, tracker_options=CURVE_TRACKING,
                           variable_groups=_groups(curve, system))
            Y = end.solutions(only_nonsingular=True)
        new = _new_rows(Y, known)
        known = np.concatenate([known, new])
        found = np.concatenate([found, new])
        quiet = 0 if len(new) else quiet + 1
        if say:
            say(f"{name}: monodromy loop {loops}: {len(new)} new, {len(known)} points known"
                + (f" of {expected}" if expected is not None else ""))
    return found


def _mirror_images(system: PolynomialSystem, X: np.ndarray, signs, a) -> np.ndarray:
    """The images of the solutions ``X`` of the critical system under the sign changes
    ``signs`` of the curve's variables (:data:`MIRRORS`) that are not among them, refined by
    Newton's method: the null vector ``v`` of ``J`` in the other variables changes sign with
    them and is scaled back onto ``a · v = 1``."""
    signs = np.asarray(signs, dtype=float)
    m = len(signs)
    Y = np.array(X, dtype=complex)
    Y[:, :m] *= signs
    v = Y[:, m:] * np.delete(signs, SWEEP)
    Y[:, m:] = v / (v @ np.asarray(a))[:, None]
    Y = _new_rows(Y, X)
    compiled = system.compile()
    for _ in range(4):
        F, J = compiled.evaluate(Y)
        Y = Y - np.linalg.solve(J, F[..., None])[..., 0] if len(Y) else Y
    F, _ = compiled.evaluate(Y)
    return Y[np.abs(F).max(axis=1, initial=0) < 1e-8 * (1 + np.abs(Y).max(axis=1))]


def _new_rows(Y: np.ndarray, known: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """The distinct rows of ``Y`` farther than ``tol`` (relative) from every row of ``known``."""
    Y = distinct_rows(Y)
    if not len(known) or not len(Y):
        return Y
    scale = 1 + np.abs(known).max()
    d = np.abs(Y[:, None, :] - known[None, :, :]).max(axis=2).min(axis=1)
    return Y[d > tol * scale]


def moved_critical_points(F, name: str, data: GenericData, executor, seed: int = 0):
    """The critical points of the event curve ``name`` of the surface ``F = 0`` (of the data's
    degree), moved from the generic data: ``(points, stats)``, ``points (m, n + 1)`` complex
    (the curve's variables; every isolated solution, singular ones included), ``stats`` the
    paths and how they ended.  Complete when the data is complete and no path was lost on the
    way to ``τ_m`` (where the surface is generic); at ``τ = 1`` a path may end at infinity (the
    target meets the plane at infinity specially) or on a singular or positive-dimensional
    part of the target's system, both of which the coefficient-parameter theorem allows."""
    if name not in data.curves:
        raise InvalidInputError(f"generic data: no {name} curve in the data of degree {data.degree}")
    generic = data.curves[name]
    system, tau_m, groups = _segments(data.surface, F, name, data.seed, [data.seed, 0, 99])
    if system.variable_names != generic.variables:
        raise InvalidInputError(f"generic data: the {name} system's variables {system.variable_names} are not "
                                f"the data's {generic.variables}")
    end, lost = _moved(system, generic.solutions, tau_m, executor, seed, groups)
    n = (len(generic.variables) + 1) // 2          # the curve's n + 1 variables, then its n unknowns v
    points = end.solutions()[:, :n] if end is not None else np.zeros((0, n), complex)
    stats = {"paths": 2 * len(generic.solutions) - lost, "generic_points": len(generic.solutions),
             "lost_to_generic": lost, **({} if end is None else _accounted(end)),
             "complete": bool(generic.complete and lost == 0 and (end is None or end.n_failed == 0))}
    return points, stats
