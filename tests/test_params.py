"""Motion parameters end to end, as a user meets them: declared with defaults, passed by a
sequence and by `--param`, each run with arguments checked as a motion of its own and logged
under its own name."""

from __future__ import annotations

import json

from helpers import check_files, codes, sw

KNEE = """\
motion bend(knee = 60 deg, hold = 0.4 s)
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init K-p = 90 deg
    state down: K-p := u step -5 deg until lK-p <= knee for hold
    state up:   K-p := u step +5 deg until lK-p >= 90 deg
end

sequence two_depths
    bend x1
    bend(knee = 40 deg) x1
end
"""


def _ticks(path):
    return [json.loads(line) for line in path.read_text().splitlines()[1:-1]]


def test_a_sequence_runs_each_argument_as_its_own_motion_and_logs_it_so(tmp_path):
    (tmp_path / "m.sw").write_text(KNEE)
    program, diagnostics = check_files(tmp_path, {"m.sw": KNEE})
    assert program is not None and codes(diagnostics) == []
    assert set(program.motions) == {"bend", "bend(knee = 40 deg)"}
    status, out, err = sw("run", "m.sw", "--json", "--log", "m.jsonl", cwd=tmp_path)
    assert status == 0, err
    ticks = _ticks(tmp_path / "m.jsonl")
    deepest = {}
    for t in ticks:
        if t["state"] == "down":
            deepest[t["motion"]] = min(deepest.get(t["motion"], 90), t["joints"]["lK-p"])
    # 60 deg is reached on a step of 5 and held for two readings (0.4 s at 5 Hz): one step more
    assert deepest == {"bend": 55.0, "bend(knee = 40 deg)": 35.0}
    header = json.loads((tmp_path / "m.jsonl").read_text().splitlines()[0])
    assert set(header["run"]["states"]) == {"bend", "bend(knee = 40 deg)"}
    assert [item["params"] for item in header["run"]["items"]] == [
        {"knee": [60.0, "deg"], "hold": [0.4, "s"]}, {"knee": [40.0, "deg"], "hold": [0.4, "s"]}]


def test_param_on_the_command_line_sets_every_motion_with_it_and_the_sequence_wins(tmp_path):
    (tmp_path / "m.sw").write_text(KNEE)
    status, _, err = sw("run", "m.sw", "--param", "knee=50deg", "--log", "m.jsonl",
                        cwd=tmp_path)
    assert status == 0, err
    ticks = [t for t in _ticks(tmp_path / "m.jsonl") if t["state"] == "down"]
    assert min(t["joints"]["lK-p"] for t in ticks if t["motion"] == "bend") == 45.0
    assert min(t["joints"]["lK-p"] for t in ticks if t["motion"] != "bend") == 35.0
    status, _, err = sw("run", "m.sw", "--param", "kne=50deg", cwd=tmp_path)
    assert status == 2 and "no motion of m.sw has a parameter `kne`" in err
    status, out, err = sw("run", "m.sw", "--param", "knee=5N", cwd=tmp_path)
    assert status != 0 and "SW210" in out + err


def test_an_argument_that_breaks_the_motion_is_reported_at_the_sequence(tmp_path):
    text = KNEE.replace("bend(knee = 40 deg)", "bend(knee = -5 deg, hld = 1 s)")
    _, diagnostics = check_files(tmp_path, {"m.sw": text})
    assert codes(diagnostics) == ["SW123"]  # `hld`: no such parameter; nothing else lowered
    text = KNEE.replace("bend(knee = 40 deg)", "bend(knee = -5 deg)")
    _, diagnostics = check_files(tmp_path, {"m.sw": text})
    (d,) = diagnostics
    assert d.code == "SW505" and d.span.line == 11 and "outside the limits" in d.message


def test_the_default_motion_is_the_one_written_not_a_sequences_copy(tmp_path):
    """`sw run FILE` runs the file's last motion or sequence: here the motion `bend`, defined
    after a sequence that passes it an argument (its copy is the sequence's alone)."""
    text = "sequence deep\n    bend(knee = 40 deg)\nend\n\n" + KNEE.split("\nsequence")[0] + "\n"
    (tmp_path / "m.sw").write_text(text)
    status, _, err = sw("run", "m.sw", "--param", "knee=50deg", "--log", "m.jsonl",
                        cwd=tmp_path)
    assert status == 0, err
    ticks = [t for t in _ticks(tmp_path / "m.jsonl") if t["state"] == "down"]
    assert {t["motion"] for t in ticks} == {"bend"}
    assert min(t["joints"]["lK-p"] for t in ticks) == 45.0  # --param's, not the copy's 40
    status, _, err = sw("run", "m.sw", "--motion", "bend(knee = 40 deg)", cwd=tmp_path)
    assert status == 2 and "no motion or sequence `bend(knee = 40 deg)`" in err
