"""The public API is documented (numpydoc sections on the main entry points)."""

import inspect

import equiroad


def test_every_public_name_has_a_docstring():
    for name in equiroad.__all__:
        obj = getattr(equiroad, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert inspect.getdoc(obj), name


def test_main_functions_have_numpydoc_sections():
    for func in (equiroad.reconstruct, equiroad.simulate):
        doc = inspect.getdoc(func)
        for section in ("Parameters\n----------", "Returns\n-------"):
            assert section in doc, (func.__name__, section)
        for param in inspect.signature(func).parameters:
            assert param in doc, (func.__name__, param)
