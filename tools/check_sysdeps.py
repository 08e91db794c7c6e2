"""Install or check the system libraries openseespy's Linux wheel needs (libblas3, liblapack3).

openseespy links against the system's libblas.so.3 and liblapack.so.3; without them its import
fails with "libblas.so.3: cannot open shared object file". As root on Debian we install them
with apt-get (running `apt-get update` first, a fresh machine has no package lists); otherwise
we say which packages are missing and exit non-zero.
"""
from __future__ import annotations

import ctypes.util
import os
import shutil
import subprocess
import sys

PACKAGES = ("libblas3", "liblapack3")
LIBRARIES = ("blas", "lapack")


def missing_libraries() -> list[str]:
    return [name for name in LIBRARIES if ctypes.util.find_library(name) is None]


def main() -> int:
    missing = missing_libraries()
    if not missing:
        return 0
    if sys.platform != "linux":
        print(f"note: could not find {missing}; openseespy may need them on this platform")
        return 0
    if os.geteuid() == 0 and shutil.which("apt-get"):
        print(f"installing {' '.join(PACKAGES)} (system BLAS/LAPACK for openseespy)")
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "update", "-qq"], check=True, env=env)
        subprocess.run(["apt-get", "install", "-y", "-qq", *PACKAGES], check=True, env=env)
        if not missing_libraries():
            return 0
    print(
        "error: openseespy needs the system BLAS and LAPACK libraries "
        f"(Debian/Ubuntu packages: {' '.join(PACKAGES)}).\n"
        f"Install them as root: apt-get update && apt-get install -y {' '.join(PACKAGES)}",
        file=sys.stderr,
    )
    return 1


if __name__ == "__main__":
    sys.exit(main())
