"""The benchmark scripts run and print what their readers expect (no timings are judged:
the figures belong to the machine; `bench/*.py` say how they are measured)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from helpers import REPO


def run_bench(script: str, *args: str) -> dict:
    done = subprocess.run([sys.executable, str(REPO / "bench" / script), *args], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def is_summary(value) -> bool:
    return (set(value) == {"median", "min", "max"}
            and all(isinstance(v, float) and v > 0 for v in value.values())
            and value["min"] <= value["median"] <= value["max"])


def test_ik_bench_prints_solve_and_tick_costs_side_by_side():
    result = run_bench("ik.py", "--quick")
    assert result["bench"] == "ik" and result["repeats"] == 3
    machine = result["machine"]
    assert machine["python"].count(".") == 2 and machine["cpu_count"] >= 1
    ik = result["ik"]
    assert ik["target"] == "lfoot.x" and ik["chain"] == ["lH-p", "lK-p"] and ik["held"] == ["z"]
    stream, cold = ik["stream"], ik["cold"]
    assert stream["steps"] > 10 and stream["from_m"] < stream["reached_m"]
    assert is_summary(stream["us_per_solve"]) and is_summary(cold["us_per_solve"])
    assert 1 <= stream["slowest_step"]["step"] <= stream["steps"]
    assert is_summary(stream["slowest_step"]["us"])
    assert is_summary(result["engine"]["us_per_tick"])
    assert "move_forward" in result["engine"]["workload"]
    assert set(result["ratios"]) == {"stream_solve_vs_engine_tick", "cold_solve_vs_engine_tick"}
    assert all(is_summary(r) for r in result["ratios"].values())
    assert result["targets"] == {"us_per_solve": 50.0}
    assert set(result["meets"]) == {"stream_us_per_solve", "cold_us_per_solve"}
    assert all(isinstance(m, bool) for m in result["meets"].values())


@pytest.mark.sim
@pytest.mark.slow
def test_loading_bench_compares_scenes_taught_and_with_c3_halved():
    pytest.importorskip("mujoco")
    result = run_bench("loading.py", "--loops", "1", "--compare",
                       "rigid:seat.skin_s=0,seat.thigh_rest_m=[],cushion.stiffness_n_per_m=0")
    assert result["bench"] == "loading" and list(result["scenes"]) == ["sim.yaml", "rigid"]
    for runs in result["scenes"].values():
        taught, halved = runs["taught"], runs["halved"]
        assert taught["C_3_n"] == pytest.approx(2 * halved["C_3_n"], abs=0.2)  # rounded
        (loop,) = taught["loops"]
        assert loop["touchdown_load_n"] > 1 and loop["pull_start_load_n"] >= taught["C_3_n"] / 2
        lean = [t for t in taught["ticks"] if t["state"] == "lean_fwd"]
        assert lean and all({"foot_height_mm", "seat_cop_x_mm", "pelvis_pitch_deg"} <= set(t)
                            for t in lean)
    # the shipped scene: the halved lean's pull slips back along the floor, the taught holds
    shipped = result["scenes"]["sim.yaml"]
    assert shipped["halved"]["loops"][0]["soles_slid_mm"] < -100
    assert shipped["taught"]["loops"][0]["chair_moved_mm"] > 100


def test_extract_bench_prints_the_extraction_beside_the_reading():
    result = run_bench("extract.py", "--quick")
    assert result["bench"] == "extract" and result["recordings"] == 3
    assert result["ticks"] == [600, 600, 600] and result["states"] == 4
    assert result["repetitions"] >= 3
    assert result["read_s"] > 0 and result["extract_s"] > 0 and result["extract_target_s"] == 2.0


def test_plan_bench_times_the_search_beside_one_without_its_obstacle_map():
    result = run_bench("plan.py", "--quick")
    assert result["bench"] == "plan" and result["repeats"] == 1
    assert result["target_s"] == 0.5 and "straight line" in result["peer"]
    assert result["map"]["cells"] == [200, 200] and result["map"]["resolution_m"] == 0.05
    assert len(result["goals"]) == 4
    for goal in result["goals"]:
        planner = goal["planner"]
        assert planner["found"] is True and planner["time_s"] > 0 and planner["steps"] > 0
        assert planner["expansions"] > 0
        assert is_summary(planner["seconds"]) and is_summary(goal["peer"]["seconds"])
        assert is_summary(goal["ratio"]) and isinstance(goal["meets"], bool)
    assert isinstance(result["meets"], bool)


def is_latency(value, sent: int) -> bool:
    """Counts of what was sent (a straggler on a busy machine may be counted lost), and
    ordered figures: no threshold."""
    return (value["samples"] > 0 and value["samples"] + value["lost"] == sent
            and 0 < value["p50_ms"] <= value["p99_ms"] <= value["max_ms"])


@pytest.mark.slow
def test_network_bench_prints_latencies_beside_the_serial_path():
    result = run_bench("network.py", "--quick")
    assert result["bench"] == "network" and result["samples"] == 100
    assert result["machine"]["cpu_count"] >= 1 and "loopback" in result["transport"]
    assert "pseudo-terminal" in result["peer"]
    telemetry, frames = result["telemetry"], result["frames"]
    assert telemetry["rate_hz"] == 50.0 and telemetry["ticks"] >= 100 and telemetry["bytes"] > 0
    assert is_latency(telemetry["zenoh"], telemetry["ticks"])
    assert is_latency(telemetry["serial"], telemetry["ticks"])
    assert frames["rate_hz"] == 100.0 and frames["bytes"] == 25
    for path in ("serial", "bridged"):
        assert is_latency(frames[path], 100)
        assert frames[path]["crc_errors"] == frames[path]["gaps"] == 0
    assert set(result["ratios"]) == {"frame_bridged_vs_serial", "telemetry_zenoh_vs_serial"}
    assert all(set(r) == {"p50", "p99"} and all(v > 0 for v in r.values())
               for r in result["ratios"].values())
    assert result["targets"] == {"stale_after_s": 0.5, "frame_bridged_p99_ms": 10.0,
                                 "telemetry_zenoh_p99_ms": 20.0}
    assert set(result["meets"]) == {"frame_bridged_p99_ms", "telemetry_zenoh_p99_ms"}
    assert all(isinstance(m, bool) for m in result["meets"].values())
