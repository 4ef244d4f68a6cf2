"""Where many independent tasks run: this process, local worker processes, or a Dask cluster.

Sweeps, the population of a synthesis and batches all run through :func:`run_tasks`: a
function of ``(shared, item)`` applied to every item, the results returned in the order of the
items whatever ran them, so that a run's results do not depend on the executor or the number
of workers (nothing here times anything into a result).

- **This process** (``jobs=1``, or a single item): one task after the other. The timeout is
  an interval timer (``SIGALRM``, main thread only) that stops a task at its next Python
  instruction; a task stuck inside one long C call stops when that call returns.
- **Local worker processes** (``jobs >= 2``, default the core count): started by the
  ``forkserver`` method (``spawn`` where there is none), never by ``fork`` of this process:
  the fork server imports the analysis once and forks each worker from itself. This module
  runs the workers itself, one task at a time each, instead of through
  :class:`concurrent.futures.ProcessPoolExecutor`, because that pool can neither stop one
  task (a timed-out worker is killed here and replaced, the others keep running) nor tell a
  lost worker's task from the others, and it prints tracebacks from every worker on Ctrl-C
  (here the workers ignore SIGINT and this process stops them).
- **A Dask cluster** (``scheduler="tcp://host:8786"``, the optional ``dask`` extra): a
  :class:`dask.distributed.Client` submits every task (the shared part scattered once),
  results stream back as they finish; Dask retries a task whose worker was lost (up to its
  ``allowed-failures``) and ``retries`` times one that raised. A timed-out task is recorded
  and its result dropped, but Dask cannot stop a task that is running: its worker thread is
  busy until the task returns.

An :class:`Executor` keeps its workers (or its Dask client) from one batch of tasks to the
next, as the generations of a synthesis need; :func:`run_tasks` is one batch on an executor of
its own.

A task that raises is retried (``retries`` times), then recorded as a :class:`TaskFailure`
(``error``), and so is one whose worker died (``lost``); one that runs past ``timeout`` is
recorded at once (``timeout``, not retried: it would most likely time out again). Ctrl-C
stops the workers and raises :class:`Interrupted` with the results that had finished.
"""

from __future__ import annotations

import os
import signal
import threading
import time
import uuid
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import FrameType
from typing import Any, Literal, TypeVar

from preloadcli.errors import OptionError
from preloadcli.runs import DEFAULT_RETRIES, DEFAULT_TIMEOUT

__all__ = [
    "DEFAULT_RETRIES",
    "DEFAULT_TIMEOUT",
    "DASK_INSTALL_HINT",
    "Execution",
    "Executor",
    "Interrupted",
    "TaskFailure",
    "run_tasks",
]

#: How to install the optional Dask executor; said by every error about it.
DASK_INSTALL_HINT = "pip install 'preloadcli[dask]'"
#: Seconds to wait for a worker to stop before it is killed.
_STOP_GRACE = 2.0

Shared = TypeVar("Shared")
Item = TypeVar("Item")
Result = TypeVar("Result")


@dataclass(frozen=True)
class Execution:
    """Where and how tasks run.

    Attributes
    ----------
    jobs : int or None
        Local worker processes; default the core count (at most one per task); 1 runs every
        task in this process.
    scheduler : str or None
        The address of a Dask scheduler (``tcp://127.0.0.1:8786``): run the tasks there
        instead of locally (``jobs`` is then not used).
    timeout : float
        Most seconds one task may run [s].
    retries : int
        How many times a task that raised or whose worker died is run again.
    """

    jobs: int | None = None
    scheduler: str | None = None
    timeout: float = DEFAULT_TIMEOUT
    retries: int = DEFAULT_RETRIES

    def __post_init__(self) -> None:
        if self.jobs is not None and (isinstance(self.jobs, bool) or self.jobs < 1):
            raise OptionError("jobs", self.jobs, "must be >= 1")
        if not (isinstance(self.timeout, int | float) and self.timeout > 0):
            raise OptionError("timeout", self.timeout, "must be a number of seconds > 0")
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) or self.retries < 0:
            raise OptionError("retries", self.retries, "must be an integer >= 0")
        if self.scheduler is not None:
            if not self.scheduler.strip():
                raise OptionError("scheduler", self.scheduler, "must be a scheduler address")
            try:
                import dask.distributed  # noqa: F401
            except ImportError:
                raise OptionError(
                    "scheduler",
                    self.scheduler,
                    "needs dask.distributed, which is not installed; install it with "
                    f"{DASK_INSTALL_HINT}",
                ) from None

    def workers(self, tasks: int) -> int:
        """Local worker processes for this many tasks (1: this process)."""
        return max(1, min(self.jobs or os.cpu_count() or 1, tasks))

    @property
    def description(self) -> str:
        """Where the tasks run, in words (for messages)."""
        if self.scheduler is not None:
            return f"the Dask cluster at {self.scheduler}"
        if self.jobs == 1:
            return "this process"
        return f"{self.jobs or os.cpu_count() or 1} local worker processes"


