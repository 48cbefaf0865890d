"""`mjbound fields`: every config field with its default, unit, range and source."""

from __future__ import annotations

import argparse
import json

from .. import config as cfg


def cmd_fields(args: argparse.Namespace) -> int:
    rows = cfg.describe_fields()
    if args.json:
        print(json.dumps(rows))
    else:
        for r in rows:
            print(f"{r['name']:32s} {r['default']!s:>14s} {r['unit']:8s} {r['range']:18s} "
                  f"{r['source']}")
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("fields", help="list every config field with unit, range and source")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_fields)
