"""Checks of the numpy arrays callers pass: shape, dtype and layout are errors, never copies.

An array that the C ABI reads in place must already be C-contiguous with the exact dtype, so that
a caller never pays for a silent conversion of a million clicks; the message says what to do.
"""
import numpy as np


def _describe(array):
    return f"shape {array.shape}, dtype {array.dtype}"


def exact(name, array, dtype, trailing):
    """array as it is, for C to read in place: an ndarray of dtype, shape (N, *trailing), C-contiguous."""
    if not isinstance(array, np.ndarray):
        raise TypeError(f"{name} must be a numpy array of {np.dtype(dtype)}, got {type(array).__name__}")
    if array.dtype != np.dtype(dtype):
        raise TypeError(
            f"{name} must have dtype {np.dtype(dtype)}, got {array.dtype} (convert it with .astype(np.{np.dtype(dtype)}))"
        )
    want = (None,) + tuple(trailing)
    if array.ndim != len(want) or tuple(array.shape[1:]) != tuple(trailing):
        shape = "(N" + "".join(f", {t}" for t in trailing) + ")"
        raise ValueError(f"{name} must have shape {shape}, got {_describe(array)}")
    if not array.flags.c_contiguous:
        raise ValueError(f"{name} must be C-contiguous (use np.ascontiguousarray), got a strided view")
    if not array.flags.aligned:
        raise ValueError(f"{name} must be aligned to its dtype")
    return array


def values(name, array, dtype, trailing, count=None):
    """array read into a new array of dtype and shape (N, *trailing): for inputs the C ABI takes
    interleaved with others (a sphere's centre beside its radius), which are packed anyway. Any real
    dtype that converts without loss of kind is taken; strings, objects and complex numbers are not."""
    if not isinstance(array, np.ndarray):
        try:
            array = np.asarray(array)
        except (TypeError, ValueError) as error:
            raise TypeError(f"{name} must be an array of numbers: {error}") from None
    kind = np.dtype(dtype).kind
    accepted = {"f": "fiu", "u": "iu", "i": "iu"}[kind]
    if array.dtype.kind not in accepted:
        raise TypeError(f"{name} must hold {'real numbers' if kind == 'f' else 'integers'}, got dtype {array.dtype}")
    want = (None,) + tuple(trailing)
    if array.ndim != len(want) or tuple(array.shape[1:]) != tuple(trailing):
        shape = "(N" + "".join(f", {t}" for t in trailing) + ")"
        raise ValueError(f"{name} must have shape {shape}, got {_describe(array)}")
    if count is not None and array.shape[0] != count:
        raise ValueError(f"{name} has {array.shape[0]} rows; the other arrays have {count}")
    if kind in "ui" and array.dtype.kind == "i" and array.size and int(array.min()) < 0:
        raise ValueError(f"{name} holds a negative value; ids and indices are unsigned")
    return array.astype(dtype, copy=False)


def matrix4(name, matrix, dtype=np.float32):
    """A 4x4 matrix in numpy's row, column indexing (matrix @ [x, y, z, 1] transforms a point),
    as the 16 column-major floats (or doubles, dtype=np.float64) of the C ABI."""
    try:
        m = np.asarray(matrix, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise TypeError(f"{name} must be a 4x4 array of numbers: {error}") from None
    if m.shape != (4, 4):
        raise ValueError(f"{name} must have shape (4, 4), got {m.shape}")
    return np.ascontiguousarray(m.T, dtype=dtype).ravel()


def is_double(matrix):
    """Whether a matrix is a float64 numpy array: such placements take the C ABI's double path."""
    return isinstance(matrix, np.ndarray) and matrix.dtype == np.float64


def vector(name, value, length):
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise TypeError(f"{name} must be {length} numbers: {error}") from None
    if v.shape != (length,):
        raise ValueError(f"{name} must have shape ({length},), got {v.shape}")
    return v


def ids(name, array, count=None):
    """Object ids as uint64 (any integer dtype; negative values are refused)."""
    return values(name, array, np.uint64, (), count)
