"""Print numpy's dispatched SIMD features above the x86-64-v2 baseline that this CPU has (for NPY_DISABLE_CPU_FEATURES).

numpy refuses to disable a feature it does not dispatch, so the list is read from this numpy on this CPU.
"""

from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

print(" ".join(name for name in __cpu_dispatch__ if __cpu_features__.get(name)))
