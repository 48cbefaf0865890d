import re
from pathlib import Path

import pytest

import mjbound
from mjbound.metrics.log import LOG_KEYS
from mjbound.robot.model import MODEL_NAME, model_path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands():
    block = re.search(r"```bash\n(.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    return [line for line in block.splitlines() if line and not line.startswith("#")]


def test_ci_runs_both_readme_commands_verbatim_on_a_clean_clone():
    install_and_run, test = _readme_commands()[:2]
    assert "mjbound reproduce --out renders" in install_and_run and "pytest" in test
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert install_and_run in ci and test in ci
    assert ci.index(install_and_run) < ci.index(test)
    assert any(line.startswith("git clone") for line in ci[:ci.index(install_and_run)])


def test_a_fresh_clone_tracks_nothing_under_renders():
    """`mjbound reproduce --out renders` refuses a folder holding a user's files, so
    the repository keeps nothing there; the README's preview lives under docs/."""
    import subprocess

    try:
        tracked = subprocess.run(["git", "ls-files", "renders"], cwd=ROOT,
                                 capture_output=True, text=True)
    except FileNotFoundError:
        pytest.skip("git is not installed")
    if tracked.returncode != 0:
        pytest.skip("not a git checkout")
    assert tracked.stdout.split() == []
    readme = (ROOT / "README.md").read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", readme)
    assert images and all((ROOT / image).is_file() for image in images), images


def test_readme_documents_every_log_key():
    readme = (ROOT / "README.md").read_text()
    for key in LOG_KEYS:
        assert f"`{key}`" in readme, key


def test_model_is_found_from_the_installed_package():
    path = model_path()
    assert path.name == MODEL_NAME and path.is_file()
    package_dir = Path(mjbound.__file__).resolve().parent
    if ROOT / "src" not in package_dir.parents:  # an installed wheel, as in CI
        assert package_dir in path.parents, path


def test_config_defaults_are_the_committed_search_result():
    import json

    from mjbound.config import RunConfig, field_of

    result = json.loads((ROOT / "docs" / "gait_search" / "foot_pad_10s.json").read_text())
    defaults = RunConfig()
    for dotted, value in result["best_values"].items():
        section, f = field_of(dotted)
        assert getattr(getattr(defaults, section), f.name) == value, dotted
