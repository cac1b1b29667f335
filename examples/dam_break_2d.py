"""2D dam break: the surge front of a collapsing water column in a closed tank, written to CSV
with a picture of the final state. The case lives in ``floe.demo`` (it is also the default
demo, ``floe demo``); see its docstring for the geometry and what to compare with.

    python examples/dam_break_2d.py --resolution 50 --order 1 --out out/
"""

import sys

from floe.demo import main

if __name__ == "__main__":
    sys.exit(main())
