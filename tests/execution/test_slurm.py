"""The SLURM recipe, deploy/mpi/slurm.sbatch, submitted to a one-node cluster started here.

The fixture starts ``munged``, ``slurmctld`` and ``slurmd`` on this machine with every file they
use (key, sockets, state, spool, logs, pid files) in one temporary directory, and stops them
afterwards.  The test is skipped, with the reason, where the daemons or commands are missing,
where it does not run as root (``munged`` and ``slurmd`` as set up here need it) or where the
node does not come up.  Every wait is bounded.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from aspect_dist.events.generic import GenericData
from helpers import checkpointed_tasks, free_port, tool

pytestmark = [pytest.mark.slow, pytest.mark.mpi]

RECIPE = Path(__file__).resolve().parents[2] / "deploy" / "mpi" / "slurm.sbatch"
REPO = RECIPE.parents[2]
SYSTEM = "cyclic5"
DAEMONS = ["munged", "slurmctld", "slurmd"]
COMMANDS = ["sbatch", "sinfo", "squeue", "scancel", "scontrol"]
NODE_UP_S = 60          # how long the node may take to show up idle
JOB_S = 300             # how long the batch job may take


def _which(name: str) -> str | None:
    """A command on the PATH; daemons also in the sbin directories a non-login PATH may lack."""
    path = os.environ.get("PATH", "")
    if name in DAEMONS:
        path += os.pathsep + "/usr/sbin" + os.pathsep + "/sbin"
    return shutil.which(name, path=path)


def _tail(path: Path, lines: int = 15) -> str:
    """The last lines of a log, without the noise of MPI plugins this package does not use."""
    try:
        text = path.read_text(errors="replace").splitlines()
    except OSError:
        return f"({path.name} not written)"
    return "\n".join([line for line in text if "pmix" not in line.lower()][-lines:])


def _node_cpus(slurmd: str) -> int:
    """The CPU count ``slurmd -C`` reports for this machine, else ``os.cpu_count()``."""
    try:
        out = subprocess.run([slurmd, "-C"], capture_output=True, text=True, timeout=10).stdout
        match = re.search(r"\bCPUs=(\d+)", out)
        if match:
            return int(match.group(1))
    except (OSError, subprocess.SubprocessError):
        pass
    return os.cpu_count() or 1


class Cluster:
    """munged + slurmctld + slurmd for a one-node cluster whose files all lie in ``root``."""

    def __init__(self, root: Path, exe: dict[str, str]):
        self.root = root
        self.exe = exe
        self.conf = root / "slurm.conf"
        self.node = socket.gethostname().split(".")[0]          # what `hostname -s` prints
        self.cpus = _node_cpus(exe["slurmd"])
        self.procs: dict[str, subprocess.Popen] = {}
        self.env = dict(os.environ, SLURM_CONF=str(self.conf))
        for var in list(self.env):        # an outer allocation's variables would confuse ours
            if var.startswith(("SLURM_", "SBATCH_", "SRUN_", "SALLOC_")) and var != "SLURM_CONF":
                del self.env[var]

    def logs(self) -> str:
        """The tail of each daemon's log file, else of its stderr (munged's log in the foreground)."""
        tails = []
        for name in DAEMONS:
            for f in (self.root / f"{name}.log", self.root / f"{name}.stderr"):
                if f.exists() and f.stat().st_size:
                    tails.append(f"--- {f.name}:\n{_tail(f)}")
                    break
        return "\n".join(tails)

    def _start(self, name: str, argv: list[str]) -> None:
        # A session of its own: its process group is killed at the end, whatever it forked.
        with open(self.root / f"{name}.stderr", "wb") as stderr:
            self.procs[name] = subprocess.Popen(argv, env=self.env, cwd=self.root, start_new_session=True,
                                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                                stderr=stderr)

    def _dead(self) -> str | None:
        for name, proc in self.procs.items():
            if proc.poll() is not None:
                return f"{name} exited with status {proc.returncode}\n{self.logs()}"
        return None

    def start(self) -> None:
        root = self.root
        # munged insists on a key only root can read and a socket directory everyone can enter.
        os.chmod(root, 0o755)
        (root / "munge").mkdir(mode=0o755)
        (root / "munge-key").mkdir(mode=0o700)
        key = root / "munge-key" / "munge.key"
        key.write_bytes(os.urandom(1024))
        os.chmod(key, 0o400)
        for d in ("state", "spool"):
            (root / d).mkdir(mode=0o700)
        munge_socket = root / "munge" / "munge.socket"
        ctld_port, slurmd_port = free_port(), free_port()
        while slurmd_port == ctld_port:
            slurmd_port = free_port()
        self.conf.write_text(f"""\
