"""`python -m game`: play SpaceFlight (see game.app for the options, or run with --help)."""

import sys

from game.app import main

if __name__ == "__main__":
    sys.exit(main())
