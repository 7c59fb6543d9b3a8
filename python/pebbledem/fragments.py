"""Fragments of a bonded rock: the connected clusters of intact bonds."""

from __future__ import annotations

import numpy as np

__all__ = ["fragments"]


def fragments(n: int, bonds_i: np.ndarray, bonds_j: np.ndarray) -> np.ndarray:
    """Cluster id of each of ``n`` particles, clusters = connected intact bonds."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    g = coo_matrix((np.ones(len(bonds_i)), (bonds_i, bonds_j)), shape=(n, n))
    _, labels = connected_components(g, directed=False)
    return labels
