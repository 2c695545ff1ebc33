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
