"""Make the test systems importable as ``testsystems`` from every test module in this folder."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
