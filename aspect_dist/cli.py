"""The ``aspect-dist`` command line (also ``python -m aspect_dist``).

Every error the user can cause prints one line, ``aspect-dist: error: ...``, and exits with 2.
This is the one place that chooses an executor: each command opens one (``--backend``,
``--workers``, ``--scheduler``) and every solve, march and aspect of the command runs on it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

from .errors import AspectDistError, InvalidInputError

EXIT_USAGE = 2
EXIT_CHECKS = 1          # a graph was computed and written, but failed a check of what geometry forces
# every float a user or a script prints, negative ones included (argparse alone takes "-5.2e-07"
# for an option): the command line has no option that looks like a negative number
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):
        self.exit(EXIT_USAGE, f"aspect-dist: error: {message}\n")


def _integer_at_least(minimum: int, what: str):
    """An argparse type: an integer of at least ``minimum``."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {what} integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected a {what} integer, got {value}")
        return value

    return parse


_positive_int = _integer_at_least(1, "positive")
_seed = _integer_at_least(0, "non-negative")


def build_parser() -> argparse.ArgumentParser:
    from scheduler import BACKENDS

    parser = _Parser(prog="aspect-dist", description="Exact aspect graphs of algebraic surfaces "
                     "by distributed homotopy continuation.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    solve = sub.add_parser("solve", help="solve a polynomial system given in PHCpack format",
                           description="Solve a square polynomial system by homotopy continuation.")
    solve.add_argument("file", metavar="FILE",
                       help="a PHCpack-format file, or the name of a built-in system (e.g. cyclic5)")
    solve.add_argument("--backend", choices=BACKENDS, default="serial", help="where paths are tracked")
    solve.add_argument("--workers", type=_positive_int, default=None, help="number of workers")
    solve.add_argument("--scheduler", metavar="ADDR", default=None,
                       help="address of a running dask scheduler (tcp://HOST:PORT)")
    solve.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")
    solve.add_argument("--start-system", choices=("total_degree", "multihomogeneous", "polyhedral", "auto"), default="auto")
    solve.add_argument("--max-paths", type=_positive_int, default=None,
                       help="refuse a start system with more paths (default 10,000,000)")
    solve.add_argument("--groups", metavar="GROUPS", default=None,
                       help="variable groups for a multihomogeneous start, e.g. 'x,y;z'")
    solve.add_argument("--checkpoint", metavar="PATH", default=None,
                       help="record finished tasks in PATH; rerunning the command resumes from it")
    solve.add_argument("--json", metavar="OUT", default=None, help="write the result as JSON ('-': stdout)")

    curve = sub.add_parser("curve", help="trace the real curve of n equations in n + 1 unknowns",
                           description="Trace every real branch of a curve inside a box (Sect. 3.1).")
    curve.add_argument("equations", metavar="EQ", nargs="+", help="a polynomial equation (string)")
    curve.add_argument("--vars", required=True, help="the n + 1 unknowns, comma separated (x,y,z)")
    curve.add_argument("--box", nargs=2, type=float, required=True, metavar=("LO", "HI"),
                       help="trace inside [LO, HI]^(n+1)")
    curve.add_argument("--direction", default=None, help="the sweep variable (default: the first)")
    curve.add_argument("--backend", choices=BACKENDS, default="serial", help="where the solves run")
    curve.add_argument("--workers", type=_positive_int, default=None, help="number of workers")
    curve.add_argument("--scheduler", metavar="ADDR", default=None, help="a running dask scheduler")
    curve.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")
    curve.add_argument("--json", metavar="OUT", default=None, help="write the graph as JSON ('-': stdout)")

    events = sub.add_parser("events", help="trace the visual events of a surface",
                            description="Trace every visual event curve of a smooth algebraic surface, on "
                            "the surface and on the view sphere (Sect. 2, 3.1; App. B).")
    events.add_argument("surface", metavar="SURFACE",
                        help="an implicit polynomial in x, y, z, a built-in surface name (e.g. torus, "
                        "torus-rational) or a JSON file {\"implicit\": F, \"box\": [LO, HI]} or {\"parametric\": "
                        "[X, Y, Z], \"parameters\": [\"u\", \"v\"], \"domain\": [[u_lo, u_hi], [v_lo, v_hi]]} (without "
                        "a domain: a closed rational surface)")
    events.add_argument("--out", required=True, metavar="DIR", help="write DIR/events.json and DIR/events.png")
    events.add_argument("--box", nargs=2, type=float, default=None, metavar=("LO", "HI"),
                        help="study the surface inside [LO, HI]^3 (needed when it is not bounded)")
    events.add_argument("--kinds", default=None,
                        help="the event curves to trace, comma separated (default all: parabolic, flecnodal, "
                        "tangent_crossing, cusp_crossing, triple_point)")
    events.add_argument("--critical", choices=("sampled", "exact", "solve", "monodromy", "generic"), default="sampled",
                        help="find the critical points of each event curve from slices (default) or by "
                        "solving the critical system (exact, with sections moved from witness sets; much "
                        "slower for tangent crossings; 'solve' is its earlier name), or the same points by "
                        "monodromy from a witness set, stopped by a trace test, or moved from the generic "
                        "data of the surface's degree (generic; see precompute), also with sections moved "
                        "from witness sets")
    events.add_argument("--backend", choices=BACKENDS, default="serial", help="where the solves run")
    events.add_argument("--workers", type=_positive_int, default=None, help="number of workers")
    events.add_argument("--scheduler", metavar="ADDR", default=None, help="a running dask scheduler")
    events.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")

    graph = sub.add_parser("graph", help="compute the aspect graph of a solid bounded by a surface",
                           description="The exact aspect graph under orthographic projection (Sect. 3): "
                           "visual events, occlusion, view sphere regions, aspects; writes "
                           "DIR/aspect_graph.json, DIR/aspect_graph.graphml, figures and the interactive "
                           "viewer DIR/aspect_graph.html.")
    graph.add_argument("surface", metavar="SURFACE", help="as for events; a parametric surface must be closed "
                       "(no domain)")
    graph.add_argument("--out", required=True, metavar="DIR", help="the directory to write into")
    graph.add_argument("--transparent", action="store_true", help="keep the occluded events (a transparent object)")
    graph.add_argument("--kinds", default=None, help="the event curves to trace (default all)")
    graph.add_argument("--critical", choices=("sampled", "exact", "solve", "monodromy", "generic"), default="sampled",
                       help="how the event curves' critical points are found (see events)")
    graph.add_argument("--events", metavar="FILE", default=None,
                       help="reuse the events of an earlier run (its events.json or aspect_graph.json)")
    graph.add_argument("--backend", choices=BACKENDS, default="serial", help="where the solves and aspects run")
    graph.add_argument("--workers", type=_positive_int, default=None, help="number of workers")
    graph.add_argument("--scheduler", metavar="ADDR", default=None, help="a running dask scheduler")
    graph.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")

    precompute = sub.add_parser("precompute", help="solve the event systems of a generic surface of a degree",
                                description="Solve every event curve's critical system for the generic surface "
                                "of a degree (random integer coefficients, drawn from the degree and the seed), "
                                "once; graph and events --critical generic then move every surface of that "
                                "degree from it.  Writes generic-DEGREE-SEED.msgpack into the cache folder "
                                "($ASPECT_DIST_CACHE, else ~/.cache/aspect-dist) or --out; a run that stops "
                                "resumes from its checkpoints.")
    precompute.add_argument("--degree", type=_integer_at_least(2, "degree >= 2: an"), required=True,
                            help="the surfaces' degree")
    precompute.add_argument("--kinds", default=None, help="the event curves (default all the degree has)")
    precompute.add_argument("--out", metavar="DIR", default=None, help="the folder to write into")
    precompute.add_argument("--backend", choices=BACKENDS, default="serial", help="where the paths run")
    precompute.add_argument("--workers", type=_positive_int, default=None, help="number of workers")
    precompute.add_argument("--scheduler", metavar="ADDR", default=None, help="a running dask scheduler")
    precompute.add_argument("--seed", type=_seed, default=0, help="which generic surface (default 0)")

    aspect = sub.add_parser("aspect", help="print the aspect of a surface seen from one direction",
                            description="The aspect (contour structure) seen along a viewing direction, as JSON.")
    aspect.add_argument("surface", metavar="SURFACE", help="as for graph")
    aspect.add_argument("--view", nargs=3, type=float, required=True, metavar=("X", "Y", "Z"),
                        help="the viewing direction (rays travel along it)")
    aspect.add_argument("--transparent", action="store_true", help="draw the hidden contour too")
    aspect.add_argument("--seed", type=_seed, default=0, help="random seed (default 0)")

    locate = sub.add_parser("locate", help="print the region of an aspect graph containing a view",
                            description="The id of the region of DIR/aspect_graph.json containing a view.")
    locate.add_argument("graph", metavar="GRAPH", help="an aspect_graph.json written by aspect-dist graph")
    locate.add_argument("view", nargs=3, type=float, metavar="X", help="the viewing direction X Y Z")

    view = sub.add_parser("view", help="open the interactive viewer of an aspect graph",
                          description="Open DIR/aspect_graph.html (written by graph; built from "
                          "DIR/aspect_graph.json if missing) in a web browser, or print where it is.")
    view.add_argument("directory", metavar="DIR", help="the --out directory of aspect-dist graph")
    view.add_argument("--no-browser", action="store_true", help="only print the viewer's path")
    return parser


