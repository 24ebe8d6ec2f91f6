"""`sw run --ros2`: the run as a ROS 2 bag that rosbags reads back, message by message
against the JSON Lines log; bad bag paths refused before anything moves."""

from __future__ import annotations

import json
import math
import os
from datetime import datetime

import pytest

from helpers import REPO
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.telemetry import read_log

rosbags = pytest.importorskip("rosbags.highlevel")

FORWARD = str(REPO / "motions" / "move_forward.sw")


def _messages(path) -> dict[str, list[tuple[int, object]]]:
    """topic -> [(bag time in ns, message)] of a bag folder or a bare MCAP file."""
    out: dict[str, list] = {}
    with rosbags.AnyReader([path]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, stamp, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (stamp, reader.deserialize(raw, connection.msgtype)))
    out["types"] = types
    return out


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


@pytest.fixture(scope="module")
def forward(tmp_path_factory):
    """One loop of move_forward on the mock, with --ros2: (log, bag folder)."""
    folder = tmp_path_factory.mktemp("ros2")
    log = folder / "forward.jsonl"
    assert main(["run", FORWARD, "--log", str(log), "--ros2", "--json"]) == 0
    return log, folder / "forward.ros2"


def test_bag_folder_beside_the_log(forward):
    log, bag = forward
    assert sorted(p.name for p in bag.iterdir()) == ["forward.ros2.mcap", "metadata.yaml"]
    assert log.with_suffix(".mcap").is_file()  # the Foxglove MCAP is still written
    types = _messages(bag)["types"]
    assert types["/joint_states"] == "sensor_msgs/msg/JointState"
    assert types["/chair/pose"] == "geometry_msgs/msg/PoseStamped"
    assert types["/state"] == types["/run"] == "std_msgs/msg/String"
    assert types["/sensors/F_lfoot"] == types["/balancer/d"] == "std_msgs/msg/Float64"


