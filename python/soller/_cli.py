"""The ``soller`` command installed by the wheel: the same CLI as the cargo-built binary,
run in this process by the extension module (same parser, same output bytes, same exit
codes)."""

from __future__ import annotations

import sys

from . import _soller


def main() -> None:
    """Runs ``soller`` with this process's arguments and exits with its code."""
    sys.stdout.flush()
    code = _soller.cli_main(["soller", *sys.argv[1:]])
    sys.exit(code)


if __name__ == "__main__":
    main()
