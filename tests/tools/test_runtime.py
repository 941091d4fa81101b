"""A command runs OpenBLAS on one thread and numpy without huge-page advice unless the
environment says otherwise."""

import os
import subprocess
import sys

from cellwall.tools.runtime import HUGEPAGE_VARIABLE, THREAD_VARIABLES

PROBE = (
    "import os; from cellwall.tools.runtime import command_defaults; "
    "said = command_defaults(); "
    "print(sorted(said.items()), os.environ.get('OPENBLAS_NUM_THREADS'), "
    "os.environ.get('NUMPY_MADVISE_HUGEPAGE'))"
)
OURS = "[('NUMPY_MADVISE_HUGEPAGE', '0'), ('OPENBLAS_NUM_THREADS', '1')]"


def _probe(code: str = PROBE, **env: str) -> str:
    unset = (*THREAD_VARIABLES, HUGEPAGE_VARIABLE)
    base = {k: v for k, v in os.environ.items() if k not in unset}
    out = subprocess.run(
        [sys.executable, "-c", code], env={**base, **env}, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_one_thread_and_no_huge_page_advice_by_default():
    assert _probe() == f"{OURS} 1 0"


def test_what_the_user_set_is_kept():
    assert _probe(OPENBLAS_NUM_THREADS="2") == "[('NUMPY_MADVISE_HUGEPAGE', '0')] 2 0"
    # OpenBLAS reads OMP_NUM_THREADS
    assert _probe(OMP_NUM_THREADS="3") == "[('NUMPY_MADVISE_HUGEPAGE', '0')] None 0"
    assert _probe(NUMPY_MADVISE_HUGEPAGE="1") == "[('OPENBLAS_NUM_THREADS', '1')] 1 1"


def test_nothing_changes_once_numpy_is_loaded():
    assert _probe("import numpy; " + PROBE) == "[] None None"


def test_openblas_starts_no_threads_of_its_own():
    if not os.path.isdir("/proc/self/task"):
        return  # thread count read from /proc (Linux)
    code = (
        "import os; from cellwall.tools.runtime import command_defaults; command_defaults(); "
        "import numpy, scipy.linalg; print(len(os.listdir('/proc/self/task')))"
    )
    assert _probe(code) == "1"


def test_numpy_takes_the_advice_from_the_variable():
    # numpy reads NUMPY_MADVISE_HUGEPAGE when it starts; setting it back returns the
    # value it had, so the probe restores it
    code = (
        "from cellwall.tools.runtime import command_defaults; command_defaults(); "
        "import numpy as np; m = getattr(np, '_core', None) or np.core; m = m.multiarray; "
        "print(m._set_madvise_hugepage(False))"
    )
    assert _probe(code) == "False"
    assert _probe(code, NUMPY_MADVISE_HUGEPAGE="1") == "True"
