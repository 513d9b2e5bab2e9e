"""The bootstrap over actions of a window of goal columns, numpy's order (the TD kernels' part)."""

from __future__ import annotations

import numpy as np

from shepherd.agents.fast.jit import jit


@jit
def _bootstrap(block, starts, width, base, target, a_star, out, spare):
    """out[j W + i] = the bootstrap over actions of block[:, starts[j] + base + i] (see
    `shepherd.agents.ids.bootstrap`), in numpy's order: from action 0 up. block: (A, O);
    spare: scratch of out's size."""
    if block.shape[0] == 5 and target != 2:  # WaterWorld's five actions: one pass
        _bootstrap5(block, starts, width, base, target == 1, out)
        return
    if len(starts) == 1:  # one long window (dense Ids): slices, so the loops vectorize
        _bootstrap_window(block, starts[0] + base, target, a_star, out, spare)
        return
    first = block[a_star if target == 2 else 0]
    for j in range(len(starts)):  # loops, not slice assignment: numba's is generic, slow
        at, to = starts[j] + base, j * width
        for i in range(width):
            out[to + i] = first[at + i]
    if target == 2:
        return
    for a in range(1, block.shape[0]):
        values = block[a]
        if target != 1:  # see _bootstrap_window for the copy
            for k in range(len(out)):
                spare[k] = out[k]
        for j in range(len(starts)):
            at, to = starts[j] + base, j * width
            if target == 1:
                for i in range(width):
                    out[to + i] += values[at + i]
            else:
                for i in range(width):
                    value, best = values[at + i], spare[to + i]
                    out[to + i] = value if value > best else best
    if target == 1:
        _divide(out, block.shape[0])


@jit
def _bootstrap5(block, starts, width, base, mean, out):
    """`_bootstrap` of a five-action block, target max or mean: each column's five values
    in one expression, action 0 first, as the general loop folds them (max keeps the
    running value unless the next is greater; the mean adds in the dtype, then divides), so
    the bits are the same; over slices, which LLVM vectorizes (about 5x the general loop)."""
    b0, b1, b2, b3, b4 = block[0], block[1], block[2], block[3], block[4]
    five = np.float32(5.0)
    for j in range(len(starts)):
        at, to = starts[j] + base, j * width
        s0, s1, s2 = b0[at : at + width], b1[at : at + width], b2[at : at + width]
        s3, s4, o = b3[at : at + width], b4[at : at + width], out[to : to + width]
        if mean:
            for i in range(width):
                o[i] = ((((s0[i] + s1[i]) + s2[i]) + s3[i]) + s4[i]) / five
        else:
            for i in range(width):
                o[i] = max(max(max(max(s0[i], s1[i]), s2[i]), s3[i]), s4[i])


@jit
def _bootstrap_window(block, at, target, a_star, out, spare):
    """_bootstrap of one window of len(out) columns from `at`."""
    width = len(out)
    first = block[a_star if target == 2 else 0][at : at + width]
    for i in range(width):
        out[i] = first[i]
    if target == 2:
        return
    for a in range(1, block.shape[0]):
        values = block[a][at : at + width]
        if target == 1:
            for i in range(width):
                out[i] += values[i]
            continue
        # the running max goes through a copy: a select written back to its own source
        # compiles to masked stores, several times slower than a blend on some CPUs
        for i in range(width):
            spare[i] = out[i]
        for i in range(width):
            value, best = values[i], spare[i]
            out[i] = value if value > best else best
    if target == 1:
        _divide(out, block.shape[0])


@jit
def _divide(out, count):
    """numpy's mean divides the float32 sum in float64 and rounds to float32: that is the
    float32 quotient (a double rounding that is exact for division)."""
    divisor = np.float32(count)
    for k in range(len(out)):
        out[k] = out[k] / divisor
