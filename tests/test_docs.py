"""The README and docs/ say what the code does: the command-line page is a regeneration, the
links resolve, the README's make targets and commands exist."""
import re
import shlex
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import cli_docs  # noqa: E402

PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_the_command_line_page_is_generated_from_the_parser():
    assert (ROOT / "docs" / "cli.md").read_text() == cli_docs.text(), \
        "docs/cli.md is stale: run python tools/cli_docs.py"


def test_the_readme_is_an_entry_point():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 200


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_resolves(page):
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.name} links to missing {target}"


def test_the_readmes_make_targets_exist():
    makefile = (ROOT / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z][a-z-]*):", makefile, re.MULTILINE))
    for name in re.findall(r"`make ([a-z-]+)", (ROOT / "README.md").read_text()):
        assert name in targets, f"README names make {name}, which the Makefile lacks"


def test_the_readmes_commands_parse():
    from compare.cli import build_parser
    parser = build_parser()
    text = (ROOT / "README.md").read_text().replace("\\\n", " ")
    commands = re.findall(r"python -m compare ([^\n#`]+)", text)
    assert len(commands) >= 8
    for line in commands:
        argv = shlex.split(line)
        if argv == ["--help"]:
            continue
        parser.parse_args(argv)       # exits (SystemExit) on an unknown command or option


def test_the_worked_example_shows_the_shipped_file():
    """docs/inputs.md shows examples/river-crossing.toml as it is, not a version of it."""
    page = (ROOT / "docs" / "inputs.md").read_text()
    shipped = (ROOT / "examples" / "river-crossing.toml").read_text()
    body = shipped[shipped.index('name = "river-crossing"'):].rstrip()
    assert f"```toml\n{body}\n```" in page


def test_the_readme_runner_runs_every_shell_command_but_the_set_up():
    """tools/readme_commands.py (make readme, run by CI) takes every command of the README's
    shell blocks, continuation lines joined, and leaves out only the make and activate
    lines; each python -m compare one parses."""
    import sys
    sys.path.insert(0, str(ROOT / "tools"))
    import readme_commands
    found = readme_commands.commands(ROOT / "README.md")
    assert not any(c.startswith(("make ", ". ")) for c in found)
    assert "python model.py my-results.csv" in found
    assert any("--csv pulse.csv" in c and "--pga 0.5g" in c for c in found)
    text = (ROOT / "README.md").read_text()
    assert len(found) == len(re.findall(r"^python ", text, flags=re.M))


def test_the_project_points_at_nothing_outside_it():
    """A clone holds the code, the docs and the pages it writes, and nothing they cite may
    lie outside it: the paper is cited by its title, the reading of it is docs/model.md."""
    import subprocess
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if tracked.returncode != 0:
        pytest.skip("not a git checkout")
    outside = re.compile(r"\.\./shared|DESIGN\.md|seeds/")
    found = []
    for name in tracked.stdout.split():
        path = ROOT / name
        if name == "CHANGELOG.md" or path.suffix not in {".py", ".md", ".toml", ".txt", ""} \
                or not path.is_file():
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if outside.search(line) and path != Path(__file__).resolve():
                found.append(f"{name}:{number}")
    assert not found, f"references outside the repository: {found[:5]}"


def test_the_model_page_has_every_section_the_code_cites():
    cited = set()
    for path in [*ROOT.glob("*/*.py"), *ROOT.glob("*/*/*.py"), *ROOT.glob("bridge/*.toml")]:
        cited |= set(re.findall(r"docs/model\.md (§\d+)", path.read_text()))
    text = (ROOT / "docs" / "model.md").read_text()
    assert cited and all(f"### {section} " in text for section in cited), sorted(cited)
