"""Section 6 of the bench: the native FMUs beside their pythonfmu twins."""
from __future__ import annotations

import subprocess
import sys


def native_section(say) -> int:
    """Section 6: the native FMUs' step costs beside their pythonfmu twins, from
    ``python -m vbi_cosim.fmus.native.bench`` in a subprocess (the FMU packages
    build on this one, never the reverse); its exit status."""
    say("")
    say("(6) native FMUs (compiled C kernel) beside their pythonfmu twins, "
        "one step of each FMU alone, Teesta A-B")
    done = subprocess.run([sys.executable, "-m", "vbi_cosim.fmus.native.bench"],
                          capture_output=True, text=True, timeout=900)
    lines = (done.stdout if done.returncode == 0 else
             f"not available: {(done.stderr or done.stdout).strip().splitlines()[-1:]}")
    for line in lines.splitlines():
        say("    " + line)
    return done.returncode
