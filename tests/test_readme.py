"""The README's experiment tables are what `sw experiments` prints.

Each table row is matched to the command's row of the same experiment, cell by cell: a
number in the README that drifts from the command's output fails here. The README writes
the command's text with typographic signs (− for -, → for ->, ≤ for <=), escapes `|` in
table cells, and may put names in backticks or a verdict in bold; nothing else differs.
"""

from __future__ import annotations

import json
import re

import pytest

from helpers import REPO, sw

README = REPO / "README.md"
IDS = ["E1", "E2", "E3", "E4", "E5", "E6", "E7"]
_TYPOGRAPHY = {"\u2212": "-", "\u2192": "->", "\u2264": "<=", "\u2265": ">="}


def plain(cell: str) -> str:
    """A README cell as the command prints it."""
    cell = cell.replace("\\|", "|").replace("`", "").replace("**", "")
    for fancy, ascii_ in _TYPOGRAPHY.items():
        cell = cell.replace(fancy, ascii_)
    return " ".join(cell.split())


def section(title: str) -> str:
    """The text of the README's `## title` section."""
    text = README.read_text(encoding="utf-8")
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert match, f"README has no section `## {title}`"
    return match.group(1)


def cells(line: str) -> list[str]:
    """The cells of one markdown table row (`\\|` inside a cell is not a separator)."""
    inner = line.strip()[1:-1]
    return [c.strip() for c in re.split(r"(?<!\\)\|", inner)]


def experiment_table(title: str, header: list[str]) -> dict[str, dict[str, str]]:
    """The table of section `title` whose header is `header`: id -> {column: cell}."""
    lines = section(title).splitlines()
    starts = [i for i, line in enumerate(lines)
              if line.startswith("|") and cells(line) == ["", *header]]
    assert len(starts) == 1, f"`## {title}`: no single table headed {header}"
    rows = {}
    for line in lines[starts[0] + 2:]:
        if not line.startswith("|"):
            break
        first, *rest = cells(line)
        assert len(rest) == len(header), f"README row has {len(rest) + 1} cells: {line}"
        eid = first.split()[0]
        assert eid not in rows, f"README lists {eid} twice in `## {title}`"
        rows[eid] = {"what": first, **dict(zip(header, rest))}
    assert list(rows) == IDS, f"`## {title}` lists {list(rows)}"
    return rows


def verdict(cell: str, ok: bool) -> None:
    """`yes` / `no` as the command's check says; a remark may follow, without numbers."""
    text = plain(cell)
    word, _, remark = text.partition(" ")
    assert word.rstrip(",") == ("yes" if ok else "no"), f"README says `{cell}`, the check: {ok}"
    assert not re.search(r"[0-9]", remark), f"a number the command does not print: `{cell}`"


def same_row(readme: dict[str, str], tool: dict, eid: str) -> None:
    assert plain(readme["what"]) == f"{eid} {tool['what']}"
    assert plain(readme["paper"]) == tool["paper"], (eid, readme["paper"], tool["paper"])


def test_the_mock_table_is_what_sw_experiments_prints():
    status, out, err = sw("experiments", "--json")
    assert "Traceback" not in err, err
    printed = {r["id"]: r for r in json.loads(out)}
    assert list(printed) == IDS
    table = experiment_table("The mock robot", ["paper", "mock", "ok"])
    for eid in IDS:
        row, tool = table[eid], printed[eid]
        same_row(row, tool, eid)
        assert plain(row["mock"]) == tool["measured"], (eid, row["mock"], tool["measured"])
        verdict(row["ok"], tool["ok"])
    assert status == (0 if all(r["ok"] for r in printed.values()) else 1)


@pytest.mark.slow
@pytest.mark.sim
def test_the_simulator_table_is_what_sw_experiments_robot_sim_prints():
    """`sw experiments --robot sim` takes some 15 s on this project's machine."""
    from seatedwalk_dsl.runtime.backends.frames import use_offscreen_gl

    use_offscreen_gl()
    pytest.importorskip("mujoco")
    status, out, err = sw("experiments", "--robot", "sim", "--json")
    assert "Traceback" not in err, err
    printed = json.loads(out)
    mock = {r["id"]: r for r in printed["mock"]}
    sim = {r["id"]: r for r in printed["sim"]}
    assert list(mock) == list(sim) == IDS
    table = experiment_table("The simulator", ["paper", "mock", "sim", "holds"])
    for eid in IDS:
        row = table[eid]
        same_row(row, sim[eid], eid)
        assert plain(row["mock"]) == mock[eid]["measured"], (eid, row["mock"],
                                                             mock[eid]["measured"])
        assert plain(row["sim"]) == sim[eid]["measured"], (eid, row["sim"], sim[eid]["measured"])
        verdict(row["holds"], sim[eid]["ok"])
    assert status == (0 if all(r["ok"] for r in [*mock.values(), *sim.values()]) else 1)


@pytest.mark.parametrize("cell, printed", [
    ("−0.149 m", "-0.149 m"),
    ("38.0 N: \\|dx\\| ≤ 0.001 m", "38.0 N: |dx| <= 0.001 m"),
    ("47 s → 17 s", "47 s -> 17 s"),
    ("E4 move_forward with `C_3` halved", "E4 move_forward with C_3 halved"),
])
def test_readme_typography_reads_as_the_commands_text(cell, printed):
    assert plain(cell) == printed


def test_a_drifted_number_is_caught():
    assert plain("−0.150 m") != "-0.149 m"
    with pytest.raises(AssertionError):
        verdict("yes (+24.6 the first loop)", True)
    with pytest.raises(AssertionError):
        verdict("**no**", True)
    verdict("yes, in part (see below)", True)
    verdict("**no**", False)


def _layout_rows() -> dict[str, str]:
    """"What is here": first cell (the paths, as written) -> second cell."""
    rows = {}
    for line in section("What is here").splitlines():
        if line.startswith("| `"):
            first, second = cells(line)[:2]
            rows[first] = second
    return rows


def test_what_is_here_names_every_package_and_module():
    """The layout table is the map a newcomer reads: every folder and module it names
    exists, and every package and module of the tree is named in it."""
    rows = _layout_rows()
    text = " ".join(f"{a} {b}" for a, b in rows.items())
    for first in rows:
        for path in re.findall(r"`([^`]+)`", first):
            folder = path if "/" in path.rstrip("/") or path.endswith("/") else None
            if folder:
                assert (REPO / path).exists(), f"the table names {path}, which is not there"
    packages = [p.parent for root in ("seatedwalk_dsl", "runtime")
                for p in (REPO / root).rglob("__init__.py") if p.parent.name != "__pycache__"]
    for package in packages:
        rel = f"{package.relative_to(REPO)}/"
        assert f"`{rel}" in text, f"{rel} is not in README's \"What is here\""
        for module in package.glob("*.py"):
            if module.stem not in ("__init__", "__main__"):
                names = (module.stem, module.name, str(module.relative_to(REPO)))
                assert any(f"`{name}`" in text for name in names), \
                    f"{module.relative_to(REPO)} is not in README's \"What is here\""


def test_the_files_the_readme_shows_are_shown_as_they_are():
    """A block that starts with a file's name (`# motions/x.sw — ...`) is that file, line
    for line, but for comment lines it may leave out."""
    def code(text: str) -> list[str]:
        return [line for line in text.splitlines() if not line.lstrip().startswith("#")]

    blocks = re.findall(r"```\n(# (motions/[^ ]+\.sw) [^\n]*\n.*?)```",
                        README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 3
    for shown, name in blocks:
        assert code(shown) == code((REPO / name).read_text(encoding="utf-8")), name
