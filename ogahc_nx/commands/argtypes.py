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
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {n}")
    return n


def non_negative_int(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be at least 0, got {n}")
    return n