def load_surface(text: str, box=None, seed: int = 0):
    """A surface from the command line: a built-in name, a JSON file (implicit or parametric, see
    :func:`parametric_from_spec`), or an implicit polynomial."""
    from .surfaces.examples import RATIONAL_SURFACES, SURFACES, example_surface
    from .surfaces.implicit import ImplicitSurface

    if text in RATIONAL_SURFACES:
        return example_surface(text, seed)
    if text in SURFACES:
        if box is None:
            return example_surface(text, seed)
        return ImplicitSurface(SURFACES[text][0], box=box, name=text, seed=seed)
    path = Path(text)
    if text.endswith(".json"):
        try:
            spec = json.loads(path.read_text())
        except OSError as exc:
            raise InvalidInputError(f"SURFACE: cannot read {text!r}: {exc.strerror}") from None
        except json.JSONDecodeError as exc:
            raise InvalidInputError(f"SURFACE: {text!r} is not valid JSON ({exc.msg}, line {exc.lineno})") from None
        if isinstance(spec, dict) and "parametric" in spec:
            return parametric_from_spec(spec, path.stem, seed, text)
        if not isinstance(spec, dict) or not isinstance(spec.get("implicit"), str):
            raise InvalidInputError(f"SURFACE: {text!r} must hold an object with an \"implicit\" polynomial or "
                                    "a \"parametric\" surface")
        return ImplicitSurface(spec["implicit"], box=box if box is not None else spec.get("box"),
                               name=spec.get("name", path.stem), seed=seed, symmetries=spec.get("symmetries"))
    return ImplicitSurface(text, box=box, seed=seed)


