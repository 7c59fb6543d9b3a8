"""Shared fixtures. The tests import the *installed* pebbledem (a wheel in a
fresh virtual environment, see the Makefile), never the source tree."""

import numpy as np
import pytest

import pebbledem as pd

R = 0.5e-3


@pytest.fixture
def sandstone():
    return pd.preset("sandstone")


@pytest.fixture
def pair(sandstone):
    """Two touching disks of radius R."""
    return pd.Simulation(np.array([[0.0, 0.0], [2 * R, 0.0]]), np.array([R, R]), np.array([0, 0]), [sandstone])
