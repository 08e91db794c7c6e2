"""compare/'s rooms depend one way: pages and figures (render) on the analysis rooms, the
analysis rooms on the runners (run), and nothing on the command line; and no package of
the project has an import cycle."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("bridge", "analytic", "fem", "compare")
#: 0 runs cases, 1 analyses them, 2 renders pages and figures, 3 is the command line
LAYERS = {"compare.run": 0, "compare.verify": 1, "compare.records": 1, "compare.audit": 1,
          "compare.fragility": 1, "compare.fragility.page": 2, "compare.render": 2,
          "compare.studies": 1, "compare.envelope": 1, "compare.envelope.page": 2,
          "compare.cli": 3, "compare.__main__": 3}
#: modules that run a study and write its page: their package entry is a page's
ENTRIES = {"compare.fragility": 2}


def modules(package: str) -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


ALL = {name: path for package in PACKAGES for name, path in modules(package).items()}


def imports(name: str, path: Path) -> set[str]:
    """The project modules `name` imports, anywhere in its text (function-level included)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")
                parent = parent[:len(parent) - node.level + 1]
                base = ".".join(parent + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in ALL else base)
    return {m for m in found if m in ALL and m != name}


def layer(name: str) -> int | None:
    if name in ENTRIES:
        return ENTRIES[name]
    best = max((p for p in LAYERS if name == p or name.startswith(p + ".")), key=len,
               default=None)
    return LAYERS[best] if best else None


def test_every_compare_module_has_a_layer():
    missing = [m for m in modules("compare") if m != "compare" and layer(m) is None]
    assert not missing, f"modules of no room: {missing}"


def test_the_rooms_depend_one_way():
    wrong = []
    for name, path in modules("compare").items():
        for target in imports(name, path):
            if target.startswith("compare.") and layer(target) > layer(name):
                wrong.append(f"{name} (layer {layer(name)}) imports {target} "
                             f"(layer {layer(target)})")
    assert not wrong, "\n".join(wrong)


def cycles(package: str) -> list[str]:
    """The import cycles between the modules of `package`, each as a path."""
    graph = {name: imports(name, path) for name, path in ALL.items()
             if name.split(".")[0] == package}
    # a package imports its own modules through its __init__ on purpose: the cycle that
    # counts is one between modules
    graph = {m: {t for t in targets if t in graph and t != package}
             for m, targets in graph.items() if m != package}
    state, found = {}, []

    def visit(node, stack):
        state[node] = "open"
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                found.append(" -> ".join(stack[stack.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return found


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycle(package):
    assert cycles(package) == []


def test_importing_the_packages_does_no_work():
    """Importing the project compiles nothing, touches no cache and reads no source for a
    hash: numba is not even imported until a solve runs its loops (`analytic.kernel.prepare`)."""
    import subprocess
    import sys
    probe = ("import sys, analytic, analytic.switched_kernel, analytic.modal_kernel, fem, "
             "bridge, compare.cli; from analytic import kernel; "
             "assert 'numba' not in sys.modules, 'numba imported'; "
             "assert not kernel._PREPARED and kernel._KERNEL is None")
    run = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr[-600:]


def test_the_first_solve_prepares_the_compiled_loops_once():
    from analytic import kernel
    if not kernel.USE_COMPILED:
        pytest.skip("numba not installed")
    import analytic
    from bridge import Bridge, GroundMotion
    resp = analytic.solve(Bridge.baseline(), GroundMotion.harmonic(0.2, t_end=0.5))
    assert kernel._PREPARED and resp.meta["backend"]["vertical"] == "compiled"
    compiled = kernel._KERNEL
    kernel.prepare()
    assert kernel._KERNEL is compiled


def test_an_empty_loop_cache_is_said_once(monkeypatch, tmp_path, capsys):
    """A fresh copy's first solve waits for numba; the user is told so once per process."""
    from analytic import kernel
    monkeypatch.setattr(kernel, "USE_COMPILED", True)
    monkeypatch.setattr(kernel, "_ANNOUNCED", False)
    monkeypatch.setattr(kernel, "_cache_dir", lambda: tmp_path / "loops")
    kernel.announce_compilation()
    kernel.announce_compilation()
    assert capsys.readouterr().err.count("compiling the solver's loops") == 1
    filled = tmp_path / "filled"
    (filled / "sub").mkdir(parents=True)
    (filled / "sub" / "loop.nbi").write_bytes(b"")
    monkeypatch.setattr(kernel, "_ANNOUNCED", False)
    monkeypatch.setattr(kernel, "_cache_dir", lambda: filled)
    kernel.announce_compilation()
    assert capsys.readouterr().err == ""


def test_a_runner_says_it_before_its_workers_compile(monkeypatch):
    """The workers compile silently (they are not the main process): the main process
    says it before it hands out the analytic cases."""
    from analytic import kernel
    from bridge import Bridge, GroundMotion
    from compare.run.cases import Case, run_all

    class Said(Exception):
        pass

    def said():
        raise Said
    monkeypatch.setattr(kernel, "announce_compilation", said)
    from compare.run.sweep import run
    case = Case(Bridge.baseline(), GroundMotion.harmonic(0.2, t_end=0.2), "analytic")
    with pytest.raises(Said):
        run_all([case], progress=False)
    with pytest.raises(Said):                  # a sweep's runner too
        run([({}, case)], cache=None, progress=False)
