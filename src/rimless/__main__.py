import sys

from rimless.cli import main

sys.exit(main())
