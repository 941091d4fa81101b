"""BLAS threads of a command process.

numpy's and scipy's OpenBLAS start one thread per core and let them spin between calls.
The commands' BLAS work is many small dense blocks (the fronts of the multifrontal
Cholesky, the Lanczos vectors of the buckling analysis), where the extra threads add CPU
time and, on a machine shared with other work, wall time too: ``cw-members`` on the
built-in wall took 2.4 CPU s with two threads against 1.1 s with one. So a command runs
OpenBLAS on one thread unless the environment says otherwise
(``OPENBLAS_NUM_THREADS``, ``GOTO_NUM_THREADS`` or ``OMP_NUM_THREADS``).
"""

from __future__ import annotations

import os
import sys

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def one_blas_thread() -> bool:
    """Ask for one OpenBLAS thread if no thread count is set and numpy is not loaded yet
    (OpenBLAS reads the variable when it starts); True if the variable was set."""
    if "numpy" in sys.modules or any(os.environ.get(v) for v in THREAD_VARIABLES):
        return False
    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    return True
