"""numba kernels of the planners. Private: the public API never exposes them."""
