"""`cmake --install` puts an importable package fsmh (with the project version) and the C ABI
(header, libraries, pkg-config file) into a prefix."""

import os
import subprocess
import sys


def test_install_into_a_prefix(tmp_path):
    build, cmake = os.environ["FSMH_BUILD_DIR"], os.environ["FSMH_CMAKE"]
    prefix = tmp_path / "prefix"
    p = subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0, p.stdout
    packages = [os.path.join(root, d) for root, dirs, _ in os.walk(prefix) for d in dirs if d == "fsmh"]
    assert len(packages) == 1, packages
    site = os.path.dirname(packages[0])
    assert os.path.relpath(site, prefix).startswith("lib/python%d.%d/" % sys.version_info[:2])
    # import it from there, in a fresh interpreter that does not see the build tree
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = site
    code = ("import fsmh, os; print(fsmh.__version__); print(os.path.dirname(fsmh.__file__)); "
            "print(int(fsmh.sweep(fsmh.paper_grid()[:50], models=['fsm'])['crash'].sum()))")
    r = subprocess.run([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       env=env, cwd=str(tmp_path))
    assert r.returncode == 0, r.stdout
    version, where, crashes = r.stdout.split()
    assert version == os.environ["FSMH_PROJECT_VERSION"]
    assert os.path.realpath(where) == os.path.realpath(packages[0])
    assert int(crashes) >= 0
    # the C ABI next to it
    assert (prefix / "include" / "fsmh_c.h").is_file()
    libdirs = [d for d in ("lib", "lib64", "lib/x86_64-linux-gnu") if (prefix / d / "libfsmh_c.a").is_file()]
    assert libdirs, "libfsmh_c.a not installed"
    lib = prefix / libdirs[0]
    assert (lib / "libfsmh_c.so.1").exists() and (lib / "pkgconfig" / "fsmh_c.pc").is_file()
    assert "Version: " + os.environ["FSMH_PROJECT_VERSION"] in (lib / "pkgconfig" / "fsmh_c.pc").read_text()
