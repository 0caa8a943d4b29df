import sys

from millipede.cli import main

sys.exit(main())
