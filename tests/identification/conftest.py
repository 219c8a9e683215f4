"""Shared fixtures of the identification tests: ideal wrists, recordings and fits (built once)."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from tawex_pin.description.params import Params, WristParams, load_preset
from tawex_pin.identification.data import Recording
from tawex_pin.identification.fit import FittedWristModel, fit_wrist
from tawex_pin.identification.models import ConstraintModel
from tawex_pin.identification.online import OnlineSettings, OnlineWristEstimator
from tawex_pin.identification.synth import (
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
    training_variants,
)

#: The extension term that makes the FE-RUD wrist exactly representable (see models.py).
EXTENDED = ConstraintModel(c_q=0.1)


@pytest.fixture(scope="session")
def id_params() -> Params:
    """The ``paper`` preset (exoskeleton for the J_eps_u comparisons)."""
    return load_preset("paper")


@pytest.fixture(scope="session")
def ideal_data() -> dict[float, tuple[Recording, Recording]]:
    """Noise-free (training, test) recordings of the ideal wrists ``R_S = I``, ``c_a`` in {0, 1}.

    The Eq. 32 wrist has ``d_S2 = 0``, so ``F_d,1`` represents it exactly.
    """
    return {ca: (synth_recording(11, wrist=WristParams(c_a=ca)),
                 synth_recording(12, wrist=WristParams(c_a=ca)))
            for ca in (0.0, 1.0)}


@pytest.fixture(scope="session")
def ideal_fits(ideal_data: dict[float, tuple[Recording, Recording]]
               ) -> dict[tuple[float, str], FittedWristModel]:
    """Fits (not strict) of the ideal wrists with the paper model and with the extension."""
    out = {}
    for ca, (train, _) in ideal_data.items():
        out[(ca, "paper")] = fit_wrist(train, strict=False)
        out[(ca, "extended")] = fit_wrist(train, constraint=EXTENDED, strict=False)
    return out


@pytest.fixture(scope="session")
def random_case() -> dict[str, object]:
    """A random Sec. 6.1 wrist: its training variants, a test recording and the fits."""
    rng = np.random.default_rng(7)
    wrist = random_wrist(rng)
    train = training_variants(rng, wrist)
    test = render_recording(wrist, random_trajectory(rng))
    fits = {v: fit_wrist(r) for v, r in train.items()}
    return {"wrist": wrist, "train": train, "test": test, "fits": fits}


@pytest.fixture(scope="session")
def random_params(id_params: Params, random_case: dict[str, object]) -> Params:
    """The paper preset with the random wrist of :func:`random_case`."""
    wrist = random_case["wrist"]
    assert isinstance(wrist, WristParams)
    return dataclasses.replace(id_params, wrist=wrist)


#: xdist group of the modules that use :func:`online_fed_8s` (built once per worker).
ONLINE_GROUP = "identification-online-fed-8s"


@pytest.fixture(scope="session")
def _online_fed_8s_source() -> tuple[OnlineWristEstimator, WristParams]:
    rng = np.random.default_rng(3)
    w = random_wrist(rng, c_a=0.45)
    rec = render_recording(w, random_trajectory(rng, duration=8.0))
    est = OnlineWristEstimator(OnlineSettings(memory_s=math.inf))
    for k in range(rec.n_samples):
        est.update(rec.theta[k], rec.d_w[k])
    return est, w


@pytest.fixture()
def online_fed_8s(_online_fed_8s_source: tuple[OnlineWristEstimator, WristParams]
                  ) -> tuple[OnlineWristEstimator, WristParams]:
    """An online estimator (no forgetting) fed sample by sample with 8 s of noise-free data of
    a random wrist (seed 3, ``c_a = 0.45``), and that wrist. Fed once per session; each test
    gets its own deep copy (the same state, bitwise), so a test that updates it changes no
    other test's estimator. Modules using it carry ``xdist_group(ONLINE_GROUP)``."""
    est, w = _online_fed_8s_source
    return copy.deepcopy(est), w


@pytest.fixture()
def rng() -> np.random.Generator:
    """A seeded generator (same numbers in every run)."""
    return np.random.default_rng(4242)
