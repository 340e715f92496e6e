"""Loading lookat's C++ policy (the extension lookat._lookat_policy, on Debian's
libtorch 1.13) only when asked for, and never beside another libtorch: two
libtorches in one process crash it, so a conflict raises TorchConflictError."""

import importlib.abc
import os
import sys

DEBIAN_LIBTORCH_DIR = "/usr/lib/x86_64-linux-gnu"  # where libtorch-dev's libtorch_cpu.so.1.13 lies
DEBIAN_TORCH_DIR = "/usr/lib/python3/dist-packages"  # where python3-torch (the same libtorch) lies


class TorchConflictError(ImportError):
    """This process holds (or would hold) a second libtorch beside the one lookat's C++ policy links."""


def mapped_libtorches():
    """The libtorch_cpu files this process has mapped (/proc/self/maps), by path."""
    try:
        with open("/proc/self/maps") as maps:
            return sorted({line.split()[-1] for line in maps if "libtorch_cpu.so" in line})
    except OSError:  # no /proc: judge by the torch module, if any
        torch = sys.modules.get("torch")
        return [getattr(torch, "__file__", "torch")] if torch is not None else []


def _foreign(path):
    return not os.path.realpath(path).startswith((DEBIAN_LIBTORCH_DIR, DEBIAN_TORCH_DIR))


class _RefuseForeignTorch(importlib.abc.MetaPathFinder):
    """After the C++ policy is loaded: `import torch` of another torch than Debian's raises instead of crashing."""

    def find_spec(self, name, path=None, target=None):
        if name != "torch":
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(name, path, target)
            if spec is None:
                continue
            if spec.origin and _foreign(spec.origin):
                raise TorchConflictError(
                    f"import torch would load {spec.origin} beside Debian's libtorch 1.13, which lookat.Policy "
                    "(the C++ policy) has loaded into this process; two libtorches cannot share a process. "
                    "Import torch in a process that does not load lookat.Policy, or run the policy through "
                    "`lookat eval` in its own process.")
            return None  # Debian's torch: let the usual finders load it
        return None


def extension():
    """lookat._lookat_policy, imported on first use; TorchConflictError where another libtorch is loaded."""
    if "lookat._lookat_policy" in sys.modules:
        return sys.modules["lookat._lookat_policy"]
    foreign = [path for path in mapped_libtorches() if _foreign(path)]
    if foreign:
        raise TorchConflictError(
            f"this process already holds another libtorch ({foreign[0]}, e.g. PyPI's torch); lookat's C++ "
            "policy links Debian's libtorch 1.13, and two libtorches cannot share a process. Evaluate the "
            "policy with `lookat eval` (or lookat.Policy in a process without torch), or train and evaluate "
            "in your own torch with the core extension (lookat.evaluate with a callable).")
    from . import _lookat_policy

    sys.meta_path.insert(0, _RefuseForeignTorch())
    return _lookat_policy
