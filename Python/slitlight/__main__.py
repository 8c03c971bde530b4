"""python3 -m slitlight render [INPUT] -o OUT.png (see slitlight.cli)."""
import sys

from .cli import main

sys.exit(main())
