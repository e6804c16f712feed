import os
import sys

# Tests use the installed package; when run from a checkout without installing, fall back to python/.
try:
    import cvs_embedded  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "python"))
