"""Command line of floe:

  floe demo [options]                    the default scene (a 2D dam break): writes its surge-front
                                         CSV and a picture of the final state
  floe run SCENE.toml --until T [options]
                                         builds a scene file (floe.scenefile) and runs it to T
                                         seconds, writing a time-series CSV and the final state
                                         (.npz) into --out (default results/); options --interval,
                                         --threads, --quiet, --vtk

``floe <command> --help`` lists a command's options."""

from __future__ import annotations

import sys

COMMANDS = ("demo", "run")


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
    if command == "run":
        from floe.runner import main as run

        return run(rest)
    print(f"floe: unknown command {command!r} (one of {', '.join(COMMANDS)})", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
