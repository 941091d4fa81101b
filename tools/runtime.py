"""Process settings of a command: BLAS threads and numpy's huge-page advice.

* numpy's and scipy's OpenBLAS start one thread per core and let them spin between
  calls. The commands' BLAS work is many small dense blocks (the fronts of the
  multifrontal Cholesky, the Lanczos vectors of the buckling analysis), where the extra
  threads add CPU time and, on a machine shared with other work, wall time too:
  ``cw-members`` on the built-in wall took 2.4 CPU s with two threads against 1.1 s with
  one. So a command runs OpenBLAS on one thread unless the environment sets a count
  (``OPENBLAS_NUM_THREADS``, ``GOTO_NUM_THREADS`` or ``OMP_NUM_THREADS``).
* numpy asks the kernel for transparent huge pages on every large array
  (``madvise(MADV_HUGEPAGE)``). Where a huge page costs more to fault in than its small
  pages do (a virtual machine whose host backs its memory in small pages; here a fresh
  GiB took 2.4-5.9 s of system time with the advice and 0.32-0.41 s without), each new
  array stalls in the kernel: ``cw-solve`` of the 16,811-node wall spent 4.1-5.1 s of
  system time with the advice and 0.4-0.5 s without (three runs each, 12.2-13.4 against
  7.5-8.6 s in all). So a command runs without it unless ``NUMPY_MADVISE_HUGEPAGE`` is
  set.

Both are environment variables read when numpy starts, so they are set before numpy
is imported, and only where the user set none.
"""

from __future__ import annotations

import os
import sys

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")
HUGEPAGE_VARIABLE = "NUMPY_MADVISE_HUGEPAGE"


def command_defaults() -> dict[str, str]:
    """Set the variables above that the user left unset, if numpy is not loaded yet;
    the ones set (name: value)."""
    if "numpy" in sys.modules:
        return {}
    said: dict[str, str] = {}
    if not any(os.environ.get(v) for v in THREAD_VARIABLES):
        said["OPENBLAS_NUM_THREADS"] = "1"
    if os.environ.get(HUGEPAGE_VARIABLE) is None:
        said[HUGEPAGE_VARIABLE] = "0"
    os.environ.update(said)
    return said
