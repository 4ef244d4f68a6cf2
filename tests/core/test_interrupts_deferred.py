"""Ctrl-C while numba loads is held back until the load ends (stop 34).

A SIGINT inside ``import numba`` or a cache load left a half-imported module, which failed
later as an internal error (exit 3) where the user asked to stop (exit 130 with the partial
report): the certifier's Ctrl-C test failed so, now and then, in parallel runs.
"""

from __future__ import annotations

import os
import signal
import threading

import pytest

from preloadcli.core import box_quantities, compiled, intervals


def test_an_interrupt_inside_the_block_is_raised_after_it() -> None:
    finished = []
    with pytest.raises(KeyboardInterrupt):
        with compiled.interrupts_deferred():
            os.kill(os.getpid(), signal.SIGINT)  # delivered at once, to this (main) thread
            finished.append(True)  # the block runs on
    assert finished == [True]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_without_an_interrupt_nothing_is_raised() -> None:
    with compiled.interrupts_deferred():
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_another_handler_or_thread_is_left_alone() -> None:
    seen: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda number, _frame: seen.append(number))
    try:
        with compiled.interrupts_deferred():
            os.kill(os.getpid(), signal.SIGINT)
        assert seen == [signal.SIGINT]  # the program's own handler ran, in the block
    finally:
        signal.signal(signal.SIGINT, previous)
    errors: list[BaseException] = []

    def elsewhere() -> None:
        try:
            with compiled.interrupts_deferred():  # signal.signal would raise here
                pass
        except BaseException as error:  # noqa: BLE001 - the test reports any
            errors.append(error)

    thread = threading.Thread(target=elsewhere)
    thread.start()
    thread.join()
    assert errors == []


def test_the_compiled_layer_is_engaged_whole_through_an_interrupt(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A SIGINT while the compiled layer loads: the load finishes, then the interrupt."""
    loaded = []

    def accelerate() -> bool:
        os.kill(os.getpid(), signal.SIGINT)
        loaded.append(True)
        return False  # nothing more to load

    monkeypatch.setattr(intervals, "implementation_setting", lambda: "compiled")
    monkeypatch.setattr(intervals, "accelerate", accelerate)
    with pytest.raises(KeyboardInterrupt):
        box_quantities._engage_compiled()
    assert loaded == [True]
