"""``python -m upset.campaign FILE.toml ...`` (the same as ``upset campaign``)."""

import sys

from upset.cli import main

sys.exit(main(["campaign", *sys.argv[1:]]))