ClusterName=aspecttest
SlurmctldHost={self.node}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={munge_socket}
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
StateSaveLocation={root / "state"}
SlurmdSpoolDir={root / "spool"}
SlurmctldPidFile={root / "slurmctld.pid"}
SlurmdPidFile={root / "slurmd.pid"}
SlurmctldLogFile={root / "slurmctld.log"}
SlurmdLogFile={root / "slurmd.log"}
SlurmctldDebug=info
SlurmdDebug=info
NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} State=UNKNOWN
PartitionName=test Nodes={self.node} Default=YES MaxTime=INFINITE State=UP
""")
        self._start("munged", [self.exe["munged"], "--foreground", f"--socket={munge_socket}",
                               f"--key-file={key}", f"--pid-file={root / 'munge' / 'munged.pid'}",
                               f"--log-file={root / 'munge' / 'munged.log'}",
                               f"--seed-file={root / 'munge-key' / 'munged.seed'}"])
        deadline = time.monotonic() + 20
        while not munge_socket.exists():
            if self._dead() or time.monotonic() > deadline:
                pytest.skip(f"munged did not start: {self._dead() or self.logs()}")
            time.sleep(0.1)
        self._start("slurmctld", [self.exe["slurmctld"], "-D", "-f", str(self.conf)])
        self._start("slurmd", [self.exe["slurmd"], "-D", "-f", str(self.conf), "-N", self.node])
        deadline = time.monotonic() + NODE_UP_S
        state = ""
        while True:
            dead = self._dead()
            if dead:
                pytest.skip(f"a SLURM daemon did not start: {dead}")
            try:
                state = subprocess.run([self.exe["sinfo"], "-h", "-N", "-n", self.node, "-o", "%T"],
                                       env=self.env, capture_output=True, text=True, timeout=10).stdout.strip()
            except subprocess.TimeoutExpired:
                state = "(sinfo timed out)"
            if state.rstrip("*~#!%$@^-") == "idle":
                return
            if time.monotonic() > deadline:
                pytest.skip(f"node {self.node} not idle after {NODE_UP_S} s (state {state!r}):\n{self.logs()}")
            time.sleep(0.5)

    def run(self, argv: list[str], timeout: float, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run(argv, env=kwargs.pop("env", self.env), capture_output=True, text=True,
                              timeout=timeout, **kwargs)

    def stop(self) -> None:
        """Cancel every job, then stop the daemons' process groups (SIGTERM, SIGKILL after 10 s),
        then kill whatever still carries this cluster's SLURM_CONF (job steps, their ranks)."""
        if self.procs.get("slurmctld") and self.procs["slurmctld"].poll() is None:
            try:
                self.run([self.exe["scancel"], "--full", "--user", "root"], timeout=15)
                deadline = time.monotonic() + 15
                while time.monotonic() < deadline:
                    if not self.run([self.exe["squeue"], "-h"], timeout=10).stdout.strip():
                        break
                    time.sleep(0.5)
            except (OSError, subprocess.SubprocessError):
                pass
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.procs.get(name)
            if proc is None:
                continue
            _signal_group(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
            _signal_group(proc.pid, signal.SIGKILL)
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
        marker = f"SLURM_CONF={self.conf}".encode()
        for pid in _pids_with_env(marker):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass


def _signal_group(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except OSError:
        pass


def _pids_with_env(marker: bytes) -> list[int]:
    """Processes (other than this one) whose environment holds ``marker``."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            if marker in (entry / "environ").read_bytes().split(b"\0"):
                pids.append(int(entry.name))
        except OSError:
            pass
    return pids


@pytest.fixture
def slurm_cluster():
    if not sys.platform.startswith("linux"):
        pytest.skip("the one-node SLURM cluster is set up for Linux only")
    exe = {name: _which(name) for name in DAEMONS + COMMANDS}
    missing = [name for name, path in exe.items() if path is None]
    if missing:
        pytest.skip(f"SLURM/MUNGE commands not found: {', '.join(missing)} "
                    "(Debian: apt-get install slurm-wlm munge)")
    if os.geteuid() != 0:
        pytest.skip("munged and slurmd are started as root here; not running as root")
    root = Path(tempfile.mkdtemp(prefix="aspect-slurm-"))
    cluster = Cluster(root, exe)
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)


def test_the_recipe_solves_through_slurm_as_the_serial_run_does(slurm_cluster, tmp_path):
    venv = Path(sys.executable).parent.parent
    if not (venv / "bin" / "mpiexec").exists():
        pytest.skip(f"no mpiexec beside {sys.executable} (the recipe runs the environment's own)")
    cluster = slurm_cluster
    job = cluster.root / "job"        # the job's working directory, readable by the daemons
    job.mkdir()
    env = dict(cluster.env, ASPECT_DIST_VENV=str(venv), OUTPUT=str(job / f"{SYSTEM}.json"),
               PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    log = job / "job.log"
    argv = [cluster.exe["sbatch"], "--wait", "--ntasks=2", "--time=10", f"--chdir={job}",
            f"--output={log}", str(RECIPE), SYSTEM]
    if cluster.cpus < 2:
        argv.insert(2, "--overcommit")
    try:
        submitted = cluster.run(argv, timeout=JOB_S, env=env)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the job did not finish in {JOB_S} s:\n{_tail(log)}\n{cluster.logs()}")
    assert submitted.returncode == 0, (f"sbatch exit {submitted.returncode}: {submitted.stderr}\n"
                                       f"{_tail(log, 40)}\n{cluster.logs()}")
    assert "on mpi (1 worker)" in log.read_text(), _tail(log, 40)
    assert (job / f"{SYSTEM}.ckpt").exists()          # the recipe keeps a checkpoint by default

    reference = tmp_path / f"{SYSTEM}-serial.json"
    serial = subprocess.run([tool("aspect-dist"), "solve", SYSTEM, "--backend", "serial", "--json",
                             str(reference)], env=env, capture_output=True, text=True, timeout=JOB_S)
    assert serial.returncode == 0, serial.stderr
    got, expected = json.loads((job / f"{SYSTEM}.json").read_text()), json.loads(reference.read_text())
    assert got["summary"] == expected["summary"]
    assert got["solutions"] == expected["solutions"]


PRECOMPUTE = RECIPE.with_name("precompute.sbatch")


def _job_state(cluster: Cluster, job: str) -> str:
    out = cluster.run([cluster.exe["scontrol"], "show", "job", job], timeout=10).stdout
    match = re.search(r"JobState=(\w+)", out)
    return match.group(1) if match else "(gone)"


def test_the_precompute_chain_resumes_a_job_stopped_mid_solve_and_ends_when_the_data_is_complete(slurm_cluster):
    """Job 1 is cancelled once its checkpoint holds a task; its successor resumes from the
    checkpoint, completes the quartic's parabolic data (320 points, the closed form) and
    cancels the third job of the chain."""
    venv = Path(sys.executable).parent.parent
    if not (venv / "bin" / "mpiexec").exists():
        pytest.skip(f"no mpiexec beside {sys.executable} (the recipe runs the environment's own)")
    cluster = slurm_cluster
    if cluster.cpus < 2:
        pytest.skip("each job of the chain takes 2 CPUs")
    job = cluster.root / "job"
    job.mkdir()
    data = job / "data"
    env = dict(cluster.env, ASPECT_DIST_VENV=str(venv), DATA=str(data), RESUBMIT="2",
               PATH=os.pathsep.join([str(Path(cluster.exe["sbatch"]).parent), os.environ.get("PATH", "")]),
               PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    submitted = cluster.run([cluster.exe["sbatch"], "--parsable", "--ntasks=2", "--time=10", str(PRECOMPUTE),
                             "4", "--kinds", "parabolic"], timeout=30, env=env, cwd=job)
    assert submitted.returncode == 0, submitted.stderr
    first = submitted.stdout.strip().split(";")[0]
    checkpoint = data / "generic-4-0.msgpack.parabolic.checkpoint"
    deadline = time.monotonic() + JOB_S
    while not checkpointed_tasks(checkpoint):
        assert time.monotonic() < deadline, f"no task checkpointed in {JOB_S} s:\n{cluster.logs()}"
        assert _job_state(cluster, first) in ("PENDING", "RUNNING"), _tail(job / f"aspect-dist-precompute-{first}.log")
        time.sleep(0.2)
    cluster.run([cluster.exe["scancel"], first], timeout=10)
    while cluster.run([cluster.exe["squeue"], "-h"], timeout=10).stdout.strip():
        assert time.monotonic() < deadline, f"the chain did not end in {JOB_S} s:\n{cluster.logs()}"
        time.sleep(0.5)
    logs = {int(p.stem.rsplit("-", 1)[1]): p.read_text() for p in job.glob("aspect-dist-precompute-*.log")}
    assert sorted(logs) == [int(first), int(first) + 1], logs     # the third never ran
    second = logs[int(first) + 1]
    assert "resumed from" in second and "parabolic: 320 critical points" in second, second
    assert "complete" in second and f"job {int(first) + 2} cancelled" in second, second
    assert _job_state(cluster, str(int(first) + 2)) in ("CANCELLED", "(gone)")
    assert len(GenericData.load(data / "generic-4-0.msgpack").curves["parabolic"].solutions) == 320
