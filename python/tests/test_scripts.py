"""The analysis scripts under scripts/ on hand-made Table 1 files."""

import json
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
ANSWER_GAP = os.path.join(ROOT, "scripts", "answer_gap.py")


def _table(tmp_path, rows):
    path = tmp_path / "table1.json"
    path.write_text(json.dumps({"split": "test", "rows": rows}))
    return str(path)


def _run(*args):
    return subprocess.run([sys.executable, ANSWER_GAP, *args], capture_output=True, text=True)


def test_answer_gap_splits_accuracy_by_where_episodes_end(tmp_path):
    # 10 episodes: 4 end in the room (3 right), 6 outside (1 right); the two
    # within 1 m are both right, and so is the third within 2 m.
    episodes = {
        "correct": [1, 1, 1, 0, 1, 0, 0, 0, 0, 0],
        "r_T": [1, 1, 1, 1, 0, 0, 0, 0, 0, 0],
        "dT": [0.5, 0.9, 1.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
    }
    path = _table(tmp_path, {"agent": {"T-30": {"episodes": episodes},
                                       "T-10": {"episodes": episodes}}})
    out = _run(path, "agent")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 4
    # T-10 before T-30, whatever the file's order.
    assert lines[2].startswith("| agent | 10 |") and lines[3].startswith("| agent | 30 |")
    cells = [c.strip() for c in lines[3].strip("|").split("|")]
    # Wilson 95% for 4 of 10: [16.8, 68.7]; 3 of 4: [30.1, 95.4]; 1 of 6:
    # [3.0, 56.4]; 2 of 2: [34.2, 100.0]; 3 of 3: [43.8, 100.0].
    assert cells[2] == "40.0 [16.8, 68.7] (10)"
    assert cells[3] == "75.0 [30.1, 95.4] (4)"
    assert cells[4] == "16.7 [3.0, 56.4] (6)"
    assert cells[5] == "100.0 [34.2, 100.0] (2)"
    assert cells[6] == "100.0 [43.8, 100.0] (3)"


def test_answer_gap_names_a_missing_row_and_writes_nothing(tmp_path):
    path = _table(tmp_path, {"agent": {"T-10": {"episodes": {"correct": [1], "r_T": [1], "dT": [0]}}}})
    out = _run(path, "nope")
    assert out.returncode != 0
    assert out.stdout == ""
    assert "no row 'nope'" in out.stderr and "agent" in out.stderr


def test_answer_gap_refuses_a_file_that_is_not_table1(tmp_path):
    path = tmp_path / "table1.json"
    path.write_text("{not json")
    out = _run(str(path))
    assert out.returncode != 0
    assert str(path) in out.stderr


CALL_BREAKDOWN = os.path.join(ROOT, "scripts", "call_breakdown.py")


def test_call_breakdown_counts_episode_ends_and_call_outcomes(tmp_path):
    # 5 T-50 episodes: cap never in the room; cap after entering it; an
    # answer outside; two answers inside (one right); 4 find-object calls
    # (2 success, 1 elsewhere, 1 cap) and one exit-room call (success).
    calls = {
        "calls": [[["find-object", 3, 50, "cap"]],
                  [["exit-room", 0, 10, "success"], ["find-object", 3, 40, "elsewhere"]],
                  [],
                  [["find-object", 3, 20, "success"]],
                  [["find-object", 3, 10, "success"]]],
        "end": ["cap", "cap", "answer", "answer", "answer"],
        "answer": ["red", "red", "blue", "red", "green"],
    }
    episodes = {"correct": [0, 0, 0, 1, 0], "r_T": [0, 0, 0, 1, 1], "r_e": [0, 1, 0, 1, 1],
                "calls": calls}
    path = _table(tmp_path, {"NMC": {"T-50": {"episodes": episodes}}})
    out = subprocess.run([sys.executable, CALL_BREAKDOWN, path, "NMC"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    rows = [l for l in out.stdout.splitlines() if l.startswith("| NMC |")]
    ends = [c.strip() for c in rows[0].strip("|").split("|")]
    assert ends[1] == "5"
    assert ends[2].endswith("(1)") and ends[2].startswith("20.0 ")  # cap, never in the room
    assert ends[3].endswith("(1)")  # cap after entering
    assert ends[4].endswith("(1)")  # answer outside
    assert ends[5].startswith("40.0 ") and ends[5].endswith("(2)")  # answer inside
    assert ends[6].startswith("50.0 ") and ends[6].endswith("(1)")  # 1 of 2 right
    fo = [c.strip() for c in rows[2].strip("|").split("|")]  # exit-room first, then find-object
    assert fo[1] == "find-object" and fo[2] == "4"
    assert fo[3].startswith("50.0 ") and fo[4].startswith("25.0 ") and fo[5].startswith("25.0 ")
    assert fo[6] == "30.0"


def test_call_breakdown_says_when_a_table_has_no_calls(tmp_path):
    path = _table(tmp_path, {"NMC": {"T-50": {"episodes": {"correct": [1], "r_T": [1], "r_e": [1]}}}})
    out = subprocess.run([sys.executable, CALL_BREAKDOWN, path], capture_output=True, text=True)
    assert out.returncode != 0 and "no subgoal calls" in out.stderr


CHECK_RESULTS = os.path.join(ROOT, "scripts", "check_results.py")


def _git_repo(tmp_path):
    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)
    git("init", "-q")
    git("config", "user.email", "t@t")
    git("config", "user.name", "t")
    (tmp_path / "f").write_text("1")
    git("add", "f")
    git("commit", "-qm", "first")
    head = subprocess.run(["git", "-C", str(tmp_path), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    return head


def _result(tmp_path, name, commit, current, readme=""):
    d = tmp_path / "results" / name
    d.mkdir(parents=True)
    (d / "PROVENANCE.json").write_text(json.dumps({"commit": commit, "current": current}))
    if readme:
        (d / "README.md").write_text(readme)


def _check(tmp_path):
    return subprocess.run([sys.executable, CHECK_RESULTS, str(tmp_path)], capture_output=True, text=True)


def test_check_results_accepts_ancestors_and_results_that_say_they_are_older(tmp_path):
    head = _git_repo(tmp_path)
    _result(tmp_path, "a", head, True)
    _result(tmp_path, "b", head, False, "# b\n\n> Older than the code: made before the fix.\n")
    out = _check(tmp_path)
    assert out.returncode == 0, out.stderr
    assert "2 committed results" in out.stdout


def test_check_results_refuses_unknown_commits_and_silent_old_results(tmp_path):
    head = _git_repo(tmp_path)
    _result(tmp_path, "a", "0123456789abcdef0123456789abcdef01234567", True)
    _result(tmp_path, "b", head, False, "# b\n\nNo word about its age.\n")
    (tmp_path / "results" / "c").mkdir()
    (tmp_path / "results" / "c" / "README.md").write_text("# c\n")
    out = _check(tmp_path)
    assert out.returncode != 0
    assert "results/a/PROVENANCE.json: commit 0123456789" in out.stderr
    assert "results/b: PROVENANCE.json says it is not current" in out.stderr
    assert "results/c: no PROVENANCE.json" in out.stderr


def test_check_results_needs_the_readme_to_name_rows_not_reproduced(tmp_path):
    head = _git_repo(tmp_path)
    d = tmp_path / "results" / "a"
    d.mkdir(parents=True)
    (d / "PROVENANCE.json").write_text(json.dumps(
        {"commit": head, "current": True, "not_reproduced": ["PACMAN (BC)", "PACMAN (BC+REINFORCE)"]}))
    (d / "README.md").write_text("# a\n\n> Not reproduced: PACMAN (BC), because ...\n")
    out = _check(tmp_path)
    assert out.returncode != 0 and "'PACMAN (BC+REINFORCE)'" in out.stderr
    (d / "README.md").write_text("# a\n\n> Not reproduced: PACMAN (BC) and PACMAN (BC+REINFORCE): ...\n")
    out = _check(tmp_path)
    assert out.returncode == 0, out.stderr


sys.path.insert(0, os.path.join(ROOT, "scripts"))
import table1_io  # noqa: E402

CKPT_ARCHIVE = os.path.join(ROOT, "scripts", "ckpt_archive.py")


def _episode_table():
    col = {"accuracy": 50.0, "count": 2,
           "episodes": {"question": [3, 7], "dT": [1.25, 0.5], "calls": {"end": ["answer", "cap"]}}}
    return {"split": "test", "rows": {"NMC": {"agent": "nmc", "T-10": dict(col), "T-50": dict(col)},
                                      "random": {"agent": "random", "T-10": dict(col)}}}


def test_table1_io_round_trip_keeps_every_episode_in_the_sidecar(tmp_path):
    path = str(tmp_path / "table1.json")
    table1_io.save(path, _episode_table())
    summary = json.load(open(path))
    assert "episodes" not in summary["rows"]["NMC"]["T-10"]
    assert summary["episodes_file"]["path"] == "table1.episodes.json.gz"
    assert table1_io.load(path) == _episode_table()
    # A copy carries the sidecar; a summary without it is refused naming it.
    copy = str(tmp_path / "b" / "table1.json")
    assert subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "table1_io.py"), "copy", path, copy]).returncode == 0
    assert table1_io.load(copy) == _episode_table()
    os.remove(str(tmp_path / "b" / "table1.episodes.json.gz"))
    try:
        table1_io.load(copy)
        raise AssertionError("a missing sidecar was not refused")
    except table1_io.TableError as e:
        assert "table1.episodes.json.gz" in str(e)


def test_check_results_refuses_a_table_without_its_sidecar(tmp_path):
    head = _git_repo(tmp_path)
    _result(tmp_path, "a", head, True)
    table1_io.save(str(tmp_path / "results" / "a" / "table1.json"), _episode_table())
    assert _check(tmp_path).returncode == 0
    os.remove(str(tmp_path / "results" / "a" / "table1.episodes.json.gz"))
    out = _check(tmp_path)
    assert out.returncode != 0 and "results/a/table1.json: does not read" in out.stderr


def test_ckpt_archive_restores_the_committed_bytes_and_refuses_other_ones(tmp_path):
    _git_repo(tmp_path)
    d = tmp_path / "results" / "s" / "ckpt"
    (d / "rl").mkdir(parents=True)
    (d / "a.ckpt").write_bytes(b"A" * 100)
    (d / "rl" / "b.ckpt").write_bytes(b"B" * 50)
    (d / "a.ckpt.json").write_text("{}")

    def run(*args):
        return subprocess.run([sys.executable, CKPT_ARCHIVE, *args], capture_output=True, text=True,
                              cwd=str(tmp_path))
    subprocess.run(["git", "-C", str(tmp_path), "add", "-A"], check=True)
    subprocess.run(["git", "-C", str(tmp_path), "commit", "-qm", "ckpts"], check=True)
    assert run("archive", "results/s/ckpt").returncode == 0
    assert not (d / "a.ckpt").exists() and (d / "a.ckpt.json").exists()
    assert run("check", "results/s/ckpt").returncode == 0
    out = tmp_path / "restored"
    assert run("restore", "results/s/ckpt", str(out)).returncode == 0
    assert (out / "a.ckpt").read_bytes() == b"A" * 100 and (out / "rl" / "b.ckpt").read_bytes() == b"B" * 50
    index = json.loads((d / "ARCHIVED.json").read_text())
    index["files"]["a.ckpt"]["sha256"] = "0" * 64
    (d / "ARCHIVED.json").write_text(json.dumps(index))
    r = run("check", "results/s/ckpt")
    assert r.returncode != 0 and "other bytes" in r.stderr


def test_check_results_fails_on_a_changed_default_naming_the_stage_and_field(tmp_path):
    head = _git_repo(tmp_path)
    _result(tmp_path, "a", head, True)
    d = tmp_path / "results" / "a"
    (d / "pacman_train.json").write_text(json.dumps(
        {"config": {"batch": 20, "lr": 1e-3, "policy": {"hidden": 256, "image_dim": 512}}}))
    prov = json.loads((d / "PROVENANCE.json").read_text())
    prov["stages"] = [{"name": "bc pacman", "record": "pacman_train.json", "field": "config",
                       "args": ["train", "bc", "--data", "-", "--model", "pacman"]}]
    (d / "PROVENANCE.json").write_text(json.dumps(prov))
    # A stand-in for nmc: prints the settings "today's code" resolves, and
    # fails unless asked for --print-config after the stage's own flags.
    fake = tmp_path / "nmc"

    def resolves(config):
        fake.write_text("#!/bin/sh\n"
                        "[ \"$1 $2 $7\" = \"train bc --print-config\" ] || exit 9\n"
                        f"echo '{json.dumps(config)}'\n")
        fake.chmod(0o755)
        return subprocess.run([sys.executable, CHECK_RESULTS, str(tmp_path), str(fake)],
                              capture_output=True, text=True)
    # The image size comes from the data, not the command: not compared.
    out = resolves({"batch": 20, "lr": 1e-3, "policy": {"hidden": 256, "image_dim": 2048}})
    assert out.returncode == 0, out.stderr
    assert "1 stages' settings equal" in out.stdout
    out = resolves({"batch": 32, "lr": 1e-3, "policy": {"hidden": 256, "image_dim": 512}})
    assert out.returncode != 0
    assert "stage 'bc pacman': field 'batch': recorded 20, today's code resolves 32" in out.stderr
    out = resolves({"batch": 20, "lr": 1e-3, "policy": {"hidden": 512, "image_dim": 512}})
    assert "field 'policy.hidden'" in out.stderr


def test_best_row_with_clean_val_refuses_a_vqa_that_picked_its_epoch_on_val(tmp_path):
    best_row = os.path.join(ROOT, "scripts", "best_row.py")
    rows = {label: {"agent": agent, "T-30": {"accuracy": acc, "count": 10}, "T-50": {"accuracy": acc, "count": 10}}
            for label, agent, acc in (("NMC (BC+A3C)", "nmc", 40.0), ("PACMAN (BC+REINFORCE)", "pacman", 30.0))}
    (tmp_path / "eval_val").mkdir()
    table = tmp_path / "eval_val" / "table1.json"
    table.write_text(json.dumps({"split": "val", "rows": rows}))
    clean, val_picked = tmp_path / "vqa_clean.ckpt", tmp_path / "vqa.ckpt"
    (tmp_path / "vqa_clean.ckpt.json").write_text(json.dumps({"config": {"held_out_train_houses": 5}}))
    (tmp_path / "vqa.ckpt.json").write_text(json.dumps({"config": {"epochs": 3}}))
    cands = tmp_path / "candidates.tsv"

    def run(vqa_nmc, vqa_pacman, *flags):
        cands.write_text(f"NMC (BC+A3C)\t--vqa\t{vqa_nmc}\t--master\tm.ckpt\t--subpolicies\ts.ckpt\t--model\tnmc\n"
                         f"PACMAN (BC+REINFORCE)\t--vqa\t{vqa_pacman}\t--pacman\tp.ckpt\t--model\tpacman\n")
        return subprocess.run([sys.executable, best_row, *flags, str(table), str(cands), str(tmp_path)],
                              capture_output=True, text=True)

    out = run(clean, clean, "--clean-val")
    assert out.returncode == 0, out.stderr
    best = json.loads(out.stdout)
    assert best["label"] == "NMC (BC+A3C)" and "clean-val" in best["chosen_by"]
    out = run(clean, val_picked, "--clean-val")
    assert out.returncode != 0 and "PACMAN (BC+REINFORCE)" in out.stderr and "picked its epoch on val" in out.stderr
    out = run(clean, tmp_path / "none.ckpt", "--clean-val")
    assert out.returncode != 0 and "none.ckpt.json" in out.stderr
    assert run(val_picked, val_picked).returncode == 0  # without --clean-val, as before
