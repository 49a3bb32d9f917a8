"""The public namespace: lazy submodules; dir() of every public module lists its public names."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

def _public_modules() -> list[str]:
    """Every module of the package whose name has no leading underscore (found, not listed)."""
    import pkgutil

    import somersault

    return sorted(info.name for info in pkgutil.walk_packages(somersault.__path__, "somersault.")
                  if not any(part.startswith("_") for part in info.name.split(".")))


PUBLIC_MODULES = _public_modules()


@pytest.mark.parametrize("name", PUBLIC_MODULES)
def test_dir_lists_the_public_names_only(name):
    module = importlib.import_module(name)
    assert dir(module) == sorted(module.__all__)
    for public in module.__all__:
        assert not public.startswith("_") and hasattr(module, public)


def test_the_package_reaches_its_submodules_without_importing_them_up_front():
    code = ("import sys, somersault; heavy = [m for m in ('somersault.dive', 'somersault.figures', "
            "'somersault.animation', 'somersault.planners.time_optimal', "
            "'somersault.planners.min_effort', 'matplotlib', 'scipy.optimize', "
            "'scipy.integrate', 'casadi') "
            "if m in sys.modules]; print(heavy); print(somersault.dive.Flight.__name__, "
            "somersault.figures.plot_regions.__name__, "
            "somersault.animation.write_animation.__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.splitlines() == ["[]", "Flight plot_regions write_animation"]
    import somersault

    assert {"dive", "figures", "animation", "plan", "Body"} <= set(dir(somersault))
    assert not any(name.startswith("_") and name != "__version__" for name in dir(somersault))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        somersault.nothing  # noqa: B018


def test_every_top_level_module_is_reached_as_an_attribute_of_the_package():
    """A new module or package (``control``, say) is found by ``somersault.<name>``."""
    import somersault

    top_level = {name.split(".")[1] for name in PUBLIC_MODULES}
    assert top_level - {"__main__"} <= set(somersault.SUBMODULES)
    for name in top_level:
        assert getattr(somersault, name).__name__ == f"somersault.{name}"


def test_the_methods_are_listed_without_loading_them():
    code = ("import sys, somersault; names = sorted(somersault.METHODS); "
            "loaded = 'somersault.planners.time_optimal' in sys.modules; "
            "function = somersault.METHODS['time-optimal']; "
            "print(names, loaded, function.__name__, "
            "'somersault.planners.time_optimal' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["['bang-bang',", "'min-effort',", "'time-optimal']", "False",
                                  "plan_time_optimal", "True"]
