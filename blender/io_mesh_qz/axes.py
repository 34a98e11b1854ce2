"""Axis conversion that keeps positions bit for bit.

Blender is Z-up; OBJ files (and so most .qz files) are Y-up. The conversion between the two is
a signed permutation of x, y, z, so it is applied as one (a column picked and maybe negated),
never as a float matrix product, which could round a coordinate and break lossless export."""

import numpy as np


def signed_permutation(axis_forward, axis_up, importing):
    """(source column, sign) for each output axis, from the operator's axis options."""
    from bpy_extras.io_utils import axis_conversion

    if importing:
        m = axis_conversion(from_forward=axis_forward, from_up=axis_up)
    else:
        m = axis_conversion(to_forward=axis_forward, to_up=axis_up)
    out = []
    for row in m:
        (col,) = [j for j in range(3) if row[j] != 0]
        out.append((col, 1.0 if row[col] > 0 else -1.0))
    return tuple(out)


def apply(points, perm):
    """points (N, 3) float32 through the signed permutation; exact (negation never rounds)."""
    out = np.empty_like(points)
    for i, (col, sign) in enumerate(perm):
        out[:, i] = points[:, col] if sign > 0 else -points[:, col]
    return out


def is_identity(perm):
    return perm == ((0, 1.0), (1, 1.0), (2, 1.0))
