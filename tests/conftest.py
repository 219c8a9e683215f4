"""Shared fixtures: parameter sets and model objects are built once per session."""

from __future__ import annotations

import gc
import os
from collections.abc import Iterator
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:  # (imported where used: the xdist controller loads this file before it
    # starts the workers and runs no test; tawex_pin.model alone cost it ~0.11 s there)
    import numpy as np

    from tawex_pin.description.params import Params
    from tawex_pin.model import TawexModel


def pytest_configure(config: pytest.Config) -> None:
    """With xdist workers (``-n N``, N >= 2), each worker gets one BLAS/OpenMP thread, as the
    package's own worker pools do (:data:`~tawex_pin.design.executors.WORKER_THREADS_ENV`):
    two workers of two threads each on two cores oversubscribe them (measured: the
    identification tests took 38.8 CPU-s with two BLAS threads, 31.5 with one). Runs in the
    controller before the workers start, which inherit the environment; a value the user set
    is kept."""
    n = getattr(config.option, "numprocesses", None)
    if n is not None and (not isinstance(n, int) or n >= 2):  # 'auto'/'logical' or N >= 2
        from tawex_pin.design.executors import WORKER_THREADS_ENV

        for k, v in WORKER_THREADS_ENV.items():
            os.environ.setdefault(k, v)


def pytest_collection_finish(session: pytest.Session) -> None:
    """Keep the garbage collector's passes off what collection imported and off the tests:
    after collection, the objects alive (modules, test items, ~250k objects) move to the
    permanent generation (``gc.freeze``) and automatic collection stops; the cyclic garbage the
    tests make (xacro's DOMs, figures) is collected once per test module instead
    (:func:`pytest_runtest_teardown`). Each full pass over a worker's ~400k objects took
    0.1-0.2 s: 8-11 CPU-s of the two workers went to the collector with Python's thresholds,
    5-6 with a young threshold of 10000 after the freeze; on a serial subset (identification,
    description, design, plotting) this cut the collector's time from 3.1 to 2.4 CPU-s, for a
    peak of 0.52 GB instead of 0.42 GB (measured with ``gc.callbacks``). Test processes only:
    the package leaves the collector as Python sets it."""
    gc.collect()
    gc.freeze()
    gc.disable()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None) -> Iterator[None]:
    """After a test module's last test (and its module fixtures' teardown), collect its cyclic
    garbage and freeze what survives: the next collection then passes only over objects made
    after it, never again over the session's fixtures and caches."""
    yield
    if nextitem is None or nextitem.module is not item.module:
        gc.collect()
        gc.freeze()


def pytest_sessionfinish(session: pytest.Session) -> None:
    """Collect once and freeze before pytest's own clean-up, which runs five full collections
    to surface unraisable exceptions (~0.2 s each over a worker's heap at the end): this one
    finds the garbage, the five then pass over almost nothing."""
    gc.collect()
    gc.freeze()


@pytest.fixture(scope="session")
def paper_params() -> Params:
    """The default ``paper`` preset."""
    from tawex_pin.description.params import load_preset

    return load_preset("paper")


@pytest.fixture(scope="session")
def authors_params() -> Params:
    """The ``authors-code`` preset."""
    from tawex_pin.description.params import load_preset

    return load_preset("authors-code")


@pytest.fixture(scope="session")
def paper_model(paper_params: Params) -> TawexModel:
    """Model object of the paper preset (c_a = 0). Do not mutate: build your own for that."""
    from tawex_pin.model import build_model

    return build_model(paper_params)


@pytest.fixture(scope="session", params=[0.0, 0.37, 1.0], ids=["ca0", "ca0.37", "ca1"])
def coupled_model(request: pytest.FixtureRequest, paper_params: Params) -> TawexModel:
    """Model objects for c_a in {0, 0.37, 1}."""
    from tawex_pin.model import build_model

    return build_model(paper_params.with_overrides({"wrist.c_a": request.param}))


@pytest.fixture(scope="session")
def bench_quick_json() -> tuple[int, str]:
    """Exit code and stdout of the suite's one ``tawex bench --quick --json`` (issue 11: the
    suite runs the quick benchmark once). Its users (tests/cli/test_bench.py,
    tests/bench/test_kinematics_bench.py) carry ``xdist_group("bench_quick")``, so one worker
    runs it."""
    import contextlib
    import io

    from tawex_pin.cli.main import main

    pytest.importorskip("mujoco")  # the dynamics area compares with MuJoCo
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["bench", "--quick", "--json"])
    return code, buf.getvalue()


@pytest.fixture()
def rng() -> np.random.Generator:
    """A seeded generator (same numbers in every test run)."""
    import numpy as np

    return np.random.default_rng(20201)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Keep each module whose tests share a module-scoped fixture on one xdist worker
    (``--dist loadgroup``): split over two workers, the fixture (a simulation, a study, a set of
    screenshots) would run on both. Modules that name their own ``xdist_group`` keep it."""
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        if any(d.scope == "module" for defs in info.name2fixturedefs.values() for d in defs):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
