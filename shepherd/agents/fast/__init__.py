"""Compiled (numba) kernels and the fused stack of Shepherds; numpy's arithmetic, bit for bit."""
