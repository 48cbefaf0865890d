"""Typed, validated configuration of a run.

`RunConfig` holds seven frozen sections (robot = Table 2, gait, speed, tracking, bound,
solver, scenario); every field carries its unit, source and valid range. `load`,
`apply_overrides` (``--set robot.spring_k=4000``) and `from_dict` build configs from
text; `describe_fields` is the reference table (`mjbound fields`).
"""

from ..errors import ConfigError
from .io import (
                       apply_overrides,
                       describe_fields,
                       field_of,
                       from_dict,
                       load,
                       parse_value,
                       replace,
)
from .sections import (
                       SECTIONS,
                       BoundGains,
                       GaitParams,
                       RobotParams,
                       RunConfig,
                       Scenario,
                       SolverOptions,
                       SpeedGains,
                       TrackingGains,
                       validate,
)

__all__ = ["ConfigError", "RobotParams", "GaitParams", "SolverOptions", "Scenario",
           "SpeedGains", "TrackingGains", "BoundGains", "RunConfig", "SECTIONS", "validate",
           "apply_overrides", "replace", "from_dict", "load", "describe_fields", "field_of",
           "parse_value"]
