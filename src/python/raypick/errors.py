"""raypick.Error and one subclass per rp_result, carrying rp_last_error()'s text."""
from . import _native


class Error(Exception):
    """A raypick call failed: .result is the rp_result code, str() the library's message."""

    result = None

    def __init__(self, message, result=None):
        super().__init__(message)
        if result is not None:
            self.result = result


class InvalidArgumentError(Error, ValueError):
    result = 1


class InvalidOperationError(Error):
    result = 2


class OutOfMemoryError(Error, MemoryError):
    result = 3


class IoError(Error, OSError):
    result = 4


class ParseError(Error):
    result = 5


class UnsupportedError(Error):
    result = 6


class InternalError(Error):
    result = 7


_by_result = {cls.result: cls for cls in (InvalidArgumentError, InvalidOperationError, OutOfMemoryError,
                                          IoError, ParseError, UnsupportedError, InternalError)}


def check(result):
    """Raises the Error for a failed call's rp_result; rp_last_error is this thread's, read at once."""
    if result == 0:
        return
    message = _native.lib.rp_last_error().decode("utf-8", "replace")
    cls = _by_result.get(result, Error)
    raise cls(message, result)
