"""Every subcommand of ``mlb-nav`` with a table of bad arguments (issue 13): each gives
exactly one line ``mlb-nav: error: ...`` on stderr, exit code 2, no traceback, and fails
before its workload (so the table runs in seconds)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from image_headers import png_header

from mlb_nav_env.cli import main
from warehouses import save_map

# {file}: an existing plain file; {bomb}: a map YAML whose PNG declares 10^10 pixels;
# {wall}: a 40 x 60 map (0.1 m/cell, origin 0) with a wall across x = 3 m;
# {missing}: a path that does not exist; {tmp}: a fresh folder.
BAD: list[tuple[str, str]] = [
    # map export
    ("map export --resolution 1e-4 --out {tmp}/m", "above the limit of 100,000,000"),
    ("map export --resolution 0 --out {tmp}/m", "--resolution: must be finite and > 0"),
    ("map export --resolution nan --out {tmp}/m", "--resolution: must be finite"),
    ("map export --seed -1 --out {tmp}/m", "--seed: must be >= 0"),
    ("map export --name ../x --out {tmp}/m", "plain file stem"),
    ("map export --layout nope --out {tmp}/m", "nope"),
    ("map export --inflation-radius -1 --out {tmp}/m", "--inflation-radius"),
    ("map export", "--out"),
    # demo
    ("demo --repeats 0", "--repeats: must be in"),
    ("demo --out {file}", "exists and is not a directory"),
    # bench
    ("bench --repeats 0", "--repeats"),
    ("bench --out {file}", "exists and is not a directory"),
    ("bench --layouts --map {bomb} --start 1 1 --goal 2 2 --out {tmp}/b",
     "10,000,000,000 pixels, above the limit"),
    ("bench --layouts --map {wall} --start 3.05 2 --goal 5 2 --out {tmp}/b",
     "the start (3.05, 2.0) m is on an obstacle"),
    ("bench --layouts --map {wall} --start 1 2 --goal 5 2 --out {tmp}/b",
     "cannot be reached from the start"),
    ("bench --layouts --map {wall} --start 1 2 --goal 50 2 --out {tmp}/b",
     "lies outside the map"),
    ("bench --start 1 2 --goal 3 4 --out {tmp}/b", "--start and --goal need --map"),
    ("bench --layouts --map {missing} --start 1 2 --goal 3 4 --out {tmp}/b", "cannot read"),
    ("bench --resolution 0", "--resolution"),
    ("bench --layouts nope --out {tmp}/b", "nope"),
    # eval
    ("eval --seed -1", "--seed: must be >= 0"),
    ("eval --env-arg foo=1 --out {tmp}/e", "unknown argument(s) foo"),
    ("eval --env-arg resolution=0.001 --layout thesis --out {tmp}/e",
     "above the limit of 100,000,000"),
    ("eval --env-arg noequals --out {tmp}/e", "expected NAME=VALUE"),
    ("eval --episodes 0", "--episodes: must be >= 1"),
    ("eval --workers 0", "--workers"),
    ("eval --out {file}", "exists and is not a directory"),
    ("eval --planners nope --episodes 1 --layout open --out {tmp}/e", "unknown planner"),
    ("eval --policy {missing} --out {tmp}/e", "no such file"),
    ("eval --layout {bomb} --out {tmp}/e", "10,000,000,000 pixels"),
    # train
    ("train --seed -1", "--seed: must be >= 0"),
    ("train --env-arg foo=1 --timesteps 64 --n-envs 1 --out {tmp}/t", "unknown argument(s) foo"),
    ("train --hyper bogus=1 --timesteps 64 --out {tmp}/t", "--hyper bogus: not an argument"),
    ("train --hyper learning_rate=abc --timesteps 64 --out {tmp}/t",
     "--hyper learning_rate must be a finite number"),
    ("train --hyper n_steps=-5 --timesteps 64 --out {tmp}/t", "--hyper n_steps must be"),
    ("train --hyper gamma=2 --timesteps 64 --out {tmp}/t", "--hyper gamma must lie in"),
    ("train --net -5", "--net: must be in"),
    ("train --name ../x --out {tmp}/t", "plain file name inside --out"),
    ("train --timesteps 0", "--timesteps: must be >= 1"),
    ("train --n-envs 0", "--n-envs"),
    ("train --eval-freq -3", "--eval-freq"),
    ("train --out {file}", "exists and is not a directory"),
    ("train --algo dqn", "--algo"),
    # record
    ("record --scripted --seed -1", "--seed: must be >= 0"),
    ("record --scripted --frame-every 0", "--frame-every: must be in"),
    ("record --scripted --frame-every -1", "--frame-every: must be in"),
    ("record --scripted --size 100000 100000", "--size: must be in [16, 4,096]"),
    ("record --scripted --size 0 10", "--size"),
    ("record --scripted --name ../../esc.gif --out {tmp}/r", "plain file name inside --out"),
    ("record --scripted --name clip.txt --out {tmp}/r",
     "must end in .gif or .mp4 or .png"),
    ("record --scripted --out {file}", "exists and is not a directory"),
    ("record --policy {missing} --out {tmp}/r", "no such file"),
    ("record --scripted --layout nope --out {tmp}/r", "unknown layout"),
    ("record", "one of the arguments --policy --scripted is required"),
    # view
    ("view {bomb} --script {empty}", "10,000,000,000 pixels"),
    ("view {missing} --script {empty}", "cannot read"),
    ("view {wall} --layout open --script {empty}", "not both"),
    # the top level
    ("", "COMMAND"),
    ("nope", "invalid choice"),
    # mapf
    ("mapf {missing} {scen}", "cannot read"),
    ("mapf {map} {scen} --agents 0", "--agents must be a positive integer"),
    ("mapf {map} {scen} --agents 100000 --out {tmp}/m", "fewer than --agents 100000"),
    ("mapf {map} {scen} --time-limit -1 --out {tmp}/m", "time_limit must be a positive"),
    ("mapf {map} {scen} --solver nope --out {tmp}/m", "unknown MAPF solver 'nope'"),
    ("mapf {map} {scen} --seed -1 --out {tmp}/m", "seed must be a non-negative int"),
    ("mapf {map} {scen} --out {file}", "File exists"),
    ("mapf {map} {other_scen} --agents 5 --out {tmp}/m", "is for a 161 x 63 map"),
    ("mapf {file} {scen} --out {tmp}/m", "bad header line"),
]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory, movingai_dir: Path) -> dict[str, str]:
    d = tmp_path_factory.mktemp("cli_bad")
    (d / "file").write_text("not a folder\n")
    (d / "bomb.png").write_bytes(png_header(100_000, 100_000))
    (d / "bomb.yaml").write_text("image: bomb.png\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                 "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    occ = np.zeros((40, 60), bool)
    occ[:, 30] = True
    save_map(occ, d / "wall.yaml", resolution=0.1, origin=(0.0, 0.0))
    (d / "empty.jsonl").write_text("")
    data = movingai_dir
    return {"file": str(d / "file"), "bomb": str(d / "bomb.yaml"), "wall": str(d / "wall.yaml"),
            "missing": str(d / "missing.yaml"), "empty": str(d / "empty.jsonl"),
            "map": str(data / "room-32-32-4.map"),
            "scen": str(data / "room-32-32-4-random-1.scen"),
            "other_scen": str(data / "warehouse-10-20-10-2-1-random-1.scen")}


@pytest.mark.parametrize("line, expected", BAD, ids=[b[0] or "(none)" for b in BAD])
def test_bad_arguments_give_one_error_line_and_exit_2(
    line: str, expected: str, files: dict[str, str], tmp_path: Path,
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)  # anything written by mistake lands here
    argv = line.format(tmp=tmp_path, **files).split()
    with pytest.raises(SystemExit) as e:
        main(argv)
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip() and "%|" not in x]
    assert e.value.code == 2, err
    assert "Traceback" not in err
    assert len(lines) == 1 and lines[0].startswith("mlb-nav: error: "), err
    assert expected in lines[0], lines[0]
    if "esc.gif" in line or "../x" in line:
        assert not any(tmp_path.parent.glob("esc.gif")) and not any(tmp_path.parent.glob("x*"))


def test_record_episode_checks_its_sizes(tmp_path: Path) -> None:
    from mlb_nav_env.jobs.record import record_episode

    for size in ((100_000, 100_000), (0, 10), (750,)):
        with pytest.raises(ValueError, match="render_size must be 2 integers"):
            record_episode(tmp_path / "e.gif", layout="open", render_size=size)
    with pytest.raises(ValueError, match="frame_every"):
        record_episode(tmp_path / "e.gif", layout="open", frame_every=0)
    assert list(tmp_path.iterdir()) == []


def test_a_real_process_prints_one_line_and_exits_2(tmp_path: Path) -> None:
    root = Path(__file__).resolve().parents[3]
    env = {**os.environ, "PYTHONPATH": str(root)}
    run = subprocess.run([sys.executable, "-m", "mlb_nav_env.cli", "record", "--scripted",
                          "--frame-every", "0"], capture_output=True, text=True, env=env,
                         cwd=tmp_path, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "mlb-nav: error: record: argument --frame-every: must be in [1, 10,000], got 0 "
        "(see mlb-nav record --help)"]
