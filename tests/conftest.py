import os
import signal

import matplotlib
import pytest

matplotlib.use("Agg")

from hypothesis import HealthCheck, settings  # noqa: E402

# The machine is shared and noisy: no deadlines; CI runs derandomized.
settings.register_profile("default", deadline=None, max_examples=40)
settings.register_profile(
    "ci",
    deadline=None,
    max_examples=40,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def python_sigint():
    """Python's own SIGINT handler for the test. A process started as a shell's
    background job inherits SIGINT ignored; Python then installs no handler, and
    _thread.interrupt_main (the tests' Ctrl-C) does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