@dataclass(frozen=True)
class TaskFailure:
    """A task that gave no result.

    Attributes
    ----------
    kind : {"timeout", "lost", "error"}
        It ran past the timeout, its worker died (every attempt), or it raised (every
        attempt).
    message : str
        What happened, one line.
    attempts : int
        How many times it was run.
    seconds : float
        Wall time from its first start to its failure [s] (a timeout: at least the timeout).
    """

    kind: Literal["timeout", "lost", "error"]
    message: str
    attempts: int
    seconds: float = 0.0


class Interrupted(Exception):
    """Ctrl-C stopped the run; ``results`` holds what had finished (None for the rest)."""

    def __init__(self, results: list[Any]) -> None:
        super().__init__("interrupted")
        self.results = results


Progress = Callable[[int, Any], None]
"""Called as ``progress(index, result)`` as each task finishes (a result or a TaskFailure)."""


def run_tasks(
    function: Callable[[Shared, Item], Result],
    shared: Shared,
    items: Sequence[Item],
    execution: Execution | None = None,
    *,
    progress: Progress | None = None,
) -> list[Result | TaskFailure]:
    """``function(shared, item)`` for every item, where ``execution`` says (one
    :class:`Executor`, closed afterwards).

    Parameters
    ----------
    function : callable
        A module-level function (workers import it by name).
    shared : object
        What every task needs (pickled once per worker, scattered once on Dask).
    items : sequence
        One per task.
    execution : Execution, optional
        Where and how; default local worker processes, one per core.
    progress : callable, optional
        ``progress(index, result)`` as each task finishes, in the order they finish.

    Returns
    -------
    list
        The results (or :class:`TaskFailure`) in the order of ``items``.

    Raises
    ------
    Interrupted
        On Ctrl-C, after stopping the workers; it holds the finished results.
    OptionError
        The scheduler cannot be used (Dask not installed, no scheduler at the address).
    """
    with Executor(execution) as executor:
        return executor.map(function, shared, items, progress=progress)


class Executor:
    """Runs batches of tasks where an :class:`Execution` says, keeping its workers (or its
    Dask client) from one batch to the next; use as a context manager.

    Parameters
    ----------
    execution : Execution, optional
        Where and how; default local worker processes, one per core.
    """

    def __init__(self, execution: Execution | None = None) -> None:
        self.execution = execution or Execution()
        self._pool: _WorkerPool | None = None
        self._client: Any = None

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exception: object) -> None:
        self.close()

    def map(
        self,
        function: Callable[[Shared, Item], Result],
        shared: Shared,
        items: Sequence[Item],
        *,
        progress: Progress | None = None,
    ) -> list[Result | TaskFailure]:
        """``function(shared, item)`` for every item; see :func:`run_tasks`."""
        if not items:
            return []
        execution = self.execution
        if execution.scheduler is not None:
            if self._client is None:
                self._client = _client(execution.scheduler)
            return _run_dask(self._client, function, shared, items, execution, progress)
        if execution.workers(len(items)) == 1:
            return _run_here(function, shared, items, execution, progress)
        if self._pool is None:
            self._pool = _WorkerPool(execution)
        return self._pool.map(function, shared, items, progress)

    def close(self) -> None:
        """Stop the workers (or close the client)."""
        if self._pool is not None:
            self._pool.stop(kill=False)
            self._pool = None
        if self._client is not None:
            self._client.close()
            self._client = None


# --- this process ------------------------------------------------------------------------------


class _TimedOut(BaseException):
    """Raised inside a task by the interval timer (a BaseException: no task catches it)."""


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise _TimedOut


def _run_here(
    function: Callable[[Shared, Item], Result],
    shared: Shared,
    items: Sequence[Item],
    execution: Execution,
    progress: Progress | None,
) -> list[Result | TaskFailure]:
    timer = hasattr(signal, "SIGALRM") and threading.current_thread() is threading.main_thread()
    results: list[Any] = [None] * len(items)
    previous = signal.signal(signal.SIGALRM, _alarm) if timer else None
    try:
        for index, item in enumerate(items):
            outcome: Any = None
            start = time.perf_counter()
            for attempt in range(1, execution.retries + 2):
                try:
                    if timer:
                        signal.setitimer(signal.ITIMER_REAL, execution.timeout)
                    try:
                        outcome = function(shared, item)
                    finally:
                        if timer:
                            signal.setitimer(signal.ITIMER_REAL, 0.0)
                    break
                except _TimedOut:
                    outcome = _timeout(execution, attempt, time.perf_counter() - start)
                    break
                except Exception as error:
                    elapsed = time.perf_counter() - start
                    outcome = TaskFailure("error", _error_text(error), attempt, elapsed)
            results[index] = outcome
            if progress is not None:
                progress(index, outcome)
    except KeyboardInterrupt:
        raise Interrupted(results) from None
    finally:
        if timer:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, previous)
    return results


