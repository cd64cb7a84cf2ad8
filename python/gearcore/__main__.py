import sys

from gearcore.cli import main

sys.exit(main())
