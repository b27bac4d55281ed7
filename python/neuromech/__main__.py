import sys

from .cli import main

if __name__ == "__main__":  # not in a spawned worker process that re-imports the main module
    sys.exit(main())
