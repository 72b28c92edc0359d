"""mlb-nav train's checkpoints, last model, resume, Monitor CSVs and --dynamic; eval and
record taking the policy's env from its side file; record --format mp4 (issue 17)."""

from __future__ import annotations

import csv
import json
import warnings
from pathlib import Path

import pytest

from mlb_nav_env.cli import main
from mlb_nav_env.jobs._common import load_policy, policy_env_kwargs, require

POLICY = Path(__file__).resolve().parents[3] / "policies" / "ppo_mlb_warehouse.zip"
TINY = ["--n-envs", "2", "--net", "16", "--hyper", "n_steps=64", "--hyper", "batch_size=64",
        "--eval-episodes", "1", "--no-progress"]


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = main(["train", "--timesteps", "256", "--eval-freq", "128", "--layout", "open",
                     "--env-arg", "max_episode_steps=40", "--tensorboard", *TINY,
                     "--out", str(out)])
    assert code == 0
    return out, [str(w.message) for w in caught]


def test_a_run_keeps_best_last_checkpoints_monitors_and_no_duplicate_warning(first_run):
    out, messages = first_run
    assert not [m for m in messages if "not of the same type" in m]
    for name in ("ppo.zip", "ppo_last.zip", "evaluations.npz", "ppo_train.json"):
        assert (out / name).is_file(), name
    assert list((out / "tb").rglob("events.out.tfevents.*"))  # --tensorboard wrote its log
    assert sorted(p.name for p in (out / "ppo_checkpoints").iterdir()) == [
        "ppo_128_steps.zip", "ppo_256_steps.zip"]
    assert load_policy(out / "ppo_last.zip").model.num_timesteps == 256
    for rank in ("0", "1"):  # one Monitor CSV per training env, with whole episodes
        with (out / "monitor" / f"{rank}.monitor.csv").open() as f:
            assert f.readline().startswith("#")
            rows = list(csv.DictReader(f))
        assert rows and all(int(r["l"]) >= 1 for r in rows)
    log = json.loads((out / "ppo_train.json").read_text())
    assert log["timesteps"] == [128, 256] and log["torch_threads"] == 1
    assert log["env"] == {"id": "MLBWarehouse-v0",
                          "kwargs": {"layout": "open", "max_episode_steps": 40}}


def test_resume_continues_the_count_and_the_curve(first_run, tmp_path, capsys):
    out, _ = first_run
    res = tmp_path / "resumed"
    # no --layout: the resumed run's env (layout open) comes from ppo_train.json
    code = main(["train", "--timesteps", "512", "--eval-freq", "128", "--n-envs", "2",
                 "--eval-episodes", "1", "--no-progress",
                 "--resume", str(out / "ppo_checkpoints" / "ppo_256_steps.zip"),
                 "--out", str(res)])
    assert code == 0
    printed = capsys.readouterr().out
    assert f"wrote {res / 'evaluations.npz'}" in printed
    log = json.loads((res / "ppo_train.json").read_text())
    before = json.loads((out / "ppo_train.json").read_text())
    assert log["timesteps"] == [128, 256, 384, 512]
    assert log["success_rate"][:2] == before["success_rate"]
    assert log["start_timesteps"] == 256 and log["config"]["env_kwargs"]["layout"] == "open"
    assert load_policy(res / "ppo_last.zip").model.num_timesteps == 512
    import numpy as np

    with np.load(res / "evaluations.npz") as ev:  # the earlier evaluations come first
        assert [int(t) for t in ev["timesteps"]] == [128, 256, 384, 512]


def test_resume_refuses_a_finished_count_and_a_missing_file(first_run, tmp_path, capsys):
    out, _ = first_run
    with pytest.raises(SystemExit):
        main(["train", "--timesteps", "200", "--resume", str(out / "ppo_last.zip"),
              "--out", str(tmp_path)])
    assert "is not above the 256 steps" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--resume", str(tmp_path / "nope.zip"), "--out", str(tmp_path)])
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", *TINY, "--resume", str(out / "ppo_last.zip"), "--out", str(tmp_path)])
    assert "--hyper does not apply with --resume" in capsys.readouterr().err


def test_dynamic_policy_evaluates_in_its_own_env_and_a_mismatch_names_both_shapes(
        tmp_path, capsys):
    out = tmp_path / "dyn"
    assert main(["train", "--dynamic", "--timesteps", "64", "--layout", "open",
                 "--env-arg", "dynamic_obstacles=2", *TINY, "--out", str(out)]) == 0
    kwargs, side = policy_env_kwargs(out / "ppo.zip")
    assert side == out / "ppo_train.json"
    assert kwargs["replanning"] is True and kwargs["dynamic_obstacles"] == 2
    capsys.readouterr()
    # the dynamic policy's 53 observations: eval builds the dynamic env by itself
    assert main(["eval", "--policy", str(out / "ppo.zip"), "--episodes", "1", "--workers",
                 "1", "--out", str(tmp_path / "ev")]) == 0
    assert "1 episodes per agent on 'open'" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["eval", "--policy", str(out / "ppo.zip"), "--env-arg", "n_rays=16",
              "--episodes", "1", "--out", str(tmp_path / "ev")])
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "takes observations of shape (53,)" in err and "gives (" in err
    assert "n_rays=16" in err and "ppo_train.json" in err


def test_shipped_policy_mismatch_names_its_card(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["record", "--policy", str(POLICY), "--dynamic", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert "takes observations of shape (37,)" in err and "ppo_mlb_warehouse.json" in err


def _mp4_boxes(path: Path) -> list[bytes]:
    """The top-level box types of an MP4 file (ISO base media format)."""
    data, i, out = path.read_bytes(), 0, []
    while i + 8 <= len(data):
        size = int.from_bytes(data[i:i + 4], "big")
        out.append(data[i + 4:i + 8])
        if size < 8:
            break
        i += size
    return out


def test_record_mp4_and_format_checks(tmp_path, capsys):
    assert main(["record", "--scripted", "--layout", "open", "--query", "short", "--size",
                 "101", "75", "--frame-every", "10", "--format", "mp4",
                 "--out", str(tmp_path)]) == 0
    path = tmp_path / "episode.mp4"
    assert f"wrote {path}" in capsys.readouterr().out
    boxes = _mp4_boxes(path)
    assert boxes[0] == b"ftyp" and b"moov" in boxes and b"mdat" in boxes
    with pytest.raises(SystemExit):
        main(["record", "--scripted", "--format", "mp4", "--name", "a.gif",
              "--out", str(tmp_path)])
    assert "--format mp4 but --name 'a.gif'" in capsys.readouterr().err


def test_require_names_the_package_and_the_extra():
    with pytest.raises(ValueError, match=r"--tensorboard needs the 'no_such_pkg_x' package: "
                                         r"pip install 'mlb-nav-env\[rl\]'"):
        require("no_such_pkg_x", "--tensorboard")