def _timeout(execution: Execution, attempts: int, seconds: float) -> TaskFailure:
    message = f"timed out after {execution.timeout:g} s"
    return TaskFailure("timeout", message, attempts, max(seconds, execution.timeout))


def _error_text(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


# --- local worker processes -------------------------------------------------------------------


def _worker_main(connection: Any) -> None:
    """A worker process: run the tasks it is sent, one at a time, until it is sent None.

    Messages: ``("setup", function, shared)`` (what the following tasks run), then
    ``("task", index, item)``; each task is answered ``(index, ok, result or error text)``.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    function: Callable[[Any, Any], Any] | None = None
    shared: Any = None
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        if message[0] == "setup":
            _, function, shared = message
            continue
        _, index, item = message
        try:
            assert function is not None, "a task before its setup"
            reply: tuple[int, bool, Any] = (index, True, function(shared, item))
        except Exception as error:
            reply = (index, False, _error_text(error))
        try:
            connection.send(reply)
        except Exception as error:  # a result that does not pickle
            connection.send((index, False, f"the result cannot be sent: {_error_text(error)}"))


#: Modules the fork server imports once, so that its workers start with them imported (the
#: optimisers are imported on first use, about 2 s).
_PRELOAD = [
    "preloadcli.analysis",
    "preloadcli.analysis.designs",
    "preloadcli.analysis.studies",
    "preloadcli.runs.executors",
    "scipy.optimize",
    "osqp",
]


def _context() -> Any:
    """The multiprocessing context of the workers: forkserver where there is one, else spawn."""
    import multiprocessing

    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(_PRELOAD)
        return context
    return multiprocessing.get_context("spawn")


@dataclass
class _Worker:
    process: Any
    connection: Any
    setup: int = -1
    task: int | None = None
    deadline: float = 0.0


class _WorkerPool:
    """Worker processes that each run one task at a time; see the module's docstring."""

    def __init__(self, execution: Execution) -> None:
        self.execution = execution
        self.context = _context()
        self.workers: list[_Worker] = []
        self.setups = 0

    def map(
        self,
        function: Callable[[Any, Any], Any],
        shared: Any,
        items: Sequence[Any],
        progress: Progress | None,
    ) -> list[Any]:
        self.setups += 1
        self.setup = ("setup", function, shared)
        self.items = items
        self.progress = progress
        self.results: list[Any] = [None] * len(items)
        self.finished = [False] * len(items)
        self.attempts = [0] * len(items)
        self.started = [0.0] * len(items)  # time.monotonic() of each task's first start
        self.pending: deque[int] = deque(range(len(items)))
        try:
            while len(self.workers) < self.execution.workers(len(items)):
                self.workers.append(self._start())
            while not all(self.finished):
                self._assign()
                self._wait()
        except KeyboardInterrupt:
            self.stop(kill=True)
            raise Interrupted(self.results) from None
        except BaseException:
            self.stop(kill=True)
            raise
        return self.results

    def _start(self) -> _Worker:
        parent, child = self.context.Pipe()
        process = self.context.Process(
            target=_worker_main, args=(child,), name="preload-worker", daemon=True
        )
        process.start()
        child.close()
        return _Worker(process, parent)

    def _assign(self) -> None:
        for position, worker in enumerate(self.workers):
            if worker.task is not None or not self.pending:
                continue
            index = self.pending.popleft()
            try:
                if worker.setup != self.setups:
                    worker.connection.send(self.setup)
                    worker.setup = self.setups
                worker.connection.send(("task", index, self.items[index]))
            except (OSError, ValueError):  # the worker died while idle
                self.pending.appendleft(index)
                self._replace(position)
                continue
            self.attempts[index] += 1
            if self.attempts[index] == 1:
                self.started[index] = time.monotonic()
            worker.task = index
            worker.deadline = time.monotonic() + self.execution.timeout

    def _wait(self) -> None:
        from multiprocessing.connection import wait

        busy = [worker for worker in self.workers if worker.task is not None]
        if not busy:
            return
        remaining = min(worker.deadline for worker in busy) - time.monotonic()
        ready = wait(
            [w.connection for w in busy] + [w.process.sentinel for w in busy],
            timeout=max(0.0, remaining),
        )
        now = time.monotonic()
        for position, worker in enumerate(self.workers):
            if worker.task is None:
                continue
            if worker.connection in ready:
                try:
                    index, ok, payload = worker.connection.recv()
                except (EOFError, OSError):
                    self._lost(position)
                    continue
                worker.task = None
                if ok:
                    self._finish(index, payload)
                else:
                    self._failed(index, self._failure("error", payload, index))
            elif worker.process.sentinel in ready:
                self._lost(position)
            elif now >= worker.deadline:
                index = worker.task
                worker.task = None
                self._replace(position)
                elapsed = now - self.started[index]
                self._finish(index, _timeout(self.execution, self.attempts[index], elapsed))

    def _finish(self, index: int, result: Any) -> None:
        self.results[index] = result
        self.finished[index] = True
        if self.progress is not None:
            self.progress(index, result)

    def _failure(self, kind: Literal["lost", "error"], message: str, index: int) -> TaskFailure:
        elapsed = time.monotonic() - self.started[index]
        return TaskFailure(kind, message, self.attempts[index], elapsed)

    def _failed(self, index: int, failure: TaskFailure) -> None:
        """A task that raised or was lost: run it again, or record it."""
        if self.attempts[index] <= self.execution.retries:
            self.pending.append(index)
        else:
            self._finish(index, failure)

    def _lost(self, position: int) -> None:
        worker = self.workers[position]
        index = worker.task
        worker.task = None
        worker.process.join(_STOP_GRACE)
        code = worker.process.exitcode
        self._replace(position)
        if index is not None:
            how = f"signal {-code}" if isinstance(code, int) and code < 0 else f"exit code {code}"
            message = f"the worker process died ({how})"
            self._failed(index, self._failure("lost", message, index))

    def _replace(self, position: int) -> None:
        old = self.workers[position]
        if old.process.is_alive():
            old.process.kill()
        old.process.join(_STOP_GRACE)
        old.connection.close()
        self.workers[position] = self._start()

    def stop(self, *, kill: bool) -> None:
        """Stop every worker: ask them to (or kill them), then kill what is still running."""
        for worker in self.workers:
            if kill:
                worker.process.kill()
                continue
            try:
                worker.connection.send(None)
            except (OSError, ValueError):
                pass
        deadline = time.monotonic() + _STOP_GRACE
        for worker in self.workers:
            worker.process.join(max(0.0, deadline - time.monotonic()))
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(_STOP_GRACE)
            worker.connection.close()
        self.workers = []


# --- a Dask cluster ----------------------------------------------------------------------------


def _dask_task(function: Callable[[Any, Any], Any], shared: Any, item: Any, timeout: float) -> Any:
    """One task on a Dask worker: the function in a thread of its own, given up on after
    ``timeout`` (the thread cannot be stopped; its result is dropped)."""
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["result"] = function(shared, item)
        except BaseException as error:  # re-raised below, for Dask to retry
            box["error"] = error

    thread = threading.Thread(target=target, name="preload-task", daemon=True)
    start = time.perf_counter()
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        elapsed = max(timeout, time.perf_counter() - start)
        return TaskFailure("timeout", f"timed out after {timeout:g} s", 1, elapsed)
    if "error" in box:
        raise box["error"]
    return box["result"]


def _client(address: str) -> Any:
    """A Dask client connected to the scheduler at ``address``; OptionError if it cannot be."""
    from dask.distributed import Client

    try:
        return Client(address, timeout=30, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as error:
        raise OptionError(
            "scheduler", address, f"cannot connect to a Dask scheduler there ({error})"
        ) from None


def _run_dask(
    client: Any,
    function: Callable[[Shared, Item], Result],
    shared: Shared,
    items: Sequence[Item],
    execution: Execution,
    progress: Progress | None,
) -> list[Result | TaskFailure]:
    results: list[Any] = [None] * len(items)
    futures: list[Any] = []
    try:
        from dask.distributed import as_completed

        scattered = client.scatter(shared, broadcast=True, hash=False)
        run = uuid.uuid4().hex
        futures = [
            client.submit(
                _dask_task,
                function,
                scattered,
                item,
                execution.timeout,
                key=f"preload-{run}-{index}",
                pure=False,
                retries=execution.retries,
            )
            for index, item in enumerate(items)
        ]
        position = {future.key: index for index, future in enumerate(futures)}
        for future in as_completed(futures, loop=client.loop):
            index = position[future.key]
            if future.status == "finished":
                result = future.result()
            else:
                error = future.exception()
                lost = type(error).__name__ == "KilledWorker"
                kind: Literal["lost", "error"] = "lost" if lost else "error"
                text = "its Dask workers died" if lost else _error_text(error)
                result = TaskFailure(kind, text, execution.retries + 1)
            results[index] = result
            if progress is not None:
                progress(index, result)
    except KeyboardInterrupt:
        client.cancel(futures)
        raise Interrupted(results) from None
    return results
