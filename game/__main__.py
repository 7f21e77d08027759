"""`python -m game`: play SpaceFlight (see game.cli for the options, or run with --help)."""

import sys

from game.cli import main

if __name__ == "__main__":
    sys.exit(main())
