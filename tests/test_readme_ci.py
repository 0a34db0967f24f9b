"""The README's test command is what CI runs."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return [c.strip() for c in re.findall(r"```bash\n(.*?)```", text, re.S)[:2]]


def test_ci_runs_the_readme_test_command():
    main, tests = readme_commands()
    assert "pytest" in tests and "ada " in main
    ci = (ROOT / ".ci/run").read_text()
    assert tests in ci.splitlines()
