"""A command runs OpenBLAS on one thread unless the environment sets a thread count."""

import os
import subprocess
import sys

from cellwall.tools.threads import THREAD_VARIABLES

PROBE = (
    "import os; from cellwall.tools.threads import one_blas_thread; "
    "print(one_blas_thread(), os.environ.get('OPENBLAS_NUM_THREADS'))"
)


def _probe(code: str = PROBE, **env: str) -> str:
    base = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    out = subprocess.run(
        [sys.executable, "-c", code], env={**base, **env}, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_one_thread_by_default():
    assert _probe() == "True 1"


def test_a_count_the_user_set_is_kept():
    assert _probe(OPENBLAS_NUM_THREADS="2") == "False 2"
    assert _probe(OMP_NUM_THREADS="3") == "False None"  # OpenBLAS reads OMP_NUM_THREADS


def test_nothing_changes_once_numpy_is_loaded():
    assert _probe("import numpy; " + PROBE) == "False None"


def test_openblas_starts_no_threads_of_its_own():
    if not os.path.isdir("/proc/self/task"):
        return  # thread count read from /proc (Linux)
    code = (
        "import os; from cellwall.tools.threads import one_blas_thread; one_blas_thread(); "
        "import numpy, scipy.linalg; print(len(os.listdir('/proc/self/task')))"
    )
    assert _probe(code) == "1"
