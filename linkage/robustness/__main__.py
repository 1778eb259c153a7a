"""``python -m linkage.robustness``: run a preset of the robustness study and write its results file."""

import sys

from linkage.robustness.study import main

sys.exit(main())
