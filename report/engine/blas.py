"""One BLAS thread for a block of linear algebra (threadpoolctl). On the shared 2-core machine an
OpenBLAS helper thread on small or narrow products (the dynamics' 17x17 matrices, SuperLU's
supernode updates for a few dozen right-hand sides) only spins: it adds CPU time, not speed, and
it makes the rounding of a parallel product depend on the thread count."""
from threadpoolctl import ThreadpoolController

_blas = None


def one_blas_thread():
    """Context: one BLAS thread in every loaded BLAS."""
    global _blas
    if _blas is None:
        _blas = ThreadpoolController()
    return _blas.limit(limits=1, user_api="blas")
