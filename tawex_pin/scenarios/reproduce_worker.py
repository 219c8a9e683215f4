"""The worker processes of ``tawex reproduce --jobs N`` (N > 1) and the loop that feeds them.

:func:`run_pool` starts ``jobs`` workers (``python -m tawex_pin.scenarios.reproduce_worker``,
each in its own process group, one BLAS/OpenMP thread), hands each the next step of the
schedule when it is free and collects the step's ``summary.json`` entry. A worker runs the
step exactly as ``jobs = 1`` does (:func:`run_step`), so the numbers are the same.

Protocol: the worker reads from its stdin the parent's ``sys.path``, then pickled tasks
``(step, params, out, quick, inner_workers)`` (each an 8-byte length, then the pickle; end of
input: stop), and writes each step's pickled entry to the file descriptor given on its
command line. Its stdout and stderr are pipes read by one
thread each: before and after a step the worker writes a marker line (``\\x1e`` + step name),
and every other line is copied to the run's stream (stdout) or to stderr prefixed with
``[step]``, so the lines of concurrent steps stay readable.

A worker that dies (a crash, killed from outside) fails its step (recorded as ``failed``, the
others go on, on a fresh worker). ``KeyboardInterrupt`` (Ctrl-C, SIGINT to the command)
interrupts every worker's process group (its pools included), kills what is left after
:data:`GRACE_S`, and propagates: no summary is written.
"""

from __future__ import annotations

import os
import pickle
import resource
import select
import signal
import struct
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path
from typing import IO, Any

from ..exceptions import TawexError

__all__ = ["GRACE_S", "cpu_seconds", "inner_workers", "run_pool", "run_step"]

#: Processes a step's own pool may start (the identification study's workers, the design
#: optimisation's executor); ``None``: every core (``jobs = 1``). A worker sets it to
#: :func:`inner_workers` of the run's ``jobs`` before each step.
step_pool_workers: int | None = None

#: Seconds the workers get to clean up after SIGINT (temporary directories) before SIGKILL.
GRACE_S = 3.0
_MARK = "\x1e"
_HEADER = struct.Struct("<Q")


