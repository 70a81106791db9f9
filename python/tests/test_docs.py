"""The docstring examples run, and every public name has a docstring."""

import doctest
import inspect

import tetflip
import tetflip._delaunay
import tetflip._voronoi
import tetflip.interpolate


def test_docstring_examples():
    for mod in (tetflip._delaunay, tetflip._voronoi, tetflip.interpolate):
        res = doctest.testmod(mod)
        assert res.failed == 0 and res.attempted > 0


def test_public_names_documented():
    names = [getattr(tetflip, n) for n in tetflip.__all__ if n != "__version__"]
    names += [tetflip.interpolate.LinearNDInterpolator, tetflip.interpolate.griddata]
    try:
        import tetflip.distributed as td
    except ImportError:  # the [distributed] extra is not installed
        pass
    else:
        names += [td.triangulate, td.DistributedTriangulation, td.DistributedStats]
    for obj in names:
        assert inspect.getdoc(obj), obj
        if inspect.isclass(obj):
            for name, member in vars(obj).items():
                if not name.startswith("_"):
                    assert inspect.getdoc(member), f"{obj.__name__}.{name}"
