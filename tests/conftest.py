import os

import pytest

from mjbound.viz import gl

# The GL backend must be chosen before mujoco is imported (by the imports below).
try:
    GL_BACKEND, GL_ERROR = gl.ensure(), ""
except gl.GLError as exc:
    GL_BACKEND, GL_ERROR = None, str(exc)

from mjbound.config import RunConfig  # noqa: E402
from mjbound.robot.model import build_model  # noqa: E402


@pytest.fixture(scope="session")
def gl_backend() -> str:
    """The headless GL backend; render tests fail without one (CI installs EGL) unless
    MJBOUND_SKIP_RENDER=1."""
    if GL_BACKEND is None:
        if os.environ.get("MJBOUND_SKIP_RENDER") == "1":
            pytest.skip(GL_ERROR)
        pytest.fail(GL_ERROR)
    return GL_BACKEND


@pytest.fixture(scope="session")
def default_config() -> RunConfig:
    return RunConfig()


@pytest.fixture(scope="module")
def model(default_config):
    return build_model(default_config)


@pytest.fixture(scope="session")
def flat_run():
    """The paper's open-loop experiment: flat ground, 10 s, defaults."""
    from mjbound.sim.run import run
    return run(RunConfig())
