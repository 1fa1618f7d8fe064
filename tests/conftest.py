"""The whole suite: leave pytest without the interpreter's finalisation.

On 2026-12-23 a clean-clone `make test` printed "821 passed" and then spun for over ten minutes in
numba's `unload_tbb` (tbb::finalize waiting on a TBB worker, both yielding; libtbb 2021.8, the
machine loaded by two dlm runs); numba issue 10556 reports the same deadlock in another setting. The
tests are done by then, so once pytest has written its summary the process ends with its exit status
at once (os._exit), as the last unconfigure hook.
"""
import os
import sys

import pytest

EXIT_STATUS = pytest.StashKey[int]()


def pytest_sessionfinish(session, exitstatus):
    session.config.stash[EXIT_STATUS] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    status = config.stash.get(EXIT_STATUS, None)
    if status is None:
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
