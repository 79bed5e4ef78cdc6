"""The documented subpackages are attributes of ``ogahc_nx``, loaded on first access."""
import subprocess
import sys

import pytest


@pytest.mark.parametrize("name, attribute", [("analysis", "analyse_transitions"),
                                             ("experiments", "EXPERIMENTS"),
                                             ("envs", "FourRoomMaze"), ("agents", "run_multitask"),
                                             ("draw", "draw_partition")])
def test_a_subpackage_is_an_attribute(name, attribute):
    code = (f"import ogahc_nx as ox; import sys; assert 'ogahc_nx.{name}' not in sys.modules; "
            f"assert hasattr(ox.{name}, {attribute!r}); assert {name!r} in dir(ox)")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_import_loads_no_optional_dependency():
    code = ("import sys, ogahc_nx; "
            "loaded = [m for m in ('gymnasium', 'pandas', 'pyarrow', 'dask', 'numba', "
            "'minari', 'leidenalg', 'matplotlib.pyplot') if m in sys.modules]; "
            "assert not loaded, loaded")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_an_unknown_attribute_is_still_an_error():
    import ogahc_nx as ox

    with pytest.raises(AttributeError, match="no attribute 'analysys'"):
        ox.analysys
