"""The ``ada`` command's entry point (and ``python -m ada``).

It imports the command line inside a guard, so Ctrl-C at any moment — during the imports of the
first second included — ends the process with exit code 130 and one line, never a traceback (the
commands themselves handle it too: ``ada learn`` says how to resume)."""

from __future__ import annotations

import sys


def main() -> None:
    try:
        from ada.cli import main as cli_main

        cli_main()
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        raise SystemExit(130) from None


if __name__ == "__main__":
    main()
