"""One error base: every exception class rosstuhl_nav defines derives from NavError."""
import importlib
import inspect
import pkgutil

import rosstuhl_nav
from rosstuhl_nav.errors import NavError

# Every module imports without a master (rospy is imported lazily where needed).
MODULES = sorted({m.name for m in pkgutil.iter_modules(rosstuhl_nav.__path__)
                  if not m.name.startswith("_") and m.name not in ("msg", "srv")})


def test_every_error_class_derives_from_nav_error():
    found = {}
    for name in MODULES:
        module = importlib.import_module(f"rosstuhl_nav.{name}")
        for cls_name, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, BaseException) and cls.__module__ == module.__name__:
                found[f"{name}.{cls_name}"] = cls
    assert len(found) >= 10, sorted(found)           # the scan sees the modules
    assert [n for n, c in found.items() if not issubclass(c, NavError)] == []


def test_the_pipeline_error_is_omnicams():
    from omnicam.pipeline import PipelineError
    from rosstuhl_nav.preprocessing import make_preprocessor
    try:
        make_preprocessor({"not": "a list"})
    except PipelineError as exc:
        assert "list of one-key mappings" in str(exc)
    else:
        raise AssertionError("no PipelineError")
