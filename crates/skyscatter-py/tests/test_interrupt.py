"""Ctrl-C: a long call raises KeyboardInterrupt soon after the signal, and stops its work.

The signal comes from a timer thread, as a terminal's Ctrl-C would: a real SIGINT sent to the
process (`os.kill`), or `_thread.interrupt_main()`, which sets the same pending-signal flag.
Either reaches the calling thread while it waits on the worker, which then stops between rows
(or rays) through the core's cancel flag.
"""

import _thread
import os
import signal
import threading
import time

import numpy as np
import pytest

import skyscatter
from skyscatter import Scene

# From the signal to the exception: the poll interval (50 ms), the row or ray in flight on each
# core, and a table build that cannot stop midway (about a second at worst on this project's
# 2-core machine); 5 s leaves room for a loaded machine. The work itself takes minutes.
BOUND_S = 5.0
DELAY_S = 1.5


@pytest.fixture(autouse=True)
def terminal_sigint():
    """SIGINT as a terminal's Python has it. A background job of a non-interactive shell starts
    with SIGINT ignored, and Python then installs no KeyboardInterrupt handler (and
    `interrupt_main` does nothing): these tests set the handler a terminal gives, and restore
    what they found."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def interrupt_after(delay, send):
    sent = {}

    def fire():
        sent["at"] = time.perf_counter()
        send()

    timer = threading.Timer(delay, fire)
    timer.start()
    return timer, sent


def long_reference_scene():
    scene = Scene.preset("earth-reference")
    scene.set("render.path", "march")
    return scene


def test_sigint_interrupts_a_render():
    scene = long_reference_scene()
    timer, sent = interrupt_after(DELAY_S, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        # Narrow rows: the worker notices the cancel flag between rows.
        skyscatter.render(scene, width=8, height=4096, multiple_scattering="reference")
    end = time.perf_counter()
    timer.join()
    assert end - sent["at"] < BOUND_S, end - sent["at"]
    assert sent["at"] - start >= DELAY_S * 0.9
    # The worker is gone: the next call starts at once and finishes.
    sky = skyscatter.render(scene, width=4, height=2, multiple_scattering="none")
    assert sky.radiance.shape == (2, 4, 3)


def test_interrupt_main_interrupts_radiance():
    scene = Scene.preset("earth-reference")
    n = 200_000
    origins = np.tile([0.0, 0.0, 6360000.0], (n, 1))
    directions = np.tile([0.3, 0.1, 1.0], (n, 1))
    timer, sent = interrupt_after(DELAY_S, _thread.interrupt_main)
    with pytest.raises(KeyboardInterrupt):
        skyscatter.radiance(scene, origins, directions, sun_zenith=30.0, multiple_scattering="reference")
    end = time.perf_counter()
    timer.join()
    assert end - sent["at"] < BOUND_S, end - sent["at"]
