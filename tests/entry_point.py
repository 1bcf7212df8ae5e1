"""The ``vbi-cosim`` console script of the Python that runs the tests.

It is looked up beside ``sys.executable`` first (a venv's python run without the
venv's ``bin`` on PATH still finds its own script), then on PATH; None when the
package is not installed."""
import os
import shutil
import sys


def console_script(name: str = "vbi-cosim") -> str | None:
    beside = os.path.join(os.path.dirname(sys.executable), name)
    if os.path.isfile(beside) and os.access(beside, os.X_OK):
        return beside
    return shutil.which(name)


VBI_COSIM = console_script()