def test_log_x_mcap_with_ros2_makes_x_mcap_the_ros2_one(tmp_path, forward):
    """`--log x.mcap --ros2`: x.mcap is in ROS 2 types (no folder), the JSON Lines log is
    x.jsonl beside it; the same messages as the bag folder's."""
    assert main(["run", FORWARD, "--log", str(tmp_path / "x.mcap"), "--ros2", "--json"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.jsonl", "x.mcap"]
    mine, folder = _messages(tmp_path / "x.mcap"), _messages(forward[1])
    assert mine["types"] == folder["types"]
    assert {t: len(m) for t, m in mine.items()} == {t: len(m) for t, m in folder.items()}
    assert len(read_log(tmp_path / "x.jsonl")[1]) == len(mine["/joint_states"])


def test_log_x_mcap_without_ros2_is_the_foxglove_one(tmp_path):
    assert main(["run", FORWARD, "--log", str(tmp_path / "x.mcap"), "--json"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.jsonl", "x.mcap"]
    from mcap.reader import make_reader

    with open(tmp_path / "x.mcap", "rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary.schemas and all(s.encoding != "ros2msg" for s in summary.schemas.values())


@pytest.mark.parametrize("which", ["folder", "bare mcap"])
def test_joint_states_in_radians_one_per_tick(forward, which):
    log, bag = forward
    run, ticks, _ = read_log(log)
    messages = _messages(bag if which == "folder" else bag / "forward.ros2.mcap")
    joints = messages["/joint_states"]
    robot = builtin("musashi_olegs")
    assert len(joints) == len(ticks)
    for (_, message), tick in zip(joints, ticks):
        assert list(message.name) == list(robot.joints)
        assert message.position == pytest.approx(
            [math.radians(tick["joints"][name]) for name in robot.joints], abs=1e-12)
    knee = list(robot.joints).index("lK-p")
    assert min(m.position[knee] for _, m in joints) < math.radians(60)  # the knees extended


def test_stamps_are_the_start_plus_the_tick_time(forward):
    log, bag = forward
    run, ticks, _ = read_log(log)
    start = datetime.fromisoformat(run["started"]).timestamp()
    joints = _messages(bag)["/joint_states"]
    stamps = [_stamp(m.header) for _, m in joints]
    assert stamps == pytest.approx([start + t["time"] for t in ticks], abs=1e-6)
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    assert [t for t, _ in joints] == [round(s * 1e9) for s in stamps]  # the bag's times too


def test_pose_follows_the_chair(forward):
    log, bag = forward
    _, ticks, summary = read_log(log)
    poses = _messages(bag)["/chair/pose"]
    assert len(poses) == len(ticks)
    last = poses[-1][1]
    assert last.header.frame_id == "odom"
    assert last.pose.position.x == pytest.approx(0.20, abs=0.02)
    assert last.pose.position.x == pytest.approx(summary["final_pose"]["x"], abs=1e-4)
    q = last.pose.orientation
    assert (q.x, q.y, q.z, q.w) == pytest.approx((0, 0, 0, 1))  # straight ahead


def test_states_sensors_and_balancer_match_the_log(forward):
    log, bag = forward
    run, ticks, summary = read_log(log)
    messages = _messages(bag)
    assert [m.data for _, m in messages["/state"]] == [
        f"move_forward/{t['state']} loop {t['loop']}" for t in ticks]
    assert messages["/state"][0][1].data == "move_forward/p_init loop 0"
    assert {m.data for _, m in messages["/state"]} >= {
        "move_forward/lean_back loop 1", "move_forward/bend_knees loop 1"}
    for name in ticks[0]["sensors"]:
        assert [m.data for _, m in messages[f"/sensors/{name}"]] == pytest.approx(
            [t["sensors"][name] for t in ticks])
    assert [m.data for _, m in messages["/balancer/out"]] == pytest.approx(
        [math.radians(t["balancer"]["out"]) for t in ticks])
    assert json.loads(messages["/run"][0][1].data) == run
    assert json.loads(messages["/summary"][0][1].data) == summary
    assert "/fault" not in messages


def test_a_fault_is_on_fault(tmp_path):
    log = tmp_path / "fault.jsonl"
    assert main(["run", FORWARD, "--log", str(log), "--ros2", "--no-mcap",
                 "--set", "lean_fwd=500N"]) == 1
    _, ticks, _ = read_log(log)
    faults = _messages(tmp_path / "fault.ros2")["/fault"]
    assert len(faults) == 1 and "limit reached before condition" in faults[0][1].data
    assert [m.data for _, m in faults] == [t["fault"] for t in ticks if t["fault"]]
    assert not log.with_suffix(".mcap").exists()


def test_an_earlier_bag_is_replaced(tmp_path):
    log = tmp_path / "again.jsonl"
    for loops in ("1", "2"):
        assert main(["run", FORWARD, "--log", str(log), "--ros2", "--no-mcap",
                     "--loops", loops, "--json"]) == 0
    _, ticks, _ = read_log(log)
    assert len(_messages(tmp_path / "again.ros2")["/joint_states"]) == len(ticks)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again.jsonl", "again.ros2"]


def test_a_bag_that_cannot_be_written_is_a_warning(tmp_path, capsys, monkeypatch):
    from seatedwalk_dsl.runtime import ros2

    def full(log, out, angle_unit=None):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(ros2, "write_rosbag", full)
    log = tmp_path / "x.jsonl"
    assert main(["run", FORWARD, "--log", str(log), "--ros2", "--json"]) == 0
    assert "x.ros2 not written" in capsys.readouterr().err
    assert read_log(log)[2]["faults"] == []  # the log is whole, its summary written


def _refused(tmp_path, capsys, name="x.jsonl") -> str:
    log = tmp_path / name
    assert main(["run", FORWARD, "--log", str(log), "--ros2"]) == 2
    assert not log.exists() and not log.with_suffix(".mcap").exists()
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    return err


def test_a_file_where_the_bag_goes_is_refused(tmp_path, capsys):
    (tmp_path / "x.ros2").write_text("mine")
    assert "x.ros2: is not a folder" in _refused(tmp_path, capsys)
    assert (tmp_path / "x.ros2").read_text() == "mine"


def test_a_fifo_where_the_bag_goes_is_refused(tmp_path, capsys):
    os.mkfifo(tmp_path / "x.ros2")
    assert "x.ros2: is not a folder" in _refused(tmp_path, capsys)


def test_a_folder_that_is_not_a_bag_is_kept(tmp_path, capsys):
    (tmp_path / "x.ros2").mkdir()
    (tmp_path / "x.ros2" / "notes.txt").write_text("mine")
    assert "is a folder that is not a ROS 2 bag" in _refused(tmp_path, capsys)
    assert (tmp_path / "x.ros2" / "notes.txt").read_text() == "mine"


def test_a_log_named_like_the_bag_is_refused(tmp_path, capsys):
    assert "name the log .jsonl" in _refused(tmp_path, capsys, "x.ros2")


def test_without_rosbags_a_clear_error(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "rosbags.rosbag2", None)  # as if not installed
    err = _refused(tmp_path, capsys)
    assert "--ros2 needs the rosbags library: pip install 'seatedwalk_dsl[ros2]'" in err


def test_sw_go_writes_its_loops_as_a_bag_too(tmp_path, capsys):
    log = tmp_path / "go.jsonl"
    assert main(["go", "--to", "0.4", "0", "0", "--log", str(log), "--no-mcap", "--ros2"]) == 0
    capsys.readouterr()
    messages = _messages(tmp_path / "go.ros2")
    poses = [m.pose.position.x for _, m in messages["/chair/pose"]]
    assert poses[-1] == pytest.approx(0.4, abs=0.05) and poses == sorted(poses)
    states = [m.data for _, m in messages["/state"]]
    assert any(s.startswith("move_forward") for s in states)


def test_teach_and_record_write_their_logs_as_bags_too(tmp_path):
    """`sw teach --ros2` and `sw record --ros2`: the same bag of their ticks; `--log x.mcap`
    also the Foxglove MCAP (without `--ros2`)."""
    teach = ["teach", FORWARD, "--panel", "script", "--script",
             str(REPO / "motions" / "teach" / "move_forward.yaml"),
             "--out", str(tmp_path / "t.thresholds.yaml")]
    assert main([*teach, "--log", str(tmp_path / "t.jsonl"), "--ros2"]) == 0
    ticks = read_log(tmp_path / "t.jsonl")[1]
    assert len(_messages(tmp_path / "t.ros2")["/joint_states"]) == len(ticks)
    demo = tmp_path / "demo.yaml"
    demo.write_text("moves:\n  - {move: T-p, rate: -2 deg/s, for: 1 s}\n")
    record = ["record", "--panel", "script", "--script", str(demo)]
    assert main([*record, "--log", str(tmp_path / "r.mcap"), "--ros2"]) == 0
    ticks = read_log(tmp_path / "r.jsonl")[1]
    assert len(_messages(tmp_path / "r.mcap")["/joint_states"]) == len(ticks)
    assert main([*record, "--log", str(tmp_path / "f.mcap")]) == 0
    assert (tmp_path / "f.mcap").is_file() and (tmp_path / "f.jsonl").is_file()
