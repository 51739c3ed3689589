"""Shared fixtures (reference data, a dask cluster, the torus's events, the examples' aspect
graphs) and the skip of the ``mpi`` tests where ``mpiexec`` is missing."""

from __future__ import annotations

import collections
from pathlib import Path

import pytest
from helpers import DATA, events_of, find_tool, start_cluster, stop


def pytest_configure(config):
    """Under pytest-xdist, compile the numba kernels once, here, before the workers start: on a
    fresh clone there is no cache yet, and each worker, and each pool process started before the
    cache is written, would compile them again (about 40 s of a core each)."""
    if getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput"):
        from aspect_dist.continuation.tasks import warm_up

        warm_up()


def pytest_runtest_setup(item):
    if item.get_closest_marker("mpi") and find_tool("mpiexec") is None:
        pytest.skip("mpiexec not found beside this Python or on the PATH")


@pytest.fixture
def data_dir() -> Path:
    return DATA


@pytest.fixture
def quick_connect(monkeypatch):
    """Connections to a dask scheduler give up after 2 s (for tests of an address where none
    listens, which would otherwise wait the full connect timeout)."""
    monkeypatch.setattr("workers.dask_backend.CONNECT_TIMEOUT", "2s")


@pytest.fixture(scope="module")
def dask_cluster():
    """``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1; yields
    ``(address, scheduler process, worker processes)`` and stops them by process id."""
    from distributed import Client

    address, scheduler, workers = start_cluster(2)
    try:
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, scheduler, workers
    finally:
        stop(workers + [scheduler])


@pytest.fixture(scope="session")
def torus_events():
    """The torus's local events (serial) and the statistics of their traces."""
    from aspect_dist.events.tracing import visual_events
    from aspect_dist.surfaces.examples import example_surface

    stats = {}
    return visual_events(example_surface("torus"), kinds=["parabolic", "flecnodal"], stats=stats), stats


@pytest.fixture(scope="session")
def graphs():
    """Aspect graphs by (example, opaque), the events of each example traced once (the
    tangent crossings of :data:`helpers.STORED_TANGENT_CROSSINGS` read back)."""
    from aspect_dist.graph.aspect_graph import aspect_graph
    from aspect_dist.surfaces.examples import example_surface

    events, cache = {}, {}

    def get(name: str, opaque: bool = True):
        if (name, opaque) not in cache:
            surface = example_surface(name)
            if name not in events:
                events[name] = events_of(name, backend="processes", workers=2)
            cache[name, opaque] = aspect_graph(surface, opaque=opaque, events=events[name],
                                               backend="processes", workers=2)
        return cache[name, opaque]

    return get


def _shared_keys(item) -> list[str]:
    """The module- and session-scoped fixtures of this suite that ``item`` uses.  ``graphs``
    caches one aspect graph per example: a test parametrized by an example's ``name`` shares
    only that example's."""
    keys = []
    for name, defs in item._fixtureinfo.name2fixturedefs.items() if hasattr(item, "_fixtureinfo") else ():
        fixture = defs[-1]
        if fixture.scope == "session" and fixture.baseid.startswith("tests"):
            example = getattr(item, "callspec", None) and item.callspec.params.get("name")
            keys.append(f"{name}[{example}]" if name == "graphs" and example else name)
        elif fixture.scope == "module" and fixture.baseid.startswith("tests"):
            keys.append(f"{item.module.__name__}::{name}")
    return keys


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (``-n 2 --dist loadgroup``, the README's test command) the tests that
    share a module- or session-scoped fixture of this suite run on one worker, which builds it
    once: the fixtures a test shares join their groups, and the test joins the group.  On a
    worker the slow tests come first, then the largest groups, so that no long one comes last."""
    parent = {}

    def find(key):
        while parent.setdefault(key, key) != key:
            key = parent[key]
        return key

    shared = {}
    for item in items:
        keys = _shared_keys(item)
        for key in keys[1:]:
            parent[find(key)] = find(keys[0])
        if keys:
            shared[item] = keys[0]
    groups = {item: find(key) for item, key in shared.items()}
    for item, group in groups.items():
        item.add_marker(pytest.mark.xdist_group(group))
    if hasattr(config, "workerinput"):
        size = collections.Counter(groups.values())
        order = {item: k for k, item in enumerate(items)}
        items.sort(key=lambda item: (item.get_closest_marker("slow") is None, -size[groups.get(item)] if item in groups
                                     else 0, order[item]))
