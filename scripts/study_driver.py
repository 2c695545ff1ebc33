"""The driver of a study written as a declarative list (scripts/beyond.py
is one): the list names each job once, and this module owns what every
job shares, so no study script carries it again:

- done when its output is there: a training job whose report (CKPT.json)
  exists, a row already in its Table 1, a file a command writes; a killed
  study therefore resumes where it stopped;
- Table 1's writers take turns (flock on TABLE_DIR/.lock), so two studies
  with disjoint parts may run at once;
- every row's agent flags go into TABLE_DIR/rows.tsv (one line a row: the
  label, then its `nmc eval eqa` flags, tab-separated) for the selection
  on validation (scripts/best_row.py);
- a failed command stops the study with its exit status.

A job is a plain value (Dagger, Rl, Run, Row, Compare, ...); values that
depend on what an earlier job wrote (an RL budget after a DAgger round) are
Lazy and read when their job runs. `Study.run(parts)` runs the parts in
order."""
import fcntl
import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Union


def slug(label):
    """A row label as eval eqa names its traces file ("NMC (BC+A3C)" -> nmc_bc_a3c)."""
    return re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")


@dataclass
class Lazy:
    """A value computed when the job that holds it runs."""
    fn: Callable[[], object]

    def get(self):
        return self.fn()


Value = Union[str, int, Lazy]


def resolve(values: Sequence[Value]) -> List[str]:
    return [str(v.get() if isinstance(v, Lazy) else v) for v in values]


def steps_of(ckpt):
    """The environment steps a finished training run used (its report's env_steps)."""
    with open(ckpt + ".json") as f:
        return int(json.load(f)["env_steps"])


@dataclass
class Dagger:
    """nmc train dagger --out CKPT ARGS --set SETS (unless CKPT.json exists)."""
    ckpt: str
    args: List[Value]
    sets: List[Value] = field(default_factory=list)


@dataclass
class Rl:
    """nmc train rl --out CKPT ARGS (unless CKPT.json exists)."""
    ckpt: str
    args: List[Value]


@dataclass
class Run:
    """An nmc command with the study's common flags (unless `creates` exists)."""
    creates: str
    args: List[Value]
    stdout: Optional[str] = None  # a file for its output
    quiet: bool = True            # without `stdout`: its output discarded (else shown)


@dataclass
class Row:
    """A Table 1 row: nmc eval eqa --label LABEL FLAGS into the study's table."""
    label: str
    flags: List[Value]


@dataclass
class Compare:
    """nmc eval compare of two rows of the study's table (when both are there)."""
    a: str
    b: str
    name: str


@dataclass
class Check:
    """Stops the study with `message` (exit 2) unless `ok()`."""
    ok: Callable[[], bool]
    message: str


@dataclass
class Note:
    """A line on stdout, made when the job runs."""
    text: Callable[[], str]


@dataclass
class Call:
    """Any other step, a function of the study (the selection on val)."""
    fn: Callable[["Study"], None]


@dataclass
class When:
    """The jobs, if `cond()` holds when this job is reached."""
    cond: Callable[[], bool]
    jobs: List[object]


class Study:
    """Runs jobs on one study: `nmc` the binary, `common` the flags every
    command takes (--data, --cnn), `threads` the flags that set each
    command's threads, `table_dir` the folder of the Table 1 the rows go to,
    `name` the prefix of what it prints."""

    def __init__(self, name, nmc, common, table_dir, threads=(), bc_sets=()):
        self.name, self.nmc, self.common = name, nmc, list(common)
        self.table_dir, self.threads, self.bc_sets = table_dir, list(threads), list(bc_sets)

    def say(self, text):
        print(f"{self.name}: {text}", flush=True)

    def fail(self, message, code=2):
        print(f"{self.name}: {message}", file=sys.stderr, flush=True)
        sys.exit(code)

    def nmc_run(self, args, stdout=None, lock=False, quiet=True):
        """Runs nmc ARGS, its stdout into the file `stdout`, else discarded
        (`quiet`) or shown; under the table's lock with `lock`. A failure
        stops the study."""
        lock_file = None
        if lock:
            lock_file = open(os.path.join(self.table_dir, ".lock"), "a")
            fcntl.flock(lock_file, fcntl.LOCK_EX)
        try:
            if stdout is None and not quiet:
                rc = subprocess.run([self.nmc] + args).returncode
            else:
                with open(stdout or os.devnull, "w") as out:
                    rc = subprocess.run([self.nmc] + args, stdout=out).returncode
        finally:
            if lock_file:
                lock_file.close()
        if rc != 0:
            sys.exit(rc)

    def table_path(self):
        return os.path.join(self.table_dir, "table1.json")

    def have_row(self, label, table=None):
        t = table or self.table_path()
        if not os.path.isfile(t):
            return False
        with open(t) as f:
            return label in json.load(f)["rows"]

    def register(self, label, flags):
        """The row's agent flags in rows.tsv, once (under the table's lock)."""
        path = os.path.join(self.table_dir, "rows.tsv")
        with open(os.path.join(self.table_dir, ".lock"), "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if os.path.isfile(path):
                with open(path) as f:
                    if any(line.startswith(label + "\t") for line in f):
                        return
            with open(path, "a") as f:
                f.write("\t".join([label] + flags) + "\n")

    def run_job(self, job):
        if isinstance(job, list):
            for j in job:
                self.run_job(j)
        elif isinstance(job, When):
            if job.cond():
                self.run_job(job.jobs)
        elif isinstance(job, Dagger):
            if os.path.isfile(job.ckpt + ".json"):
                return self.say(f"{job.ckpt} done")
            sets = resolve(job.sets) + self.bc_sets
            self.nmc_run(["train", "dagger"] + self.common + ["--out", job.ckpt] + resolve(job.args) +
                         (["--set"] + sets if sets else []))
        elif isinstance(job, Rl):
            if os.path.isfile(job.ckpt + ".json"):
                return self.say(f"{job.ckpt} done")
            self.nmc_run(["train", "rl"] + self.common + ["--out", job.ckpt] + resolve(job.args))
        elif isinstance(job, Run):
            if os.path.isfile(job.creates):
                return
            args = resolve(job.args)
            self.nmc_run(args[:2] + self.common + args[2:], stdout=job.stdout,
                         quiet=job.quiet)
        elif isinstance(job, Row):
            flags = resolve(job.flags)
            self.register(job.label, flags)
            if self.have_row(job.label):
                return self.say(f"row '{job.label}' done")
            self.nmc_run(["eval", "eqa"] + self.common + ["--out", self.table_dir] + self.threads + flags +
                         ["--label", job.label], lock=True)
            self.say(f"row '{job.label}'")
        elif isinstance(job, Compare):
            if not (self.have_row(job.a) and self.have_row(job.b)):
                return
            base = os.path.join(self.table_dir, job.name)
            self.nmc_run(["eval", "compare", "--table", self.table_path(), "--a", job.a, "--b", job.b,
                          "--json", base + ".json"], stdout=base + ".txt", lock=True)
        elif isinstance(job, Check):
            if not job.ok():
                self.fail(job.message)
        elif isinstance(job, Note):
            self.say(job.text())
        elif isinstance(job, Call):
            job.fn(self)
        else:
            raise TypeError(f"unknown job {job!r}")

    def run(self, parts):
        """`parts`: (name, title, jobs) in order; each part's title is printed
        before its jobs run."""
        for name, title, jobs in parts:
            print(f"\n=== {self.name}: {title} ===", flush=True)
            self.run_job(jobs)
