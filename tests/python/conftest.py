import numpy as np
import pytest

import raypick


@pytest.fixture
def context():
    with raypick.Context(threads=2) as ctx:
        yield ctx


@pytest.fixture
def camera():
    # Eye at the origin looking down -z, 90 degrees: pixel (50, 50) of 100x100 looks straight ahead.
    return raypick.Camera.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0), 90, 100, 100, 1.0, 1000.0)


def clicks(*xy):
    return np.array(xy, dtype=np.float32).reshape(-1, 2)
