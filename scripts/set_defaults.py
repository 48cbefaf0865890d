"""Write a search result's values into the config defaults (src/mjbound/config.py).

    python scripts/set_defaults.py docs/gait_search/open_loop.json

Writes each value at full precision: the gait must be rerun exactly as it was scored.
"""

import json
import re
import sys
from pathlib import Path

CONFIG = Path(__file__).resolve().parents[1] / "src" / "mjbound" / "config.py"


def main() -> None:
    values = json.loads(Path(sys.argv[1]).read_text())["best_values"]
    text = CONFIG.read_text()
    for dotted, value in values.items():
        name = dotted.split(".")[1]
        pattern = rf"(\n    {name}: \w+ = _f\(\s*)([-0-9.e]+)"
        text, n = re.subn(pattern, lambda m: f"{m.group(1)}{value!r}", text)
        if n != 1:
            raise SystemExit(f"{dotted}: found {n} definitions in {CONFIG}")
    CONFIG.write_text(text)
    print(f"set {len(values)} defaults in {CONFIG}")


if __name__ == "__main__":
    main()