def parametric_from_spec(spec: dict, name: str, seed: int, source: str):
    """``{"parametric": [X, Y, Z], "parameters": ["u", "v"], "domain": [[u_lo, u_hi], [v_lo, v_hi]]}``:
    a :class:`~aspect_dist.surfaces.parametric.ParametricSurface` patch over the domain, or without a
    domain a closed :class:`~aspect_dist.surfaces.rational.RationalSurface`.  ``parameters`` (default
    ``u, v``) name the two parameters the coordinates use."""
    import sympy

    from .continuation.polynomial import parse_polynomial
    from .surfaces.parametric import UV, ParametricSurface
    from .surfaces.rational import RationalSurface

    coords, names = spec["parametric"], spec.get("parameters", ["u", "v"])
    if not (isinstance(coords, list) and len(coords) == 3 and all(isinstance(c, str) for c in coords)):
        raise InvalidInputError(f"SURFACE: {source!r}: \"parametric\" must be three expressions [X, Y, Z], "
                                f"got {coords!r}")
    if not (isinstance(names, list) and len(names) == 2 and all(isinstance(n, str) and n.isidentifier()
                                                                 for n in names) and names[0] != names[1]):
        raise InvalidInputError(f"SURFACE: {source!r}: \"parameters\" must be two distinct names, got {names!r}")
    rename = {sympy.Symbol(n): s for n, s in zip(names, UV)}
    exprs = []
    for k, c in zip("XYZ", coords):
        e = parse_polynomial(c, label=f"surface: coordinate {k}").subs(rename, simultaneous=True)
        extra = sorted(map(str, e.free_symbols - set(UV)))
        if extra:
            raise InvalidInputError(f"SURFACE: {source!r}: coordinate {k} uses {', '.join(extra)}, which is not "
                                    f"among the parameters {', '.join(names)}")
        exprs.append(e)
    label = spec.get("name", name)
    if spec.get("domain") is None:
        return RationalSurface(*exprs, name=label, seed=seed, symmetries=spec.get("symmetries"))
    return ParametricSurface(*exprs, spec["domain"], name=label, seed=seed)


