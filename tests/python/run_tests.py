"""ctest python_module: runs the pytest suite beside this file against the module in argv[1].

Exit 77 (ctest SKIP_RETURN_CODE) with the reason when the module was not built, or pytest or
numpy cannot be imported by this interpreter (Debian: python3-pytest python3-numpy).
"""
import os
import sys

SKIP = 77


def main():
    module_dir = sys.argv[1]
    if os.environ.get("LIQUEFY_PYTHON_BUILT", "1") in ("0", "", "OFF"):
        print("skipped: the Python module was not built (LIQUEFY_PYTHON=OFF: off under the sanitizers, "
              "else pybind11-dev python3-pybind11 python3-dev are missing; cmake's configure output says which)")
        return SKIP
    for name, package in (("pytest", "python3-pytest"), ("numpy", "python3-numpy")):
        try:
            __import__(name)
        except ImportError:
            print(f"skipped: {sys.executable} cannot import {name} (Debian {package})")
            return SKIP
    import pytest
    sys.path.insert(0, module_dir)
    os.environ["PYTHONPATH"] = module_dir + os.pathsep + os.environ.get("PYTHONPATH", "")
    here = os.path.dirname(os.path.abspath(__file__))
    # No .pytest_cache in the source tree; -rs names any test skipped.
    return pytest.main(["-q", "-rs", "-p", "no:cacheprovider", here])


if __name__ == "__main__":
    sys.exit(main())
