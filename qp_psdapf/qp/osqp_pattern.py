"""The fixed sparsity of an OSQP workspace, and where its entries sit in the QP's images.

The QP keeps dense images of ``P`` and ``A`` whose sparsity never changes. A
workspace over their top-left block (:class:`~qp_psdapf.qp.osqp_workspace.OsqpWorkspace`)
stores the masks' entries in CSC order; each tick its values are read out of the
images at fixed flat positions (:func:`~qp_psdapf.qp.osqp_tick.gather`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

IntArray = npt.NDArray[np.intp]


class OsqpPattern(NamedTuple):
    """A workspace's matrices' patterns and the images' flat positions of their entries.

    Attributes:
        p_csc: ``P``'s pattern (upper and lower parts as the mask has them; the
            anchor's entry, value 1, last).
        a_csc: ``A``'s pattern (the anchor's entry last).
        p_flat: Flat positions in the (C-ordered) ``P`` image of ``p_csc``'s stored
            entries, the anchor's left out.
        a_flat: The same for ``A``.
    """

    p_csc: sp.csc_matrix
    a_csc: sp.csc_matrix
    p_flat: IntArray
    a_flat: IntArray


def osqp_pattern(
    p_mask: npt.NDArray[np.bool_],
    a_mask: npt.NDArray[np.bool_],
    image_columns: tuple[int, int],
    anchor: bool,
) -> OsqpPattern:
    """The pattern of the masks' block (``n`` unknowns, ``m`` rows), anchor appended.

    Args:
        p_mask: (n, n) stored entries of ``P``.
        a_mask: (m, n) stored entries of ``A``.
        image_columns: Columns of the ``P`` and ``A`` images (their row strides).
        anchor: Whether one decoupled unknown and row are appended (its entries, in
            the last column, are each matrix's last stored one).
    """
    (n, _), m = p_mask.shape, a_mask.shape[0]
    extra = 1 if anchor else 0
    p_full = np.zeros((n + extra, n + extra), dtype=bool)
    p_full[:n, :n] = p_mask
    a_full = np.zeros((m + extra, n + extra), dtype=bool)
    a_full[:m, :n] = a_mask
    if anchor:
        p_full[n, n] = True
        a_full[m, n] = True
    p_csc = sp.csc_matrix(p_full.astype(float))
    a_csc = sp.csc_matrix(a_full.astype(float))
    p_rows, p_cols = csc_index(p_csc)
    a_rows, a_cols = csc_index(a_csc)
    keep_p, keep_a = p_rows != n, a_rows != m
    assert not anchor or (not keep_p[-1] and not keep_a[-1])
    p_flat = (p_rows[keep_p] * image_columns[0] + p_cols[keep_p]).astype(np.intp)
    a_flat = (a_rows[keep_a] * image_columns[1] + a_cols[keep_a]).astype(np.intp)
    return OsqpPattern(p_csc, a_csc, p_flat, a_flat)


def csc_index(matrix: sp.csc_matrix) -> tuple[IntArray, IntArray]:
    """(row, column) of every stored entry of a CSC matrix, in storage order."""
    rows = matrix.indices.astype(np.intp)
    cols = np.repeat(np.arange(matrix.shape[1], dtype=np.intp), np.diff(matrix.indptr))
    return rows, cols


__all__ = ["OsqpPattern", "csc_index", "osqp_pattern"]
