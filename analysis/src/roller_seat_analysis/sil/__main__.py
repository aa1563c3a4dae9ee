"""``python -m roller_seat_analysis.sil`` = ``tools/sil``."""
import sys

from roller_seat_analysis.sil.cli import main

sys.exit(main())
