"""Ensembles on a Dask cluster whose workers share nothing with the client.

``--scheduler tcp://HOST:PORT`` connects to a running ``dask scheduler``;
``--cluster slurm|pbs`` with ``--cluster-config FILE`` starts one whose
workers are batch jobs (dask-jobqueue, :func:`load_cluster_config`). Either
way the client checks, before any work, that every worker imports this very
pebbledem version (:func:`check_versions`), and every task checks it again on
its worker (workers of a batch queue join later).

Nothing travels through a disk: a task gets its inputs as data (a cut's
configuration as a dict, the checkpoint to resume from as bytes), works in a
scratch folder of its own on the worker (``local_directory``, removed when
it ends) and returns its results as data (the summary and every file of the
run folder as bytes); the client writes the run folder, exactly as a local
run does (:func:`run_cuts`).

Lost workers. A cut with checkpoints posts each checkpoint it writes to the
scheduler (a ``distributed.Variable`` per cut, :func:`remote_cut`); the
client polls them and keeps the newest in the cut's run folder. When a
worker dies, the scheduler runs the task again on another worker, which
starts from the newest checkpoint posted (or the one it was given, whichever
is further on); a resumed cut ends with the same bits as an uninterrupted
one. A client stopped and started again reuses the finished cuts in its run
folder and resumes the others from their checkpoints there.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
import tempfile
import time
from collections.abc import Iterator
from concurrent.futures import Executor
from pathlib import Path

from ._core import InputError, __version__
from .checkpoint import Interrupted, Interrupts, read_meta
from .io import atomic_path

__all__ = ["ClusterExecutor", "connect", "check_versions", "load_cluster_config", "job_script", "remote_cut", "run_cuts", "Loopback",
           "CLUSTER_KINDS", "CLUSTER_KEYS", "VersionMismatch"]

#: Batch systems ``--cluster`` starts workers on (dask-jobqueue's classes).
CLUSTER_KINDS = {"slurm": "SLURMCluster", "pbs": "PBSCluster"}

#: Keys of a ``[slurm]`` or ``[pbs]`` section and what each means (the
#: dask-jobqueue argument it sets in brackets).
CLUSTER_KEYS = {
    "cores": "cores per job (an integer >= 1) [cores]",
    "memory": "memory per job, e.g. \"32GB\" [memory]",
    "walltime": "wall time per job, HH:MM:SS [walltime]",
    "processes": "worker processes per job, each with cores/processes threads (default: cores, one thread each) [processes]",
    "jobs": "jobs to start (default 1) [scale(jobs=...)]",
    "queue": "queue or partition [queue]",
    "account": "account or project to charge [account]",
    "prologue": "shell lines run before the worker starts, e.g. activating the environment [job_script_prologue]",
    "directives": "extra #SBATCH/#PBS directives, e.g. [\"--exclusive\"] [job_extra_directives]",
    "local_directory": "the worker's scratch folder on the node, e.g. \"$TMPDIR\" [local_directory]",
    "interface": "network interface of the workers, e.g. \"ib0\" [interface]",
    "python": "the worker's python [python]",
}

#: Seconds between looks at the running cuts' posted checkpoints.
POLL = 0.5


class VersionMismatch(InputError):
    """A worker without pebbledem, or with another version than the client's."""


def _probe() -> str | None:
    """The pebbledem version a worker imports (None: none). Sent by value, so
    it runs on a worker that lacks pebbledem."""
    try:
        import pebbledem
    except ImportError:
        return None
    return str(getattr(pebbledem, "__version__", "unknown"))


def check_versions(client) -> dict[str, str | None]:
    """Every worker's pebbledem version; refuses (:class:`VersionMismatch`,
    naming the worker) one without pebbledem or with another version than
    this client's. Workers that join later are checked by each task."""
    import cloudpickle

    here = sys.modules[__name__]
    cloudpickle.register_pickle_by_value(here)
    try:
        found = client.run(_probe)
    finally:
        cloudpickle.unregister_pickle_by_value(here)
    for addr, v in sorted(found.items()):
        _check_one(addr, v)
    return found


def _check_one(where: str, v: str | None, want: str = __version__) -> None:
    """Refuses worker ``where`` importing version ``v`` (None: none) when the client runs ``want``."""
    if v is None:
        raise VersionMismatch(f"worker {where} has no pebbledem: install pebbledem {want} there (the same wheel as "
                              "this client, docs/cluster.md)")
    if v != want:
        raise VersionMismatch(f"worker {where} runs pebbledem {v}, this client {want}: install the same wheel on "
                              "every worker (docs/cluster.md)")


