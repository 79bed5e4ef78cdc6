"""Value types of the command line's options (``type=`` of argparse), with clear errors."""
import argparse
import math

__all__ = ["real_or_auto", "real", "positive_real", "positive_int", "non_negative_int"]


def real_or_auto(text):
    """``"auto"`` or a real number (see :func:`real`)."""
    return "auto" if text.strip().lower() == "auto" else real(text)


def real(text):
    """A finite or infinite real number, not NaN."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if math.isnan(x):
        raise argparse.ArgumentTypeError("must be a number, not NaN")
    return x


def positive_real(text):
    x = real(text)
    if x <= 0 or math.isinf(x):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return x


def positive_int(text):
    return _int_at_least(text, 1)


def non_negative_int(text):
    return _int_at_least(text, 0)


def _int_at_least(text, low):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < low:
        raise argparse.ArgumentTypeError(f"must be at least {low}, got {n}")
    return n
