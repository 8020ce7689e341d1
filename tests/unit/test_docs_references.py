"""Every repository path, every `python -m harness` command and every option that README.md and
docs/*.md name exists: a renamed file, a moved test or a dropped flag fails here, not in a
reader's terminal."""

from __future__ import annotations

import argparse
import contextlib
import glob
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "examples/drivetrain/README.md"]

#: where a path named in the docs lives in the checkout (module paths name the package)
PATH_ROOTS = {
    "fmu_src/": "fmu_src/",
    "harness/": "harness/",
    "tests/": "tests/",
    "examples/": "examples/",
    "docs/": "docs/",
    ".ci/": ".ci/",
    "gearset/": "fmu_src/gearset/",
    "gearset_fmu/": "fmu_src/gearset_fmu/",
}
TOP_FILES = {"build_fmu.py", "pyproject.toml", "LICENSE", "CITATION.cff", "README.md"}
#: files the docs name that a command builds (`make -C examples/c_host`)
BUILT = {"examples/c_host/c_host"}
#: other tools' command lines: their options are theirs
FOREIGN = re.compile(r"^\s*(dask |pip |pythonfmu |make |unzip |env |pytest |python -m pytest|python -m pip)")


def _help_options(main) -> set[str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
        main(["--help"])
    return set(re.findall(r"(--[a-z][\w-]*)", out.getvalue()))


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    from harness.cli import build_parser

    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _options(p: argparse.ArgumentParser) -> set[str]:
    return {s for a in p._actions for s in a.option_strings}


def _code_spans(text: str) -> list[str]:
    """Inline code spans and the lines of fenced code blocks."""
    blocks = re.findall(r"```[^\n]*\n(.*?)```", text, re.S)
    prose = re.sub(r"```[^\n]*\n.*?```", "", text, flags=re.S)
    return re.findall(r"`([^`\n]+)`", prose) + [line for b in blocks for line in b.splitlines()]


def _repo_path(token: str) -> Path | None:
    token = token.strip().rstrip(".,:;)").split("::")[0]
    if token in TOP_FILES:
        return ROOT / token
    for prefix, where in PATH_ROOTS.items():
        if token.startswith(prefix):
            return ROOT / (where + token[len(prefix) :])
    return None


def _exists(path: Path) -> bool:
    return bool(glob.glob(str(path))) if any(ch in str(path) for ch in "*?[") else path.exists()


def _named_paths(page: Path) -> list[tuple[str, Path]]:
    text = page.read_text()
    found = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):  # links and images
        if re.match(r"(https?|mailto):", target) or target.startswith("#"):
            continue
        found.append((target, (page.parent / target.split("#")[0]).resolve()))
    for span in _code_spans(text):
        for token in re.findall(r"[\w.\-/*\[\]]+", span):
            path = _repo_path(token)
            if path is not None and "/" in token or token in TOP_FILES:
                found.append((token, path))
    return [(t, p) for t, p in found if p is not None]


def _layout_paths(page: Path) -> list[tuple[str, Path]]:
    """The layout tree of the development page: top-level entries, and indented ones relative
    to the last top-level folder."""
    text = page.read_text()
    match = re.search(r"## Layout.*?```\n(.*?)```", text, re.S)
    if not match:
        return []
    found, folder = [], ROOT
    for line in match.group(1).splitlines():
        entry = re.match(r"( {0,2})([\w./-]+(?:, [\w./-]+)*)(\s|$)", line)
        if not entry:  # a continuation of the description column
            continue
        indented, names = bool(entry.group(1)), entry.group(2).split(", ")
        base = folder if indented else (ROOT / names[0]).parent
        found += [
            (name, (base if i else (folder if indented else ROOT)) / name) for i, name in enumerate(names)
        ]
        if not indented and names[0].endswith("/"):
            folder = ROOT / names[0]
    return found


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_path_exists(page):
    named = _named_paths(page) + (_layout_paths(page) if page.name == "development.md" else [])
    missing = sorted(
        {f"{token} ({path})" for token, path in named if token not in BUILT and not _exists(path)}
    )
    assert not missing, f"{page.name} names paths that do not exist: {missing}"


def test_the_path_check_can_say_no(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("See `tests/test_drivetrain.py`, `gearset/fmu_build.py` and [x](nowhere.md).\n")
    named = _named_paths(page)
    assert {t for t, p in named if not _exists(p)} == {
        "tests/test_drivetrain.py",
        "gearset/fmu_build.py",
        "nowhere.md",
    }


def _commands(text: str) -> list[tuple[str, str, list[str]]]:
    """(line, subcommand, options) of every `python -m harness SUB ...` in code."""
    out = []
    for span in _code_spans(text):
        for m in re.finditer(r"python -m harness ([a-zA-Z][\w-]*)(.*)", span):
            out.append((span, m.group(1), re.findall(r"(?<![\w-])(--[a-z][\w-]*)", m.group(2))))
    return out


def _undefined(text: str, subs: dict[str, argparse.ArgumentParser], known: set[str]) -> list[str]:
    problems = []
    spans = _code_spans(text)
    theirs = {o for s in spans if FOREIGN.match(s) for o in re.findall(r"(?<![\w-])(--[a-z][\w-]*)", s)}
    for line, sub, options in _commands(text):
        if sub.isupper():  # a placeholder: python -m harness COMMAND --help
            continue
        if sub not in subs:
            problems.append(f"{line!r}: no command {sub!r}")
            continue
        problems += [f"{line!r}: {sub} has no {o}" for o in options if o not in _options(subs[sub])]
    for span in spans:  # an option named alone must exist in some command, or in the other tool shown
        if "python -m harness" in span or "build_fmu.py" in span or FOREIGN.match(span):
            continue
        problems += [
            f"{span!r}: no command takes {o}"
            for o in re.findall(r"(?<![\w-])(--[a-z][\w-]*)", span)
            if o not in known | theirs
        ]
    return problems


@pytest.fixture(scope="module")
def cli():
    from gearset_fmu.build import main as build_main
    from harness.bench.host_safety import main as host_safety_main

    subs = _subparsers()
    known = set().union(*(_options(p) for p in subs.values()))
    known |= _help_options(build_main) | _help_options(host_safety_main)
    return subs, known, _help_options(build_main)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_command_and_option_exists(page, cli):
    subs, known, build_options = cli
    text = page.read_text()
    problems = _undefined(text, subs, known)
    for span in _code_spans(text):
        for m in re.finditer(r"build_fmu\.py(.*)", span):
            options = re.findall(r"(--[a-z][\w-]*)", m.group(1))
            problems += [f"{span!r}: build_fmu.py has no {o}" for o in options if o not in build_options]
    assert not problems, "\n".join(problems)


def test_the_option_check_can_say_no(cli):
    subs, known, _ = cli
    text = (
        "Run `python -m harness compare --preset spur_pair`, `python -m harness plot` and `--no-such-flag`."
    )
    problems = _undefined(text, subs, known)
    assert len(problems) == 3, problems
    assert "compare has no --preset" in problems[0] and "no command 'plot'" in problems[1]