def _load_system(file: str):
    from .continuation.examples import example_names, example_system
    from .continuation.phc import read_phc

    path = Path(file)
    if path.exists():
        return read_phc(path)
    if file in example_names():
        return example_system(file)
    raise InvalidInputError(f"FILE: no such file {file!r} (built-in systems: {', '.join(example_names())})")


def _emit_json(target: str | None, document: str) -> bool:
    """Write ``document`` to the ``--json`` target; True when it went to standard output (then
    nothing else may be printed there)."""
    if target == "-":
        print(document)
        return True
    if target is not None:
        try:
            Path(target).write_text(document + "\n")
        except OSError as exc:
            raise InvalidInputError(f"--json: cannot write {target!r}: {exc.strerror}") from exc
    return False


def _on_executor(args, work) -> int:
    """``work(executor)`` on the executor the arguments name, opened for the whole command;
    under MPI only rank 0 runs it (the other ranks serve its tasks, then return 0).  A local
    dask cluster starts while ``work`` reads its input: an error there is printed at once, and
    the command returns once the cluster, waited for, is stopped."""
    from scheduler import open_executor

    with open_executor(args.backend, args.workers, args.scheduler) as ex:
        if ex.is_root:
            try:
                return work(ex)
            except AspectDistError as exc:
                return _error(exc)
    return 0


def _error(exc: AspectDistError) -> int:
    print(f"aspect-dist: error: {exc}", file=sys.stderr, flush=True)
    return EXIT_USAGE


def _solve(args) -> int:
    from .continuation.solve import MAX_PATHS, make_plan, solve_plan

    groups = None
    if args.groups is not None:
        groups = [[v.strip() for v in g.split(",") if v.strip()] for g in args.groups.split(";")]
    system = _load_system(args.file)
    started = time.perf_counter()
    max_paths = MAX_PATHS if args.max_paths is None else args.max_paths
    system.require_square()          # a system that is not square is refused before any executor starts

    def work(ex):                     # the roots are counted on the executor (its workers search the mixed cells)
        counted, plan = make_plan(system, seed=args.seed, start_system=args.start_system, variable_groups=groups,
                                  max_paths=max_paths, executor=ex)
        return _report_solve(args, started, solve_plan(counted, plan, executor=ex, checkpoint=args.checkpoint,
                                                       progress=True))

    return _on_executor(args, work)


def _report_solve(args, started: float, result) -> int:
    elapsed = time.perf_counter() - started
    if not _emit_json(args.json, result.to_json()):
        s, st = result.summary(), result.stats
        resumed = f", {st['paths_resumed']} resumed from the checkpoint" if st.get("paths_resumed") else ""
        counting = f", {st['mixed_cell_seconds']:.2f} s of them for mixed cells" if "mixed_cell_seconds" in st else ""
        print(f"{args.file}: {s['paths']} paths ({result.start_system.replace('_', '-')} start) in {elapsed:.2f} s"
              f"{counting}, {st['tracking_seconds']:.2f} s tracking, on {st['backend']} "
              f"({st['workers']} worker{'s' if st['workers'] > 1 else ''}{resumed}) — {s['nonsingular']} "
              f"nonsingular, {s['singular']} singular, {s['real']} real solutions; {s['at_infinity']} paths "
              f"at infinity, {s['failed']} failed")
        print(json.dumps(s))
    return 0


