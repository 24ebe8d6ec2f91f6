"""`sw report`: the per-loop table and the plots, from a run's log."""

from __future__ import annotations

import json

from conftest import sw


def test_table_and_plots(tmp_path):
    log = tmp_path / "carry.jsonl"
    _, out, _ = sw("run", "motions/carry_bag.sw", "--json", "--log", str(log))
    result = json.loads(out)
    status, text, err = sw("report", str(log), "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    rows = [line.split() for line in text.splitlines() if line[:6].strip().isdigit()]
    assert [r[1] for r in rows] == ["move_forward"] * 4 + ["rotate_right"] + ["move_forward"] * 2
    assert [float(r[2]) for r in rows] == [round(loop["dx"], 3) for loop in result["per_loop"]]
    assert [float(r[4]) for r in rows] == [round(loop["dyaw_deg"], 1) for loop in result["per_loop"]]
    assert f"final pose: x {result['final_pose']['x']:+.3f} m" in text
    for name in ("imbalance.png", "trajectory.png", "states.png"):
        png = (tmp_path / "plots" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000


def test_report_of_a_faulted_run(tmp_path):
    log = tmp_path / "fall.jsonl"
    sw("run", "motions/move_forward.sw", "--loops", "3", "--no-balance", "--log", str(log))
    status, text, _ = sw("report", str(log))
    assert status == 0 and "FAULT: fall" in text and text.count("move_forward ") >= 2


def test_report_of_a_killed_run(tmp_path):
    log = tmp_path / "cut.jsonl"
    sw("run", "motions/move_forward.sw", "--loops", "2", "--log", str(log))
    lines = log.read_text().splitlines()
    log.write_text("\n".join(lines[:100]) + "\n" + lines[100][:20])  # no summary, a torn line
    status, text, _ = sw("report", str(log))
    assert status == 0 and "did not end by itself" in text


def test_not_a_log(tmp_path):
    (tmp_path / "x.jsonl").write_text("hello\nworld\n")
    status, _, err = sw("report", str(tmp_path / "x.jsonl"))
    assert status == 1 and "not a log written by sw run or sw teach" in err
    status, _, err = sw("report", str(tmp_path / "missing.jsonl"))
    assert status == 2
