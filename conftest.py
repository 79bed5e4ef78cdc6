import gc
import os
import sys

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "tests"))


def pytest_collection_finish(session):
    # The collected items, modules and fixtures live until the session ends: moved out of
    # the garbage collector's generations, they are not traversed again by every full
    # collection the tests trigger (the collector's time in the suite: a quarter less).
    gc.collect()
    gc.freeze()


try:
    from hypothesis import settings
except ImportError:  # the property tests skip without Hypothesis
    pass
else:
    # The same examples on every run (a test cannot pass or fail by chance, and no example
    # database is read or written); no per-example deadline on a shared, noisy machine.
    settings.register_profile("ogahc_nx", derandomize=True, database=None, deadline=None,
                              print_blob=True)
    settings.load_profile("ogahc_nx")
