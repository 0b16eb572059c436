import numpy as np
import pytest

from report import study as study_mod


@pytest.fixture(scope="session")
def thesis():
    return study_mod.load("thesis")


@pytest.fixture(scope="session")
def reference():
    import reference_model
    return reference_model.reference_models()


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)
