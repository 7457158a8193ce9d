import json
import subprocess
import sys

import pytest

from linkage_lab import load_problem, synthesize

PAPER = {"example1": (0.0694, 0.0736), "example2": (0.0226, 0.0106),
         "example3": (0.0948, 0.0389), "example4": (0.0026, 0.0005)}


def run(*args):
    return subprocess.run([sys.executable, "-m", "linkage_lab", *args], capture_output=True, text=True)


@pytest.mark.parametrize("example", sorted(PAPER))
def test_cli_json_meets_the_papers_errors(examples_dir, example):
    out = run("solve", str(examples_dir / f"{example}.json"), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    best = data["linkages"][0]
    path, angle = PAPER[example]
    print(f"{example}: mean path error {best['mean_path_error']:.4f} (paper {path}), "
          f"max angle error {best['max_angle_error']:.4f} (paper {angle})")
    assert best["mean_path_error"] <= 1.25 * path and best["max_angle_error"] <= 1.25 * angle
    problem = load_problem(examples_dir / f"{example}.json")
    assert len(data["orientations"]) == len(problem.positions)
    for given, got in zip(problem.positions, data["orientations"]):
        if given.is_pose:
            assert got == given.angle
    for key in ("dyads", "mean_path_error", "max_angle_error", "circuit", "grashof", "fixed_pivots",
                "moving_pivots", "coupler_point", "coupler_angle"):
        assert key in best
    # linkages sorted best first, and the JSON equals the API's to_dict
    assert data == json.loads(json.dumps(synthesize(problem).to_dict()))


def test_json_linkage_states_itself(examples_dir):
    data = json.loads(run("solve", str(examples_dir / "example2.json"), "--json").stdout)
    import numpy as np

    for l in data["linkages"]:
        (f1, f2), (m1, m2) = (np.array(p) for p in l["fixed_pivots"]), (np.array(p) for p in l["moving_pivots"])
        P, zeta = np.array(l["coupler_point"]), l["coupler_angle"]
        i, j = l["dyads"]
        d1, d2 = data["dyads"][i], data["dyads"][j]
        # link lengths are the distances between the stated points
        assert np.linalg.norm(m1 - f1) == pytest.approx(d1["length"])
        assert np.linalg.norm(m2 - f2) == pytest.approx(d2["length"])
        # the moving frame sits at the coupler point turned by the coupler angle
        rot = np.array([[np.cos(zeta), -np.sin(zeta)], [np.sin(zeta), np.cos(zeta)]])
        assert m1 == pytest.approx(P + rot @ np.array(d1["moving_pivot_local"]))


def test_text_report_lists_dyads_and_linkages(examples_dir):
    out = run("solve", str(examples_dir / "example1.json"))
    assert out.returncode == 0
    assert "Dyads (fixed frame" in out.stdout and "Linkages, best first" in out.stdout


def test_refused_problem_exits_2_with_a_short_message(tmp_path):
    f = tmp_path / "p.json"
    positions = [{"x": 4.962, "y": -0.514, "angle": 0.134}, {"x": 3.85, "y": -1.48}, {"x": 1.92, "y": -0.74},
                 {"x": 0.85, "y": 0.76}, {"x": 3.36, "y": 1.65}, {"x": 4.9, "y": 1.178, "angle": 0.51}]
    f.write_text(json.dumps({"positions": positions}))
    out = run("solve", str(f))
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert "2 poses and 4 path points: add 1 mixed constraint" in out.stderr


@pytest.mark.parametrize("content, words", [("{not json", "is not JSON"),
                                            ('{"positions": [{"x": 1}]}', "positions[0].y is missing"),
                                            ('{"positions": [{"x": 1, "y": NaN}]}', "positions[0].y is nan")])
def test_invalid_files_exit_2_naming_the_field(tmp_path, content, words):
    f = tmp_path / "bad.json"
    f.write_text(content)
    out = run("solve", str(f))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert words in out.stderr


def test_plot_is_written(tmp_path, examples_dir):
    png = tmp_path / "out.png"
    out = run("solve", str(examples_dir / "example3.json"), "--plot", str(png))
    assert out.returncode == 0 and png.stat().st_size > 10_000
