"""Make ``gadfly_ics`` (ics/) and ``gadfly_py`` (scripts/) importable without PYTHONPATH."""

import os
import sys

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for _sub in ("scripts", "ics"):
    _p = os.path.join(_ROOT, _sub)
    if _p not in sys.path:
        sys.path.insert(0, _p)
