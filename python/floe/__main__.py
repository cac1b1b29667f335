"""Command line: ``floe demo [options]`` runs the default scene (a 2D dam break) and writes its
surge-front CSV and a picture of the final state; ``floe demo --help`` lists the options."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Dispatches ``floe <command> ...``."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command == "demo":
        from floe.demo import main as demo

        return demo(rest)
    print(f"floe: unknown command {command!r} (try 'floe demo')", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
