"""The output folder of an example script: its first argument, else a fresh temporary folder
(never the current folder, whose files an example would overwrite). Printed either way.
"""

import sys
import tempfile
from pathlib import Path


def output_folder() -> Path:
    """The folder given as the first argument (made if missing), else a new temporary one."""
    if len(sys.argv) > 1:
        out = Path(sys.argv[1])
        out.mkdir(parents=True, exist_ok=True)
    else:
        out = Path(tempfile.mkdtemp(prefix="clmfit-example-"))
    print("output folder:", out)
    return out
