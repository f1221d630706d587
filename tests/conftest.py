import numpy as np
import pytest

import rockflex as rf


def nonuniform_custom(stories=6, seed=0, damping=0.05, period=0.8):
    """A custom building with uneven floor masses, story stiffnesses and heights."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(0.5e5, 2.0e5, stories)
    ks = rng.uniform(0.5, 2.0, stories) * 1e8
    K = np.zeros((stories, stories))
    for i in range(stories):
        K[i, i] += ks[i]
        if i + 1 < stories:
            K[i, i] += ks[i + 1]
            K[i, i + 1] = K[i + 1, i] = -ks[i + 1]
    h = np.cumsum(rng.uniform(2.8, 4.5, stories))
    return rf.Building(m, K, h, damping).with_period(period)


@pytest.fixture
def custom_building():
    return nonuniform_custom()
