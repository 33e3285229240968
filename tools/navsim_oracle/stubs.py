"""Stand-ins for third-party modules that nuPlan / NAVSIM import at module
level but never call on the scoring path (pdm_score with the log-replay
traffic policy, PDMSimulator, PDMScorer, PDMObservation, the metric-cache
helpers, the scene aggregator's two-frame comfort and run_pdm_score's
compute_final_scores).

Each listed module is put into sys.modules only when it is not installed.
Its attributes are placeholder classes so that ``from X import Y``, type
annotations, base classes, decorators and default arguments evaluated at
import time work. Once the imports are done, ``seal()`` is called: from then
on *using* a placeholder (calling or instantiating it, reading an attribute
of an instance) raises StubUsed, so a stub can never stand in for scoring
code silently.
"""
import abc
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types

# module -> why it is imported (all at module level, none on the scoring path)
STUBS = {
    "geopandas": "nuplan maps (nuplan_map, gpkg_mapsdb): the map database",
    "pyogrio": "nuplan gpkg_mapsdb: reading map files",
    "rasterio": "nuplan gpkg_mapsdb: raster map layers",
    "rasterio.errors": "nuplan gpkg_mapsdb: NotGeoreferencedWarning filter",
    "cv2": "nuplan rasterisation / image utils",
    "PIL": "nuplan database image utils",
    "PIL.Image": "nuplan database image utils",
    "matplotlib": "nuplan database / NAVSIM visualisation utils",
    "matplotlib.pyplot": "nuplan database / NAVSIM visualisation utils",
    "pyquaternion": "nuplan database geometry (lidar point clouds, observation_type)",
    "pytest": "nuplan test helpers imported by library modules",
    "aioboto3": "nuplan S3 utils",
    "boto3": "nuplan S3 utils",
    "botocore": "nuplan S3 utils",
    "botocore.config": "nuplan S3 utils",
    "botocore.errorfactory": "nuplan S3 utils",
    "botocore.exceptions": "nuplan S3 utils",
    "urllib3": "nuplan S3 utils",
    "requests": "nuplan S3 utils",
    "retry": "nuplan S3 utils (decorator)",
    "aiofiles": "nuplan io utils",
    "aiofiles.os": "nuplan io utils",
    "tqdm": "nuplan / NAVSIM progress bars",
    "psutil": "nuplan worker utils",
    "hydra": "NAVSIM run_pdm_score (hydra.main, instantiate) and configs",
    "hydra.utils": "NAVSIM run_pdm_score",
    "omegaconf": "NAVSIM run_pdm_score (DictConfig annotations)",
    "torch": "nuplan training preprocessing (agents_preprocessing), NAVSIM agents",
    "pytorch_lightning": "NAVSIM agents (abstract_agent)",
}


class StubUsed(RuntimeError):
    pass


_sealed = False


def seal():
    global _sealed
    _sealed = True


def _guard(what):
    if _sealed:
        raise StubUsed(f"stub {what} used on the scoring path")


class _Meta(abc.ABCMeta):
    def __getattr__(cls, name):
        if name.startswith("__"):
            raise AttributeError(name)
        _guard(f"{cls.__qualname__}.{name}")
        return _Meta(name, (_Placeholder,), {"__qualname__": f"{cls.__qualname__}.{name}"})

    def __call__(cls, *args, **kwargs):
        _guard(cls.__qualname__ + "()")
        # decorator use at import time: @stub(...) def f(): ... keeps f
        if len(args) == 1 and not kwargs and callable(args[0]) and not isinstance(args[0], _Placeholder):
            return args[0]
        return _Decorator(cls.__qualname__)

    def __getitem__(cls, item):  # annotations such as torch.Tensor[...]
        return cls

    def __or__(cls, other):
        return cls

    def __ror__(cls, other):
        return cls


class _Placeholder(metaclass=_Meta):
    pass


class _Decorator:
    """Result of calling a placeholder at import time, e.g. @hydra.main(...)."""

    def __init__(self, name):
        self._name = name

    def __call__(self, *args, **kwargs):
        _guard(self._name + "()()")
        if len(args) == 1 and callable(args[0]):
            return args[0]
        return _Decorator(self._name)

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        _guard(f"{self._name}().{name}")
        return _Decorator(f"{self._name}().{name}")


class _StubModule(types.ModuleType):
    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return _Meta(name, (_Placeholder,), {"__qualname__": f"{self.__name__}.{name}"})


def _installed(name):
    top = name.split(".")[0]
    if top in sys.modules and not isinstance(sys.modules[top], _StubModule):
        return True
    try:
        return importlib.util.find_spec(top) is not None
    except (ImportError, ValueError):
        return False


class _SubmoduleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Resolves submodules of a stubbed package (torch.utils.data.dataloader)."""

    def __init__(self, tops):
        self.tops = tops

    def find_spec(self, fullname, path, target=None):
        if fullname.split(".")[0] in self.tops and fullname not in sys.modules:
            return importlib.machinery.ModuleSpec(fullname, self, is_package=True)
        return None

    def create_module(self, spec):
        mod = _StubModule(spec.name)
        mod.__stub__ = "submodule of a stubbed package"
        return mod

    def exec_module(self, module):
        module.__path__ = []


def install():
    """Insert the stubs for the modules above that are not installed; returns their names."""
    used = []
    for name in STUBS:
        if _installed(name):
            continue
        mod = _StubModule(name)
        mod.__path__ = []  # a package, so that submodules resolve
        mod.__stub__ = STUBS[name]
        sys.modules[name] = mod
        parent, _, child = name.rpartition(".")
        if parent and parent in sys.modules:
            setattr(sys.modules[parent], child, mod)
        used.append(name)
    tops = {n.split(".")[0] for n in used}
    if tops:
        sys.meta_path.append(_SubmoduleFinder(tops))
    if "rasterio.errors" in used:
        # warnings.filterwarnings(category=...) needs a real Warning subclass
        sys.modules["rasterio.errors"].NotGeoreferencedWarning = type("NotGeoreferencedWarning", (UserWarning,), {})
    return used
