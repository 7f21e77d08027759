"""`python -m bench`: the renderer's benchmark (see bench/__init__.py and --help)."""
import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
