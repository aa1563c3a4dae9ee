"""pytest set-up shared by every test folder.

Each pytest process gets its own base temporary folder (a fresh ``pytest-*`` under ``$TMPDIR``), removed when
the process ends. pytest's default base, ``$TMPDIR/pytest-of-$USER``, is shared by every pytest process of the
user; with ``tmp_path_retention_policy = none`` two concurrent processes (ctest -j2 runs several pytest-based
tests at once) delete each other's folders.
"""
import shutil
import tempfile

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    if config.option.basetemp is None:
        config._seat_own_basetemp = tempfile.mkdtemp(prefix="pytest-")
        config.option.basetemp = config._seat_own_basetemp


def pytest_unconfigure(config):
    own = getattr(config, "_seat_own_basetemp", None)
    if own is not None:
        shutil.rmtree(own, ignore_errors=True)
