"""`cmake --install` puts the package where the prefix's Python finds it, and it imports from
there with every node type and the algorithms."""
import os
import subprocess
import sys

import pytest

BUILD = os.environ.get("AFFORDFLOW_BUILD_DIR", "")


def test_cmake_install_gives_an_importable_package(tmp_path):
    assert BUILD and os.path.isfile(os.path.join(BUILD, "CMakeCache.txt")), (
        f"AFFORDFLOW_BUILD_DIR={BUILD!r} is not a build directory")
    subprocess.run(["cmake", "--install", BUILD, "--prefix", str(tmp_path)], check=True,
                   capture_output=True)
    v = "%d.%d" % sys.version_info[:2]
    site = tmp_path / "lib" / f"python{v}" / "dist-packages"
    assert (site / "affordflow" / "__init__.py").is_file()
    code = ("import affordflow as af, sys; print(af.__file__); "
            "print(len(af.node_types()), af.algorithms.omsegi_length('BALAN'))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path, env={"PYTHONPATH": str(site), "PATH": os.environ["PATH"]})
    assert p.returncode == 0, p.stderr
    where, counts = p.stdout.splitlines()
    assert where.startswith(str(site))
    n, length = map(int, counts.split())
    assert n > 40 and length == 296