def _curve(args) -> int:
    from .curves.trace import trace_curve

    variables = [v.strip() for v in args.vars.split(",") if v.strip()]
    return _on_executor(args, lambda ex: _report_curve(args, trace_curve(
        args.equations, variables, tuple(args.box), direction=args.direction, executor=ex, seed=args.seed)))


def _report_curve(args, graph) -> int:
    if _emit_json(args.json, graph.to_json()):
        return 0
    degrees = graph.degrees()
    print(f"{len(graph.nodes)} nodes ({', '.join(f'{n.kind} of degree {d}' for n, d in zip(graph.nodes, degrees))}), "
          f"{len(graph.arcs)} arcs, {graph.n_components} component(s)")
    return 0


def _events(args) -> int:
    from .events.tracing import visual_events

    kinds = None if args.kinds is None else [k.strip() for k in args.kinds.split(",") if k.strip()]
    out = _output_directory(args.out)

    def work(ex):                     # the surface is read and proved smooth while a cluster starts
        surface = load_surface(args.surface, None if args.box is None else tuple(args.box), args.seed)
        started = time.perf_counter()
        stats: dict = {}
        return _write_events(args, out, surface, started, visual_events(
            surface, kinds=kinds, critical=args.critical, executor=ex, seed=args.seed, stats=stats,
            report=lambda line: print(line, file=sys.stderr, flush=True)), stats)

    return _on_executor(args, work)


def _write_events(args, out: Path, surface, started: float, events, stats) -> int:
    from .events.tracing import completeness, events_to_json
    from .pictures.figures import events_figure

    (out / "events.json").write_text(events_to_json(surface, events, completeness(stats, args.critical)) + "\n")
    figure = events_figure(surface, events, out / "events.png")
    counts: dict = {}
    for e in events:
        counts[e.kind] = counts.get(e.kind, 0) + 1
    print(f"{surface.name}: {len(events)} event arcs ({', '.join(f'{n} {k}' for k, n in counts.items()) or 'none'}) "
          f"in {time.perf_counter() - started:.1f} s; wrote {out / 'events.json'} and {figure}")
    return 0


def _output_directory(text: str) -> Path:
    out = Path(text)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"--out: cannot create {text!r}: {exc.strerror}") from None
    return out


def _graph(args) -> int:
    from .continuation.plain import read_json
    from .events.tracing import load_events
    from .graph.aspect_graph import aspect_graph

    kinds = None if args.kinds is None else [k.strip() for k in args.kinds.split(",") if k.strip()]
    out = _output_directory(args.out)

    def work(ex):                     # the surface is read and proved smooth while a cluster starts
        surface = load_surface(args.surface, None, args.seed)
        events = None if args.events is None else load_events(args.events)
        complete = None if args.events is None else read_json(args.events, "events").get("completeness")
        started = time.perf_counter()
        return _write_graph(args, out, surface, started, aspect_graph(
            surface, opaque=not args.transparent, executor=ex, seed=args.seed, kinds=kinds, critical=args.critical,
            events=events, completeness=complete, report=lambda line: print(line, file=sys.stderr, flush=True)), ex)

    return _on_executor(args, work)