def _on_worker(fn, want: str, files: dict[str, bytes], *args):
    """Runs ``fn(*args)`` on a worker after checking its version, with the
    client's input files ``files`` readable by their paths as written."""
    if __version__ != want:
        from distributed import get_worker

        _check_one(get_worker().address, __version__, want)
    from .io import provided

    with provided(files, _scratch_root()):
        return fn(*args)


def _strings(x) -> Iterator[str]:
    """Every string in ``x``: its dicts' values, lists, tuples and configs' fields."""
    import dataclasses

    if isinstance(x, str):
        yield x
    elif isinstance(x, dict):
        for v in x.values():
            yield from _strings(v)
    elif isinstance(x, (list, tuple)):
        for v in x:
            yield from _strings(v)
    elif dataclasses.is_dataclass(x) and not isinstance(x, type):
        for f in dataclasses.fields(x):
            yield from _strings(getattr(x, f.name))


class ClusterExecutor(Executor):
    """The executor of a dask.distributed client (and the batch-queue
    cluster it started, if any): ``submit`` runs a function on a worker
    after the version check, with every input file its arguments name (a
    material ``FILE.toml[:NAME]``, a saved sample ``.h5``) sent along as
    bytes; ``shutdown`` closes the client and the cluster."""

    def __init__(self, client, cluster=None) -> None:
        self.client = client
        self.cluster = cluster
        self._ex = client.get_executor(pure=False)

    def submit(self, fn, /, *args, **kwargs):
        """A ``concurrent.futures.Future`` of ``fn(*args)`` on a worker."""
        if kwargs:
            raise TypeError("ClusterExecutor.submit takes positional arguments only")
        from .io import input_files

        # The input files the job names (materials, saved samples) travel with it.
        return self._ex.submit(_on_worker, fn, __version__, input_files(_strings(args)), *args)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:  # noqa: ARG002
        self._ex.shutdown(wait=False)
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def connect(scheduler: str | None = None, cluster: str | None = None, cluster_config: str | Path | None = None,
            timeout: float = 10.0) -> ClusterExecutor:
    """A :class:`ClusterExecutor` on the scheduler at ``scheduler``, or on a
    batch-queue cluster of kind ``cluster`` (``slurm``/``pbs``) set up from
    the section of that name in ``cluster_config``; the workers' versions
    checked. Every refusal (an unreachable scheduler, an unknown key, a
    worker of another version) comes before any work."""
    if (scheduler is None) == (cluster is None):
        raise InputError("give one of --scheduler ADDRESS and --cluster slurm|pbs")
    if cluster is not None:
        spec = load_cluster_config(cluster_config, cluster)
        jq = _jobqueue_cluster(cluster, spec)
        try:
            client = _client(jq)
            jq.scale(jobs=spec.get("jobs", 1))
        except Exception:
            jq.close()
            raise
        return ClusterExecutor(client, jq)
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise InputError(f"invalid input `--scheduler` = {scheduler!r}: an address such as tcp://HOST:8786")
    client = _client(scheduler, timeout)
    try:
        check_versions(client)
    except Exception:
        client.close()
        raise
    return ClusterExecutor(client)


