"""``parafoil-bag-recover BAG``: rewrite a truncated or damaged bag into a valid, indexed one, keeping
every intact chunk and the original beside it (NAME.mcap.damaged)."""
import argparse
import sys

from ..common.cli import parse_own_args
from .recovery import recover


def main(argv=None):
    parser = argparse.ArgumentParser(prog="parafoil-bag-recover", description=__doc__)
    parser.add_argument("bag", help="bag directory or .mcap file")
    args = parse_own_args(parser, argv)
    try:
        recovery = recover(args.bag)
    except (OSError, ValueError) as error:
        print(f"parafoil-bag-recover: {error}", file=sys.stderr)
        return 2
    print(f"{args.bag}: {recovery.summary()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
