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

NUDGE_STEP = 1e-9  # m/s of forward speed per unit of MJBOUND_TEST_NUDGE


def nudge() -> int:
    """MJBOUND_TEST_NUDGE=k (an integer, default 0): every simulated start's forward
    speed is raised by k x 1e-9 m/s. A gait test must pass for every k, as on any
    CPU, whose rounding moves a chaotic trajectory as much (scripts/tools/nudged_suite.sh)."""
    text = os.environ.get("MJBOUND_TEST_NUDGE", "0")
    try:
        return int(text)
    except ValueError:
        raise pytest.UsageError(f"MJBOUND_TEST_NUDGE = {text!r} is not a whole number") from None


def pytest_configure(config):
    nudge()  # a bad MJBOUND_TEST_NUDGE stops the session before any test


@pytest.fixture(scope="session", autouse=True)
def start_nudge():
    """The forward speed (m/s) MJBOUND_TEST_NUDGE adds to every run's start
    (robot.model.initial_state, wherever the simulation loop and the gym environment
    take it from). Runs in other processes (the CLI as a subprocess, worker pools) are
    not nudged: a test that starts one passes the nudge on itself. Autouse at session
    scope: in place before any fixture's run."""
    k = nudge()
    if k == 0:
        yield 0.0
        return
    import mjbound.gym.core
    import mjbound.robot.model
    import mjbound.sim.loop

    exact = mjbound.robot.model.initial_state

    def initial_state(model, config):
        qpos, qvel = exact(model, config)
        qvel[mjbound.robot.model.Layout.of(model).rootx_dof] += k * NUDGE_STEP
        return qpos, qvel

    with pytest.MonkeyPatch.context() as mp:
        for module in (mjbound.robot.model, mjbound.sim.loop, mjbound.gym.core):
            mp.setattr(module, "initial_state", initial_state)
        yield k * NUDGE_STEP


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
