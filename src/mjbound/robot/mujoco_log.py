"""MuJoCo's own log: off, so that no `MUJOCO_LOG.TXT` lands in the user's current folder.

MuJoCo writes each warning (an unstable simulation, a full constraint buffer) to
`MUJOCO_LOG.TXT` in the current folder and prints it on stdout (which would break
`--json` output). mjbound reads the same warnings from `MjData.warning` and reports
them as a run's status and reason (`sim.loop`), so the log is switched off when the
package first loads MuJoCo through this layer: through `MjLogConfig` where MuJoCo has it
(thread-safe: `mujoco.batch` warns from native threads), else a warning handler that
passes the message to Python's logging.
"""

from __future__ import annotations

import logging

import mujoco

_logger = logging.getLogger("mujoco")


def silence() -> None:
    """No log file and no console lines from MuJoCo in this process."""
    config_type = getattr(mujoco, "MjLogConfig", None)
    if config_type is not None:
        config = config_type.get()
        config.logto_file = False
        config.logto_console = False
        config.set()
    else:  # older MuJoCo: a handler replaces the file and console output
        mujoco.set_mju_user_warning(lambda message: _logger.warning("%s", message))