def inner_workers(jobs: int) -> int | None:
    """Processes of a step's own pool when ``jobs`` steps run at once: ``cpus // jobs`` (at
    least 1); ``None`` (all cores) for ``jobs = 1``."""
    from ..design.executors import usable_cpus

    return None if jobs <= 1 else max(1, usable_cpus() // jobs)


def cpu_seconds() -> float:
    """User + system CPU time of this process and of its waited-for children [s]."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


def run_step(step: Any, params: Any, out: Path, quick: bool) -> dict[str, Any]:
    """Run one :class:`~.reproduce.Step`: its ``summary.json`` entry (status, wall and CPU
    seconds, preset, result), the same in this process and in a worker.

    A :class:`TawexError` (or a bug) is recorded as ``failed``; ``KeyboardInterrupt`` and
    ``SystemExit`` propagate.
    """
    t0, c0 = time.perf_counter(), cpu_seconds()
    try:
        result = step.run(params, out, quick)
        status = "ok"
    except TawexError as exc:
        result, status = {"error": str(exc)}, "failed"
    except Exception as exc:  # a bug: report it, keep going, fail at the end
        result = {"error": f"{type(exc).__name__}: {exc}",
                  "traceback": traceback.format_exc()}
        status = "failed"
    return {"status": status, "seconds": time.perf_counter() - t0,
            "cpu_seconds": cpu_seconds() - c0,
            "preset": params.name if step.uses_params else "own", "result": result}


def _write_msg(f: IO[bytes], obj: Any) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    f.write(_HEADER.pack(len(data)) + data)
    f.flush()


def _read_exact(fd: int, n: int) -> bytes | None:
    parts, got = [], 0
    while got < n:
        b = os.read(fd, n - got)
        if not b:
            return None
        parts.append(b)
        got += len(b)
    return b"".join(parts)


def _read_msg_fd(fd: int) -> Any:
    """The next message on ``fd``; ``None`` at end of file (the writer is gone)."""
    head = _read_exact(fd, _HEADER.size)
    if head is None:
        return None
    body = _read_exact(fd, _HEADER.unpack(head)[0])
    return None if body is None else pickle.loads(body)


# --------------------------------------------------------------------------------------------
# the parent's side
# --------------------------------------------------------------------------------------------


class _Worker:
    """One worker process, its result pipe and the threads copying its output."""

    def __init__(self, env: dict[str, str], stream: Any, lock: threading.Lock) -> None:
        r, w = os.pipe()
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "tawex_pin.scenarios.reproduce_worker", str(w)],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                pass_fds=(w,), env=env, start_new_session=True)
        except BaseException:
            os.close(r)
            os.close(w)
            raise
        os.close(w)
        self.send(sys.path)  # the modules this process sees (a test's helpers, say)
        self.result_fd = r
        self.step: Any = None
        """The :class:`~.reproduce.Step` it runs (None: idle)."""
        self.threads = [threading.Thread(target=_copy_lines, args=(pipe, dest, lock),
                                         daemon=True)
                        for pipe, dest in ((self.proc.stdout, stream),
                                           (self.proc.stderr, sys.stderr))]
        for t in self.threads:
            t.start()

    def send(self, task: Any) -> None:
        """Hand over a task (a worker that died already shows as such on its result pipe)."""
        assert self.proc.stdin is not None
        try:
            _write_msg(self.proc.stdin, task)
        except OSError:
            pass

    def close(self, timeout: float) -> None:
        """Ask the worker to stop (end of its input), wait, kill its group if it does not."""
        try:
            if self.proc.stdin is not None:
                self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
        self._finish()

    def interrupt(self) -> None:
        """SIGINT to the worker's process group (the worker and its pools)."""
        _signal_group(self.proc.pid, signal.SIGINT)

    def kill(self) -> None:
        """SIGKILL to the worker's process group, and reap the worker."""
        _signal_group(self.proc.pid, signal.SIGKILL)
        self.proc.wait()

    def _finish(self) -> None:
        for t in self.threads:
            t.join(timeout=5.0)
        try:
            os.close(self.result_fd)
        except OSError:
            pass
        for f in (self.proc.stdin, self.proc.stdout, self.proc.stderr):
            try:
                if f is not None:
                    f.close()
            except OSError:
                pass


def _signal_group(pid: int, sig: int) -> None:
    try:
        os.killpg(pid, sig)  # the worker leads its own group (start_new_session)
    except (ProcessLookupError, PermissionError):
        pass


def _copy_lines(pipe: IO[bytes], dest: Any, lock: threading.Lock) -> None:
    """Copy ``pipe`` to ``dest`` line by line, each prefixed with the current step."""
    step = ""
    for raw in iter(pipe.readline, b""):
        line = raw.decode(errors="replace").rstrip("\r\n")
        if line.startswith(_MARK):
            step = line[1:]
            continue
        prefix = f"[{step}] " if step else "[reproduce] "
        if step and line.startswith(f"[{step}]"):  # already says which step it is
            prefix = ""
        with lock:
            print(prefix + line, file=dest, flush=True)


def _worker_env() -> dict[str, str]:
    from ..design.executors import WORKER_THREADS_ENV

    env = dict(os.environ)
    for k, v in WORKER_THREADS_ENV.items():
        env.setdefault(k, v)  # one BLAS/OpenMP thread per worker unless the user set them
    env["PYTHONUNBUFFERED"] = "1"  # lines as they are written (the prefixes follow them)
    root = str(Path(__file__).resolve().parents[2])  # this tawex_pin, whatever the cwd
    env["PYTHONPATH"] = os.pathsep.join([root] + ([env["PYTHONPATH"]]
                                                  if env.get("PYTHONPATH") else []))
    return env


def run_pool(steps: list[Any], params: Any, out: Path, quick: bool, jobs: int,
             stream: Any) -> dict[str, dict[str, Any]]:
    """Run ``steps`` (in this order, as workers become free) on ``jobs`` workers.

    Returns:
        Each step's ``summary.json`` entry, by name.

    Raises:
        KeyboardInterrupt: after interrupting and reaping every worker.
    """
    lock = threading.Lock()
    env = _worker_env()
    inner = inner_workers(jobs)
    pending = list(steps)
    done: dict[str, dict[str, Any]] = {}
    started: dict[str, float] = {}
    workers: list[_Worker] = []

    def say(msg: str) -> None:
        with lock:
            print(msg, file=stream, flush=True)

    say(f"[reproduce] {len(steps)} steps on {jobs} worker processes ({inner} process"
        f"{'es' if inner != 1 else ''} for a step's own pool; --jobs 1: one after the other)")
    try:
        idle: list[_Worker] = []
        for _ in range(min(jobs, len(pending))):  # each listed at once: an interrupt reaps it
            workers.append(_Worker(env, stream, lock))
            idle.append(workers[-1])
        busy: dict[int, _Worker] = {}
        while pending or busy:
            while pending and idle:
                w, step = idle.pop(0), pending.pop(0)
                w.step = step
                started[step.name] = time.perf_counter()
                say(f"[reproduce] {step.name} ...")
                w.send((step, params, out, quick, inner))
                busy[w.result_fd] = w
            ready, _, _ = select.select(list(busy), [], [])
            for fd in ready:
                w = busy.pop(fd)
                rec = _read_msg_fd(fd)
                step, w.step = w.step, None
                name = step.name
                if rec is None:  # the worker died during the step
                    code = w.proc.wait()
                    how = f"signal {-code}" if code < 0 else f"exit {code}"
                    rec = {"status": "failed", "seconds": time.perf_counter() - started[name],
                           "cpu_seconds": None,
                           "preset": params.name if step.uses_params else "own",
                           "result": {"error": f"the worker process died ({how})"}}
                    w.close(GRACE_S)
                    workers.remove(w)
                    if pending:  # a fresh one for the steps still to run
                        workers.append(_Worker(env, stream, lock))
                        idle.append(workers[-1])
                else:
                    idle.append(w)
                if rec.get("preset") is None:  # the worker could not load the step
                    rec["preset"] = params.name if step.uses_params else "own"
                done[name] = rec
                say(f"[reproduce] {name}: {rec['status']} in {rec['seconds']:.1f} s")
    except BaseException:
        for w in workers:
            w.interrupt()
        for w in workers:
            try:
                w.proc.wait(timeout=GRACE_S)
            except subprocess.TimeoutExpired:
                pass
            w.kill()
            w._finish()
        raise
    for w in workers:
        w.close(GRACE_S)
    return done


# --------------------------------------------------------------------------------------------
# the worker's side
# --------------------------------------------------------------------------------------------


def _mark(step: str) -> None:
    for f in (sys.stdout, sys.stderr):
        f.flush()
        f.write(f"{_MARK}{step}\n")
        f.flush()


def worker_main(result_fd: int) -> int:
    """Run the tasks read from stdin until its end; each entry goes to ``result_fd``."""
    global step_pool_workers

    # started from a background job, the worker inherits SIGINT ignored: run_pool's SIGINT
    # must raise KeyboardInterrupt here so that the step cleans up (temporary directories)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    res = os.fdopen(result_fd, "wb")
    fd = sys.stdin.fileno()
    path = _read_msg_fd(fd)  # the parent's sys.path first (as multiprocessing's spawn does)
    if path is None:
        return 0
    sys.path[:] = list(path)
    while True:
        head = _read_exact(fd, _HEADER.size)
        body = None if head is None else _read_exact(fd, _HEADER.unpack(head)[0])
        if body is None:
            return 0
        try:
            step, params, out, quick, inner = pickle.loads(body)
        except Exception as exc:  # e.g. a step function this process cannot import
            _write_msg(res, {"status": "failed", "seconds": 0.0, "cpu_seconds": 0.0,
                             "preset": None, "result": {
                                 "error": f"the worker cannot load the step: "
                                          f"{type(exc).__name__}: {exc}"}})
            continue
        step_pool_workers = inner
        _mark(step.name)
        try:
            rec = run_step(step, params, Path(out), quick)
        finally:
            _mark("")
        try:
            _write_msg(res, rec)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:  # a bug of the step
            _write_msg(res, {**rec, "status": "failed",
                             "result": {"error": f"result not picklable: {exc}"}})


if __name__ == "__main__":  # pragma: no cover - run by run_pool
    # the package's module, not this ``__main__`` copy: the steps read its step_pool_workers
    from tawex_pin.scenarios import reproduce_worker as _module

    try:
        sys.exit(_module.worker_main(int(sys.argv[1])))
    except KeyboardInterrupt:
        sys.exit(130)
