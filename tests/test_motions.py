"""The shipped motions: the paper's four motions and the bag-carrying sequence.

Every file in motions/ lints clean and is in canonical form, and the motions are
exactly the table of the paper (docs/conventions.md) (states, controls, conditions, steps,
thresholds), rotate_right being rotate_left mirrored.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from helpers import MOTIONS, REPO, sw
from seatedwalk_dsl.loader import Loader

FILES = sorted(MOTIONS.glob("*.sw"))

# motion -> [(target, sensor, op, step in deg, paper threshold, unit)], the paper's table
TABLE = {
    "move_forward": [("T-p", "F_foot", "<=", -2, 0, "N"), ("K-p", "lK-p", "<=", -3, 51.3, "deg"),
                     ("T-p", "F_foot", ">=", +2, 75.8, "N"), ("K-p", "lK-p", ">=", +1, 90, "deg")],
    "move_backward": [("T-p", "F_foot", "<=", -2, 0, "N"), ("K-p", "K-p", ">=", +3, 90, "deg"),
                      ("T-p", "F_foot", ">=", +2, 6.3, "N"), ("K-p", "K-p", "<=", -1, 46.8, "deg")],
    "rotate_left": [("lH-p", "F_lfoot", "<=", -2, 0, "N"), ("H-r", "lH-r", ">=", +2, 30.4, "deg"),
                    ("lH-p", "F_lfoot", ">=", +2, 1.92, "N"),
                    ("rH-p", "F_rfoot", "<=", -2, 0.0, "N"),
                    ("H-r", "lH-r", "<=", -2, 4.0, "deg"),
                    ("rH-p", "F_rfoot", ">=", +2, 5.24, "N")],
}


def mirror(name: str) -> str:
    """Swap l and r in controls and foot sensors; lH-r (the condition) is kept."""
    swaps = {"lH-p": "rH-p", "rH-p": "lH-p", "F_lfoot": "F_rfoot", "F_rfoot": "F_lfoot"}
    return swaps.get(name, name)


TABLE["rotate_right"] = [(mirror(t), mirror(s), op, step, c, unit)
                         for t, s, op, step, c, unit in TABLE["rotate_left"]]


@pytest.fixture(scope="module")
def programs():
    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        loader = Loader()
        return {f.stem: loader.program(f.relative_to(REPO)) for f in FILES}
    finally:
        os.chdir(cwd)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_lints_clean(path, programs):
    program, diagnostics = programs[path.stem]
    assert diagnostics == [] and program is not None


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_is_canonical(path):
    status, out, err = sw("fmt", "--check", str(path.relative_to(REPO)))
    assert status == 0, out + err


def test_lint_and_fmt_of_the_folder():
    assert sw("lint", "motions/")[0] == 0
    assert sw("fmt", "--check", "motions/")[0] == 0


@pytest.mark.parametrize("name", sorted(TABLE))
def test_motion_is_the_papers(name, programs):
    motion = programs[name][0].motions[name]
    got = [(s.target.name, s.primary.sensor.name, s.primary.op, s.step.value,
            s.primary.threshold.value.value, s.primary.threshold.value.unit)
           for s in motion.states]
    assert got == TABLE[name]
    assert all(s.primary.threshold.kind == "taught" for s in motion.states)
    assert motion.rate_hz == 5.0
    gains = (motion.balancer.p_gain, motion.balancer.i_gain)
    assert gains == ((5.0, 0.3) if name.startswith("move") else (5.0, 0.03))
    assert {j: q.value for j, q in motion.p_init.items() if q.value} == {
        "lK-p": 90, "rK-p": 90, "lH-p": -90, "rH-p": -90}


def test_carry_bag_sequence(programs):
    program = programs["carry_bag"][0]
    (sequence,) = program.sequences.values()
    assert [(i.name, i.kind, i.repeat) for i in sequence.items] == [
        ("move_forward", "motion", 4), ("rotate_right", "motion", 1), ("move_forward", "motion", 2)]
    # used motions take the thresholds next to the file that defines them
    sources = {m.name: m.states[0].primary.threshold.source for m in program.motions.values()}
    assert sources == {"move_forward": "motions/move_forward.thresholds.yaml",
                       "rotate_right": "motions/rotate_right.thresholds.yaml"}


README_EXAMPLE = """\
# motions/move_forward.sw — Move-Forward of seated walk (paper, section IV-C)
motion move_forward
    robot musashi_olegs              # built-in robot description, or a path: robot "robots/x.yaml"
    rate 5 Hz                        # control period (default 5 Hz)
    balance buttock p 5.0 i 0.3      # PI balancer on T-r; omit the line for none
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    state lean_back:  T-p := u step -2 deg until F_foot <= C
    state extend:     K-p := u step -3 deg until lK-p <= C
    state lean_fwd:   T-p := u step +2 deg until F_foot >= C
    state bend_knees: K-p := u step +1 deg until lK-p >= C within 60 s
end
"""


def test_the_specs_example_checks_as_written(tmp_path):
    """The language reference's example must parse and check as written."""
    (tmp_path / "move_forward.sw").write_text(README_EXAMPLE)
    taught = (MOTIONS / "move_forward.thresholds.yaml").read_text().splitlines()
    (tmp_path / "move_forward.thresholds.yaml").write_text(  # taught from another text
        "\n".join(line for line in taught if not line.startswith("source_sha256")) + "\n")
    (tmp_path / "rotate_right.sw").write_text((MOTIONS / "rotate_right.sw").read_text())
    (tmp_path / "rotate_right.thresholds.yaml").write_text(
        (MOTIONS / "rotate_right.thresholds.yaml").read_text())
    (tmp_path / "carry_bag.sw").write_text((MOTIONS / "carry_bag.sw").read_text())
    status, out, _ = sw("lint", "--format", "concise", ".", cwd=tmp_path)
    assert status == 0 and out.strip() == "All checks passed (3 files checked)."
    program_ir = sw("compile", "carry_bag.sw", cwd=tmp_path)
    assert program_ir[0] == 0


def test_thresholds_record_the_motion_hash():
    from seatedwalk_dsl.thresholds import sha256
    import yaml

    for path in FILES:
        th = Path(str(path).removesuffix(".sw") + ".thresholds.yaml")
        if th.exists():
            assert yaml.safe_load(th.read_text())["source_sha256"] == sha256(path.read_text())
