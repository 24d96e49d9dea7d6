import sys

from fgrasp.cli import main

sys.exit(main())
