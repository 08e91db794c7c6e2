"""Where the workbench writes: the project root, reports/ and the cache under it, and the
default folder of a bridge's pages."""
from pathlib import Path

from bridge import Bridge

#: the project's root folder (the one holding bridge/, analytic/, fem/, compare/)
ROOT = Path(__file__).resolve().parents[2]
REPORTS = ROOT / "reports"
DEFAULT_CACHE = REPORTS / ".cache"


def default_folder(folder: Path, bridge: Bridge, kind: str = "records") -> Path:
    """reports/<kind>_<folder>/ for the baseline, reports/<bridge>/<kind>_<folder>/ else.
    A bridge named "baseline" whose values are not the baseline's is refused: it would
    write over the baseline's page."""
    name = f"{kind}_{Path(folder).resolve().name}"
    if bridge.variant != "baseline":
        return REPORTS / bridge.variant / name
    shipped = Bridge.baseline()
    if bridge != shipped:
        changed = [k for k, v in bridge.to_dict().items()
                   if k != "variant" and v != getattr(shipped, k)]
        raise ValueError(f"bridge {bridge.variant!r} differs from the shipped baseline "
                         f"({', '.join(changed)}) but carries its name, whose pages are in "
                         f"{REPORTS}: give it a name of its own (a bridge file's name = "
                         "\"...\", or Bridge.replace(variant=...)), or --out")
    return REPORTS / name
