"""`python -m compare`: the command line of `compare.cli`."""
import sys

from compare.cli import main, quiet_exit

if __name__ == "__main__":
    status = main()
    quiet_exit()
    sys.exit(status)
