"""Run the README's shell commands as written, so that what it tells a new user works.

Every command of the README's ```sh blocks runs in order, in a copy of the project's
tracked files (so that the CSVs, scripts and reports they write stay out of the working
tree), with the project's virtual environment's python; `make ...` lines are the
set-up commands themselves (CI runs `make test`; `make verify` is the baseline's page) and
the `. .venv/bin/activate` line is what the python path stands for, so both are skipped.
Prints each command with its exit code and wall time; exits non-zero, naming the command,
if any fails. Run by `make readme` (and by CI after the tests). The solver's compiled loops
go into the copy with it (`copy_compiled`), so that its first command does not compile
them again (47 s of CI's run).
"""
from __future__ import annotations

import hashlib
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def commands(readme: Path) -> list[str]:
    """The README's shell commands, in order: continuation lines joined, comments cut,
    the set-up lines left out."""
    text = readme.read_text(encoding="utf-8")
    found = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split(" #")[0].strip()
            if not line or line.startswith(("make ", ". ")):
                continue
            found.append(line)
    return found


def _numba_folder(package: Path) -> str:
    """The folder numba files a package's cached loops under, below its cache directory:
    the package folder's name and a SHA-1 of its absolute path (numba's
    `_UserProvidedCacheLocator`)."""
    path = os.path.abspath(package)
    return f"{os.path.basename(path)}_{hashlib.sha1(path.encode()).hexdigest()}"


def copy_compiled(copy: Path) -> None:
    """The analytic package's compiled loops (analytic/__pycache__/numba/, one folder per
    hash of its sources, which the copy's sources share) into `copy`, each renamed for the
    copy's path. The loops are checked against their sources' stamps, which the copy keeps
    (`shutil.copy2`); where numba names its folders otherwise, the copy compiles them
    afresh, as it would without this."""
    cache = ROOT / "analytic" / "__pycache__" / "numba"
    if not cache.is_dir():
        return
    own, theirs = _numba_folder(ROOT / "analytic"), _numba_folder(Path(copy) / "analytic")
    for sources in cache.iterdir():
        if (sources / own).is_dir():
            shutil.copytree(sources / own, Path(copy) / cache.relative_to(ROOT) / sources.name
                            / theirs)


def main() -> int:
    python = ROOT / ".venv" / "bin" / "python"
    if not python.exists():
        print(f"no {python}: run `make test` (or any make target) first", file=sys.stderr)
        return 2
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    failed = []
    with tempfile.TemporaryDirectory(prefix="readme-") as copy:
        for name in tracked:
            target = Path(copy) / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, target)
        copy_compiled(Path(copy))
        for line in commands(ROOT / "README.md"):
            argv = shlex.split(line)
            if argv[0] == "python":
                argv[0] = str(python)
            start = time.perf_counter()
            done = subprocess.run(argv, cwd=copy, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE, text=True)
            took = time.perf_counter() - start
            print(f"[{done.returncode}] {took:7.1f} s  {line}", flush=True)
            if done.returncode != 0:
                failed.append(f"{line}: exit {done.returncode}: "
                              f"{done.stderr.strip().splitlines()[-1:] or ['']}")
    for line in failed:
        print(f"failed: {line}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
