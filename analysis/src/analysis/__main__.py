"""``python -m analysis`` = ``seat-analysis``."""
import sys

from analysis.cli import main

sys.exit(main())
