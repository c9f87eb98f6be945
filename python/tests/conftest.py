"""Fixtures of the dexhand Python test suite: the built-in hand, the CLI binary (the
reference the bindings are compared with), and the official models in ``../shared``."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, List, Optional

import pytest

import dexhand

#: The repository root (python/tests/ -> ../..).
REPO = Path(__file__).resolve().parents[2]


def find_cli() -> Optional[Path]:
    """The ``dexhand`` binary: ``$DEXHAND_BIN`` if set (then it must exist), else the
    release build under ``$CARGO_TARGET_DIR`` or the repository's ``target/``, else
    ``dexhand`` on the PATH."""
    explicit = os.environ.get("DEXHAND_BIN")
    if explicit:
        path = Path(explicit)
        if not path.is_absolute():
            path = REPO / path
        if not path.is_file():
            raise FileNotFoundError(f"DEXHAND_BIN={explicit} does not exist")
        return path
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if not target.is_absolute():
        target = REPO / target
    for candidate in (target / "release" / "dexhand", target / "release" / "dexhand.exe"):
        if candidate.is_file():
            return candidate
    on_path = shutil.which("dexhand")
    return Path(on_path) if on_path else None


class Cli:
    """Runs the ``dexhand`` binary."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def run(self, *args: str, env: Optional[dict] = None) -> subprocess.CompletedProcess:
        """Runs ``dexhand ARGS``; fails the test with stderr if it exits non-zero."""
        full_env = dict(os.environ)
        if env:
            full_env.update(env)
        done = subprocess.run(
            [str(self.path), *args], capture_output=True, text=True, env=full_env, timeout=600
        )
        if done.returncode != 0:
            pytest.fail(f"dexhand {' '.join(args)} failed:\n{done.stderr}")
        return done

    def json(self, *args: str) -> Any:
        """Runs ``dexhand ARGS --json`` and parses stdout."""
        return json.loads(self.run(*args, "--json").stdout)

    def jsonl(self, *args: str, env: Optional[dict] = None) -> List[Any]:
        """Runs ``dexhand ARGS`` and parses every stdout line as JSON."""
        out = self.run(*args, env=env).stdout
        return [json.loads(line) for line in out.splitlines() if line.strip()]


@pytest.fixture(scope="session")
def cli() -> Cli:
    """The CLI, or a skip when it is not built (``cargo build --release`` builds it; CI sets
    ``DEXHAND_BIN``, so there it must be present)."""
    path = find_cli()
    if path is None:
        pytest.skip(
            "SKIP: the dexhand binary is not built (run `cargo build --release` or set "
            "DEXHAND_BIN); the comparison with the CLI needs it"
        )
    return Cli(path)


@pytest.fixture(scope="session")
def hand() -> dexhand.Hand:
    """The built-in Shadow Hand."""
    return dexhand.Hand.shadow()


@pytest.fixture(scope="session")
def shared_models() -> Path:
    """``../shared/models`` (or ``$DEXHAND_SHARED/models``), or a skip with a message when it
    is absent (a user's clone has no ``../shared``); a failure instead of the skip under
    ``DEXHAND_REQUIRE_SHARED=1`` (set by CI, which has it)."""
    root = Path(os.environ.get("DEXHAND_SHARED", REPO.parent / "shared"))
    models = root / "models"
    if not models.is_dir():
        message = f"{models} not found (set DEXHAND_SHARED); needs the official models"
        if os.environ.get("DEXHAND_REQUIRE_SHARED") == "1":
            pytest.fail(f"{message}; DEXHAND_REQUIRE_SHARED=1, so this is a failure")
        pytest.skip(f"SKIP: {message}")
    return models


def targets_text(targets: dict) -> str:
    """Targets as the CLI's ``--targets`` text, with every digit of each float."""
    return ";".join(f"{tip}={','.join(repr(float(c)) for c in xyz)}" for tip, xyz in targets.items())


def q_text(names: List[str], q) -> str:
    """A configuration as the CLI's ``NAME=VALUE`` text, with every digit."""
    return ",".join(f"{n}={float(v)!r}" for n, v in zip(names, q))
