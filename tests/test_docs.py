import re
from pathlib import Path

import mjbound
from mjbound.metrics.log import LOG_KEYS
from mjbound.robot.model import MODEL_NAME, model_path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands():
    block = re.search(r"```bash\n(.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    return [line for line in block.splitlines() if line and not line.startswith("#")]


def test_ci_runs_the_readme_test_command():
    install_and_run, test = _readme_commands()[:2]
    assert "mjbound reproduce" in install_and_run and "pytest" in test
    assert test in (ROOT / ".ci" / "run").read_text().splitlines()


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

    result = json.loads((ROOT / "docs" / "gait_search" / "true_bound_10s.json").read_text())
    defaults = RunConfig()
    for dotted, value in result["best_values"].items():
        section, f = field_of(dotted)
        assert getattr(getattr(defaults, section), f.name) == value, dotted
