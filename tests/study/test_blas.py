"""The OpenBLAS adapter of the study: it finds numpy's OpenBLAS and sets its thread
count (fails when OpenBLAS's symbols change), and restores it after."""
import sys

import numpy as np
import pytest

from vbi_cosim.study import blas

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="the adapter reads /proc/self/maps")


def test_numpy_openblas_is_found_and_set_to_one_thread_and_back():
    np.dot(np.ones((4, 4)), np.ones((4, 4)))
    counts = blas.get_threads()
    numpy_lib = [p for p in counts if "numpy" in p]
    assert numpy_lib, f"numpy's OpenBLAS not found among {list(counts)}"
    with blas.single_threaded():
        assert all(n == 1 for n in blas.get_threads().values())
        # BLAS still computes (an independent product)
        a = np.arange(12.0).reshape(3, 4)
        assert np.array_equal(a @ a.T, np.einsum("ik,jk->ij", a, a))
    assert blas.get_threads() == counts