def _write_graph(args, out: Path, surface, started: float, graph, ex) -> int:
    from .pictures.figures import aspects_figure, events_figure, regions_figure
    from .pictures.viewer import write_viewer

    written = graph.write(out)
    written.append(events_figure(surface, graph.events, out / "surface.png"))
    written.append(regions_figure(graph, out / "regions.png"))
    written.append(aspects_figure(surface, graph, out / "aspects.png", executor=ex))
    written.append(write_viewer(graph, surface, out / "aspect_graph.html", executor=ex))
    from .graph.checks import CHECKS, failures

    keys = {r.aspect.key for r in graph.regions}
    timings = ", ".join(f"{k} {v:.1f} s" for k, v in graph.timings.items())
    failed = [k for k in CHECKS if not graph.checks[k]["passed"]]
    checks = f"checks FAILED ({', '.join(failed)})" if failed else f"checks passed ({', '.join(CHECKS)})"
    print(f"{surface.name} ({'opaque' if graph.opaque else 'transparent'}): {len(graph.regions)} regions, "
          f"{len(keys)} distinct aspects, {len(graph.edges)} adjacencies, {checks} in "
          f"{time.perf_counter() - started:.1f} s ({timings}); wrote {', '.join(str(p) for p in written)}")
    c = graph.completeness
    if c is not None:
        print(f"critical points {c['critical_points']}, traces {'' if c['traces_proved_complete'] else 'not '}"
              f"proved complete, {c['certified_points']} points certified, {c['uncertified_points']} not")
    for line in failures(graph.checks):
        print(f"aspect-dist: check failed: {line}", file=sys.stderr)
    return 0 if graph.checks["passed"] else EXIT_CHECKS


def _precompute(args) -> int:
    from .events.generic import precompute

    kinds = None if args.kinds is None else [k.strip() for k in args.kinds.split(",") if k.strip()]
    started = time.perf_counter()

    def work(ex):
        data = precompute(args.degree, executor=ex, seed=args.seed, kinds=kinds,
                          folder=None if args.out is None else Path(args.out),
                          report=lambda line: print(line, file=sys.stderr, flush=True))
        for name, c in data.curves.items():
            print(f"{name}: {len(c.solutions)} critical points, {c.paths['total']} paths, "
                  f"{'complete' if c.complete else 'NOT proved complete'} ({c.how})")
        print(f"degree {args.degree}, seed {args.seed}, formulation {data.formulation}: "
              f"{time.perf_counter() - started:.1f} s")
        return 0

    return _on_executor(args, work)


def _aspect(args) -> int:
    from .graph.contour import aspect_at

    surface = load_surface(args.surface, None, args.seed)
    print(json.dumps(aspect_at(surface, args.view, opaque=not args.transparent, seed=args.seed).to_dict()))
    return 0


def _locate(args) -> int:
    from .graph.aspect_graph import AspectGraph

    print(AspectGraph.read(args.graph).locate(args.view))
    return 0


def _view(args) -> int:
    from .graph.aspect_graph import AspectGraph
    from .pictures.viewer import write_viewer
    from .surfaces.rational import surface_from_dict

    directory = Path(args.directory)
    if not directory.is_dir():
        raise InvalidInputError(f"DIR: {args.directory!r} is not a directory")
    page = directory / "aspect_graph.html"
    if not page.exists():
        if not (directory / "aspect_graph.json").exists():
            raise InvalidInputError(f"DIR: {args.directory!r} holds neither aspect_graph.html nor aspect_graph.json "
                                    "(write them with aspect-dist graph ... --out DIR)")
        graph = AspectGraph.read(directory / "aspect_graph.json")
        write_viewer(graph, surface_from_dict(graph.surface), page)
        print(f"wrote {page}")
    if not args.no_browser and _open_in_browser(page):
        print(f"opened {page.resolve()} in a web browser")
    else:
        print(f"the viewer is {page.resolve()}; open it in a web browser (it needs no network)")
    return 0


def _open_in_browser(page: Path) -> bool:
    """Open ``page`` in the default browser where there is a screen to show it on."""
    import os
    import webbrowser

    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return False
    try:
        return webbrowser.open(page.resolve().as_uri())
    except webbrowser.Error:
        return False


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "solve":
            return _solve(args)
        if args.command == "curve":
            return _curve(args)
        if args.command == "events":
            return _events(args)
        if args.command == "graph":
            return _graph(args)
        if args.command == "precompute":
            return _precompute(args)
        if args.command == "aspect":
            return _aspect(args)
        if args.command == "locate":
            return _locate(args)
        if args.command == "view":
            return _view(args)
    except AspectDistError as exc:
        return _error(exc)
    except KeyboardInterrupt:
        print("aspect-dist: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:         # the reader of our output went away (e.g. `| head`)
        sys.stderr.close()
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
