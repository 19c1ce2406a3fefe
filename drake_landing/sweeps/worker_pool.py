"""A local process pool that replaces its workers: after a number of tasks (pydrake never
frees a diagram of Python systems, about 1.4 MB a landing, so a long-lived worker grows), and
when one dies (killed, out of memory, a crash in native code), reporting the task it held.

``concurrent.futures.ProcessPoolExecutor`` does neither well here: one dead worker breaks the
whole pool (every pending future fails), and its ``max_tasks_per_child`` hung a 200-run sweep
on Python 3.11 when the first workers were replaced. This pool gives each worker one task at
a time over its own pipe, so it always knows which task a dead worker held.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass


class WorkerDied(RuntimeError):
    """The worker running a task exited before returning its result."""

    def __init__(self, exitcode):
        super().__init__(f"worker process died (exit code {exitcode})")
        self.exitcode = exitcode


def _worker_main(conn, fn) -> None:
    while True:
        try:
            message = conn.recv()
        except EOFError:  # The parent went away.
            return
        if message is None:
            return
        key, args = message
        try:
            conn.send((key, True, fn(*args)))
        except Exception as e:  # Returned to the parent, which re-raises it there.
            conn.send((key, False, e))


@dataclass
class _Worker:
    process: multiprocessing.process.BaseProcess
    conn: multiprocessing.connection.Connection
    task: tuple | None = None  # (key, args) it is running
    done: int = 0


class RecyclingPool:
    """Runs ``fn(*args)`` for each ``(key, args)`` in up to ``workers`` processes, forked
    where the platform can (like ``ProcessPoolExecutor``'s default on Linux; a spawned
    worker re-imports the caller's ``__main__``, which breaks scripts without a main guard).
    A worker exits after ``tasks_per_worker`` tasks (None: never) and a fresh one takes its
    place.

    :meth:`imap_unordered` yields ``(key, result, error, attempts)`` as tasks finish: error
    is None, the exception ``fn`` raised, or :class:`WorkerDied` when the worker's process
    ended mid-task on each of its ``1 + retries`` attempts (a dead worker is replaced and its
    task queued again until then)."""

    def __init__(self, workers: int, tasks_per_worker: int | None = None, retries: int = 1,
                 start_method: str | None = None):
        if workers < 1:
            raise ValueError(f"workers must be >= 1 (got {workers})")
        if tasks_per_worker is not None and tasks_per_worker < 1:
            raise ValueError(f"tasks_per_worker must be >= 1 or None (got {tasks_per_worker})")
        if retries < 0:
            raise ValueError(f"retries must be >= 0 (got {retries})")
        self.workers = workers
        self.tasks_per_worker = tasks_per_worker
        self.retries = retries
        self.deaths: list[tuple] = []  # (key, exit code) of every worker lost mid-task
        if start_method is None:
            methods = multiprocessing.get_all_start_methods()
            start_method = "fork" if "fork" in methods else "spawn"
        self._ctx = multiprocessing.get_context(start_method)
        self.started = 0  # worker processes started (for tests and reports)

    def _start(self, fn) -> _Worker:
        parent, child = self._ctx.Pipe()
        process = self._ctx.Process(target=_worker_main, args=(child, fn), daemon=True)
        process.start()
        child.close()
        self.started += 1
        return _Worker(process, parent)

    @staticmethod
    def _stop(worker: _Worker) -> None:
        try:
            worker.conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        worker.process.join(timeout=30)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join()
        worker.conn.close()

    def imap_unordered(self, fn: Callable, tasks: Iterable[tuple]) -> Iterator[tuple]:
        """Runs fn(*args) for each (key, args); yields (key, result, error, attempts)."""
        pending = deque(tasks)
        attempts: dict = {}
        pool: list[_Worker] = []
        try:
            while pending or any(w.task is not None for w in pool):
                for worker in [w for w in pool if w.task is None and not w.process.is_alive()]:
                    worker.conn.close()
                    pool.remove(worker)
                # Keep every slot busy while there is work.
                while pending and len(pool) < self.workers:
                    pool.append(self._start(fn))
                for worker in pool:
                    if worker.task is None and pending:
                        worker.task = pending.popleft()
                        attempts[worker.task[0]] = attempts.get(worker.task[0], 0) + 1
                        try:
                            worker.conn.send(worker.task)
                        except (BrokenPipeError, OSError):
                            pass  # Its sentinel reports the death below.
                busy = [w for w in pool if w.task is not None]
                ready = set(multiprocessing.connection.wait(
                    [w.conn for w in busy] + [w.process.sentinel for w in busy]))
                for worker in busy:
                    if worker.conn in ready:
                        try:
                            key, ok, value = worker.conn.recv()
                        except (EOFError, OSError):  # Died while sending.
                            ready.add(worker.process.sentinel)
                        else:
                            worker.task, worker.done = None, worker.done + 1
                            n = attempts[key]
                            yield (key, value, None, n) if ok else (key, None, value, n)
                            if self.tasks_per_worker and worker.done >= self.tasks_per_worker:
                                self._stop(worker)
                                pool.remove(worker)
                            continue
                    if worker.process.sentinel in ready and worker.task is not None:
                        worker.process.join()
                        task, worker.task = worker.task, None
                        worker.conn.close()
                        pool.remove(worker)
                        self.deaths.append((task[0], worker.process.exitcode))
                        if attempts[task[0]] <= self.retries:
                            pending.appendleft(task)
                        else:
                            yield (task[0], None, WorkerDied(worker.process.exitcode),
                                   attempts[task[0]])
        finally:
            for worker in pool:
                self._stop(worker)