def _client(where, timeout: float = 10.0):
    try:
        from distributed import Client
    except ImportError:
        raise InputError("a cluster needs dask.distributed: pip install 'pebbledem[cluster]'") from None
    try:
        return Client(where, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as e:
        raise InputError(f"scheduler {where} is unreachable: {e}") from None


def load_cluster_config(path: str | Path | None, kind: str) -> dict:
    """The ``[kind]`` section of the TOML file ``path`` (``kind``: a key of
    :data:`CLUSTER_KINDS`), validated: only :data:`CLUSTER_KEYS`, ``cores``
    and ``memory`` required, each value of its type; every error names the
    file, the key and what it allows."""
    from .config import read_toml

    if kind not in CLUSTER_KINDS:
        raise InputError(f"invalid input `--cluster` = {kind!r}: one of {sorted(CLUSTER_KINDS)}")
    if path is None:
        raise InputError(f"--cluster {kind} needs --cluster-config FILE with a [{kind}] section (docs/cluster.md)")
    d = read_toml(Path(path), "cluster config")
    if kind not in d or not isinstance(d[kind], dict):
        raise InputError(f"{path}: no [{kind}] section (sections there: {sorted(d)})")
    spec = dict(d[kind])
    where = f"{path} [{kind}]"
    bad = sorted(set(spec) - set(CLUSTER_KEYS))
    if bad:
        raise InputError(f"{where}: unknown keys {bad}; allowed: {sorted(CLUSTER_KEYS)}")
    for k in ("cores", "memory"):
        if k not in spec:
            raise InputError(f"{where}: `{k}` is required ({CLUSTER_KEYS[k]})")

    def count(k: str, hi: int | None = None) -> None:
        v = spec[k]
        if not (isinstance(v, int) and not isinstance(v, bool) and v >= 1 and (hi is None or v <= hi)):
            raise InputError(f"{where}: `{k}` = {v!r}: an integer in [1, {hi if hi is not None else 'inf'}]")

    count("cores")
    if "processes" in spec:
        count("processes", spec["cores"])
    if "jobs" in spec:
        count("jobs", 10_000)
    for k in ("memory", "walltime", "queue", "account", "local_directory", "interface", "python"):
        if k in spec and not (isinstance(spec[k], str) and spec[k].strip()):
            raise InputError(f"{where}: `{k}` = {spec[k]!r}: a non-empty string ({CLUSTER_KEYS[k]})")
    if "walltime" in spec:
        parts = spec["walltime"].split(":")
        if not (len(parts) == 3 and all(p.isdigit() for p in parts) and int(parts[1]) < 60 and int(parts[2]) < 60):
            raise InputError(f"{where}: `walltime` = {spec['walltime']!r}: HH:MM:SS")
    for k in ("prologue", "directives"):
        if k in spec and not (isinstance(spec[k], list) and all(isinstance(x, str) for x in spec[k])):
            raise InputError(f"{where}: `{k}` = {spec[k]!r}: a list of strings ({CLUSTER_KEYS[k]})")
    return spec


def _jobqueue_cluster(kind: str, spec: dict, dashboard: bool = True):
    """The dask-jobqueue cluster of ``spec`` (no job submitted yet; its
    scheduler runs in this process, with a dashboard unless ``dashboard`` is
    off)."""
    try:
        import dask_jobqueue
    except ImportError:
        raise InputError(f"--cluster {kind} needs dask-jobqueue: pip install 'pebbledem[cluster]'") from None
    kw = {"cores": spec["cores"], "memory": spec["memory"], "processes": spec.get("processes", spec["cores"])}
    for k, arg in (("walltime", "walltime"), ("queue", "queue"), ("account", "account"),
                   ("prologue", "job_script_prologue"), ("directives", "job_extra_directives"),
                   ("local_directory", "local_directory"), ("interface", "interface"), ("python", "python")):
        if k in spec:
            kw[arg] = spec[k]
    if not dashboard:
        kw["scheduler_options"] = {"dashboard_address": "127.0.0.1:0"}  # its HTTP server on a free port
    return getattr(dask_jobqueue, CLUSTER_KINDS[kind])(**kw)


def job_script(kind: str, path: str | Path) -> str:
    """The batch script one worker job of ``--cluster kind --cluster-config
    path`` submits (nothing is submitted)."""
    spec = load_cluster_config(path, kind)
    jq = _jobqueue_cluster(kind, spec, dashboard=False)
    try:
        return jq.job_script()
    finally:
        jq.close()


# --- cuts on workers ---------------------------------------------------------


def _scratch_root() -> str | None:
    """The worker's local directory (None: the system's temporary folder)."""
    try:
        from distributed import get_worker

        return get_worker().local_directory
    except (ImportError, ValueError):
        return None


def _step_of(data: bytes) -> int:
    """The step a checkpoint's bytes are at."""
    with tempfile.TemporaryDirectory(prefix="pebbledem-probe-") as tmp:
        p = Path(tmp) / "checkpoint.h5"
        p.write_bytes(data)
        return int(read_meta(p)["done"])


def _posted(key: str) -> bytes | None:
    """The newest checkpoint posted for ``key`` (None: none yet)."""
    from distributed import Variable

    try:
        if int(Variable(key + ":step").get(timeout=5)) < 0:
            return None
        return Variable(key).get(timeout=5)
    except TimeoutError:
        return None


def remote_cut(config: dict, key: str, checkpoint_every: float | None, checkpoint: bytes | None) -> dict:
    """One cut on a worker: its inputs as data, its results as data. Runs in
    a scratch folder of its own, from the newest of ``checkpoint`` and the
    checkpoint last posted for ``key``; with ``checkpoint_every`` (wall
    seconds) posts each checkpoint it writes under ``key``. Returns the
    summary, every file of the run folder (relative path → bytes), and the
    traffic (bytes) it posted."""
    from .cutting.cases import CHECKPOINT
    from .cutting.config import CutConfig
    from .cutting.run import run_cut

    cfg = CutConfig.from_dict(config, "cluster cut")
    keeps = checkpoint_every is not None
    scratch = Path(tempfile.mkdtemp(prefix="pebbledem-cut-", dir=_scratch_root()))
    posted: list[int] = []
    try:
        d = scratch / "run"
        d.mkdir()
        ck = d / CHECKPOINT
        start, start_step = None, 0
        if keeps:
            for data in (checkpoint, _posted(key)):
                if data is not None and (step := _step_of(data)) > start_step:
                    start, start_step = data, step
            if start is not None:
                ck.write_bytes(start)

        def post(path: Path, step: int) -> None:
            from distributed import Variable

            data = Path(path).read_bytes()
            Variable(key).set(data)
            Variable(key + ":step").set(step)  # after the data: the client reads the step first
            posted.append(len(data))

        s = run_cut(cfg, out=d, progress=False, checkpoint=ck if keeps else None,
                    checkpoint_every_seconds=float(checkpoint_every or 60.0), resume=start is not None,
                    on_checkpoint=post if keeps else None)
        ck.unlink(missing_ok=True)
        files = {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}
        return {"summary": s, "files": files, "resumed_from_step": start_step, "checkpoints_posted": posted}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def cut_key(d: Path, config: dict) -> str:
    """The name a cut's posted checkpoints go under: its run folder and
    inputs (threads aside), so that two runs never share one."""
    inputs = {k: v for k, v in config.items() if k != "threads"}
    h = hashlib.sha1(json.dumps([str(Path(d).resolve()), inputs], sort_keys=True).encode()).hexdigest()[:16]
    return f"pebbledem-cut-{h}"


def run_cuts(ex: ClusterExecutor, jobs: dict[Path, object], checkpoint_every: float | None,
             checkpoint_name: str, heartbeat=None) -> Iterator[tuple[Path, dict, dict]]:
    """Runs the cut of every ``folder: CutConfig`` of ``jobs`` on the
    cluster (:func:`remote_cut`) and yields ``(folder, summary, traffic)``
    as each finishes, after writing its run folder: every file the worker
    returned (``summary.json`` last, so a folder with one is whole), the
    checkpoint ``checkpoint_name`` and a partial summary removed. While the
    cuts run, each posted checkpoint is written to its folder as
    ``checkpoint_name`` (a cut's folder holding one starts from it). The
    traffic is the cut's bytes: ``input_bytes`` sent, ``checkpoint_bytes``
    in ``checkpoints_posted`` checkpoints, ``result_bytes`` back. A cut that
    fails raises after the others have finished; SIGINT/SIGTERM stop the
    client (:class:`Interrupted`), and the checkpoints kept so far let the
    same command resume. ``heartbeat = (seconds, fn)``: ``fn()`` that
    often while cuts run (a report of the cuts in progress)."""
    import cloudpickle
    from distributed import Variable

    client = ex.client
    for cfg in jobs.values():  # every cut checked before any is sent
        cfg.validate()
    pending, keys, sent, last = {}, {}, {}, {}
    for d, cfg in jobs.items():
        config = json.loads(json.dumps(cfg.to_dict()))
        key = cut_key(d, config)
        ck = Path(d) / checkpoint_name
        data = ck.read_bytes() if checkpoint_every is not None and ck.exists() else None
        Variable(key + ":step", client=client).set(-1)  # nothing posted by this run yet
        args = (config, key, checkpoint_every, data)
        pending[ex.submit(remote_cut, *args)] = d
        keys[d] = key
        sent[d] = len(cloudpickle.dumps(args))
    errors: list[BaseException] = []
    beat = time.monotonic()
    with Interrupts() as irq:  # SIGINT/SIGTERM stop the loop, not the process
        while pending and irq.caught is None:
            time.sleep(POLL)
            if heartbeat is not None and time.monotonic() - beat >= heartbeat[0]:
                beat = time.monotonic()
                heartbeat[1]()
            if checkpoint_every is not None:
                for d in pending.values():
                    _keep_posted(client, keys[d], Path(d) / checkpoint_name, last)
            for f in [f for f in pending if f.done()]:
                d = pending.pop(f)
                try:
                    r = f.result()
                except Exception as e:  # the others go on; raised at the end
                    errors.append(e)
                    continue
                _write_folder(Path(d), r, checkpoint_name)
                for v in (keys[d], keys[d] + ":step"):
                    Variable(v, client=client).delete()
                traffic = {"input_bytes": sent[d], "checkpoints_posted": len(r["checkpoints_posted"]),
                           "checkpoint_bytes": int(sum(r["checkpoints_posted"])),
                           "result_bytes": int(sum(map(len, r["files"].values()))),
                           "resumed_from_step": r["resumed_from_step"]}
                yield d, r["summary"], traffic
        if irq.caught is not None:
            for f in pending:
                f.cancel()
            kept = [Path(d) / checkpoint_name for d in pending.values() if (Path(d) / checkpoint_name).exists()]
            more = f" (and {len(kept) - 1} more)" if len(kept) > 1 else ""
            raise Interrupted(irq.caught, None, kept[0] if kept else None,
                              f"the same command again resumes {'this cut' if len(kept) == 1 else 'each cut'} from the "
                              f"checkpoint kept in its run folder{more}",
                              at=f"with {len(pending)} cut{'s' if len(pending) > 1 else ''} on the cluster")
    if errors:
        raise errors[0]


def _keep_posted(client, key: str, ck: Path, last: dict) -> None:
    """Writes the checkpoint posted under ``key`` to ``ck`` when it is newer
    than the one written last."""
    from distributed import Variable

    try:
        step = int(Variable(key + ":step", client=client).get(timeout=1))
    except TimeoutError:
        return
    if step < 0 or last.get(ck) == step:
        return
    data = Variable(key, client=client).get(timeout=5)
    ck.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(ck) as tmp:
        tmp.write_bytes(data)
    last[ck] = step


def _write_folder(d: Path, r: dict, checkpoint_name: str) -> None:
    """The run folder of a finished remote cut, as a local run leaves it."""
    d.mkdir(parents=True, exist_ok=True)
    files = r["files"]
    for rel in sorted(files, key=lambda k: k == "summary.json"):
        p = d / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(p) as tmp:
            tmp.write_bytes(files[rel])
    (d / checkpoint_name).unlink(missing_ok=True)
    (d / "partial_summary.json").unlink(missing_ok=True)


# --- a cluster on this machine -----------------------------------------------


class Loopback:
    """A Dask cluster of separate processes on this machine, as a real one
    is laid out: a ``dask scheduler`` and ``workers`` ``dask worker``
    processes (one thread each, no nanny, so a killed worker stays dead),
    each started in a scratch folder of its own under ``root`` (its current
    and local directory). For tests, benchmarks and trying ``--scheduler``
    out. ``envs[k]``: extra environment of worker ``k``. Use as a context
    manager; ``address`` is the scheduler's."""

    def __init__(self, root: str | Path, workers: int = 2, envs: list[dict] | None = None, timeout: float = 60.0) -> None:
        import os
        import subprocess
        import sys

        self.root = Path(root)
        self.procs: list = []
        self.worker_dirs: list[Path] = []
        sched_dir = self.root / "scheduler"
        sched_dir.mkdir(parents=True, exist_ok=True)
        info = sched_dir / "scheduler.json"
        info.unlink(missing_ok=True)
        logs = []

        def start(args: list[str], cwd: Path, env: dict | None = None):
            log = open(cwd / "log.txt", "w")
            logs.append(log)
            p = subprocess.Popen([sys.executable, "-m", *args], cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                 env=os.environ | (env or {}))
            self.procs.append(p)
            return p

        self._logs = logs
        try:
            self.scheduler = start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                                    "--dashboard-address", "127.0.0.1:0", "--scheduler-file", str(info)], sched_dir)
            t0 = time.monotonic()
            while not info.exists():
                if time.monotonic() - t0 > timeout or self.scheduler.poll() is not None:
                    raise RuntimeError(f"the loopback scheduler did not start: {(sched_dir / 'log.txt').read_text()[-2000:]}")
                time.sleep(0.1)
            time.sleep(0.2)  # written whole
            self.address = json.loads(info.read_text())["address"]
            self.workers = []
            for k in range(workers):
                wd = self.root / f"worker-{k}"
                wd.mkdir(parents=True, exist_ok=True)
                self.worker_dirs.append(wd)
                self.workers.append(start(["distributed.cli.dask_worker", self.address, "--nthreads", "1", "--no-nanny",
                                           "--no-dashboard", "--name", f"worker-{k}", "--local-directory", str(wd)],
                                          wd, (envs or [{}] * workers)[k]))
            self._wait_workers(workers, timeout)
        except BaseException:
            self.close()
            raise

    def _wait_workers(self, n: int, timeout: float) -> None:
        from distributed import Client

        with Client(self.address, timeout=timeout) as c:
            c.wait_for_workers(n, timeout=timeout)

    def kill(self, k: int) -> None:
        """Kills worker ``k`` (SIGKILL: no goodbye to the scheduler)."""
        self.workers[k].kill()
        self.workers[k].wait()

    def close(self) -> None:
        """Stops every process (SIGTERM, then SIGKILL after 20 s)."""
        import subprocess

        for p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for log in self._logs:
            log.close()

    def __enter__(self) -> "Loopback":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
