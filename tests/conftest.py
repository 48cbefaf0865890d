import pytest

from mjbound.config import RunConfig
from mjbound.model import build_model


@pytest.fixture(scope="session")
def default_config() -> RunConfig:
    return RunConfig()


@pytest.fixture(scope="module")
def model(default_config):
    return build_model(default_config)


@pytest.fixture(scope="session")
def flat_run():
    """The paper's open-loop experiment: flat ground, 10 s, defaults."""
    from mjbound.run import run
    return run(RunConfig())
