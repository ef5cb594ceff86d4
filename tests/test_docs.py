"""Every code block of README.md and docs/*.md runs, so that an example cannot rot.

- ``python``: the blocks of a page run in order in one namespace, in a scratch folder;
- ``toml``: parsed, and validated as what it is (a scenario, a sweep, or a scenario's table
  merged into a bundled scenario);
- ``bash``: every ``slung`` command is parsed by the real CLI (a wrong option or subcommand
  fails), and those that take seconds are run in the scratch folder; ``dask scheduler`` and
  ``dask worker`` commands are parsed by Dask's own; the install and test
  commands are those CI runs (``.ci/run``), the scripts they name exist.

The pages' placeholder files are the docs' own examples: ``my-scenario.toml`` is the scenario of
docs/scenarios.md, ``my-study.toml`` and ``my-sweep.toml`` the sweep of docs/sweeps.md.
"""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from slung.interface.cli import app

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)

RUN = (
    "slung scenarios",
    "slung show square-flc-load --out my-scenario.toml",
    "slung run square-flc-load --out runs/sq",
    "slung run my-scenario.toml",
    "slung plot runs/sq/result.nc",
    "slung run hover --csv",
    "slung export runs/latest/result.nc --csv hover.csv",
    "slung sweep my-study.toml --out sweeps/my",
    "slung sweep my-study.toml --out sweeps/my --resume",
)
"""The documented commands run for real (the others take minutes or a cluster: parsed only)."""


def blocks(page: Path) -> list[tuple[str, str]]:
    """(language, code) of each fenced block of a page."""
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(page.read_text())]


def _block(page: str, lang: str, index: int = 0) -> str:
    return [code for lg, code in blocks(ROOT / "docs" / page) if lg == lang][index]


PLACEHOLDERS = {
    "my-scenario.toml": _block("scenarios.md", "toml"),
    "my-study.toml": _block("sweeps.md", "toml"),
    "my-sweep.toml": _block("sweeps.md", "toml"),
}


def test_every_block_has_a_language_this_test_runs():
    for page in PAGES:
        for lang, code in blocks(page):
            assert lang in ("python", "toml", "bash"), (page.name, lang, code[:60])


def _check_toml(code: str, folder: Path) -> None:
    from slung.scenarios.schema import Scenario, read_bundled
    from slung.sweep import load_sweep_spec

    data = tomllib.loads(code)
    if "base" in data:  # a sweep
        path = folder / "block-sweep.toml"
        path.write_text(code)
        load_sweep_spec(path)
    elif "vehicles" in data:  # a cooperative scenario
        from slung.coop import CoopScenario

        CoopScenario.from_dict(data, source="doc block")
    elif "duration" in data:  # a whole scenario
        Scenario.from_dict(data, source="doc block")
    else:  # one or more tables of a scenario, e.g. [antiswing]
        Scenario.from_dict({**read_bundled("square-flc-load"), **data}, source="doc block")


def _commands(code: str) -> list[list[str]]:
    """The shell commands of a block as words: comments dropped, lines split at ``;`` and
    ``&&`` outside quotes."""
    out = []
    for line in code.splitlines():
        lex = shlex.shlex(line, posix=True, punctuation_chars=";&")
        lex.whitespace_split, lex.commenters = True, "#"
        words: list[str] = []
        for token in [*lex, ";"]:
            if token in (";", "&&"):
                if words:
                    out.append(words)
                words = []
            else:
                words.append(token)
    return out


def _parse(args: list[str]) -> None:
    """Parse a slung command line with the real CLI, without running it."""
    cmd = typer.main.get_command(app)
    ctx = cmd.make_context("slung", list(args))
    while hasattr(cmd, "resolve_command"):  # a group: descend to the subcommand
        head = getattr(ctx, "_protected_args", None) or getattr(ctx, "protected_args", [])
        name, cmd, rest = cmd.resolve_command(ctx, [*head, *ctx.args])
        ctx = cmd.make_context(name, rest, parent=ctx)


def _check_bash(code: str) -> None:
    ci = {" ".join(words) for words in _commands((ROOT / ".ci" / "run").read_text())}
    runner = CliRunner()
    for words in _commands(code):
        command = " ".join(words)
        if words[0] == "slung":
            _parse(words[1:])
            if command in RUN:
                res = runner.invoke(app, words[1:])
                assert res.exit_code == 0, (command, res.output)
        elif words[0] in ("pip", "pytest", "ruff"):  # the installs and checks CI runs
            assert command in ci or words[0] == "ruff" or "-e" in words, command
        elif words[:2] in (
            ["dask", "scheduler"],
            ["dask", "worker"],
        ):  # a cluster recipe: Dask's own CLI parses it
            from distributed.cli.dask_scheduler import main as scheduler
            from distributed.cli.dask_worker import main as worker

            (scheduler if words[1] == "scheduler" else worker).make_context(command, words[2:])
        elif words[0] == "python" or words[0].startswith("NUMBA_"):
            script = next((w for w in words if w.endswith(".py")), None)
            assert script is None or (ROOT / script).exists(), command
        elif words[0] != "cp":
            raise AssertionError(f"a command this test does not know: {command}")


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p)], ids=lambda p: p.name)
def test_the_pages_code_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    for name, text in PLACEHOLDERS.items():
        (tmp_path / name).write_text(text)
    namespace: dict = {"__name__": "__doc__"}
    for i, (lang, code) in enumerate(blocks(page)):
        where = f"{page.name}, block {i + 1}"
        if lang == "python":
            exec(compile(code, where, "exec"), namespace)
        elif lang == "toml":
            _check_toml(code, tmp_path)
        else:
            _check_bash(code)


def test_a_wrong_option_in_a_documented_command_fails_the_parse():
    with pytest.raises(Exception, match="--nope"):
        _parse(["run", "hover", "--nope"])
    with pytest.raises(Exception, match="nope"):
        _parse(["tune", "nope"])
    with pytest.raises(Exception, match="--nwork"):  # a cluster recipe's Dask command too
        _check_bash("dask worker tcp://head:8786 --nwork 16")


def test_the_field_reference_of_docs_scenarios_is_the_schemas():
    from slung.scenarios.template import REFERENCE_BEGIN, REFERENCE_END, reference_tables

    text = (ROOT / "docs" / "scenarios.md").read_text()
    generated = text.split(REFERENCE_BEGIN + "\n")[1].split(REFERENCE_END)[0]
    assert generated == reference_tables(), "docs/scenarios.md's field reference is stale: regenerate it"
    for field in ("thrust_max", "leg_duration", "land_altitude", "track_time"):
        assert f"| `{field}` |" in generated


def test_slung_show_prints_a_template_that_reads_back_as_the_same_scenario(tmp_path):
    from slung.scenarios.schema import Scenario, bundled, load

    for name in bundled():
        res = CliRunner().invoke(app, ["show", name])
        assert res.exit_code == 0, res.output
        assert Scenario.from_dict(tomllib.loads(res.output)) == load(name), name
    text = CliRunner().invoke(app, ["show", "square-flc"]).output
    assert "thrust_max = 15.0  # maximum thrust of one rotor [N]" in text and "[controller.gains]" in text
    res = CliRunner().invoke(app, ["show", "hover", "--out", str(tmp_path / "mine.toml")])
    assert res.exit_code == 0 and load(tmp_path / "mine.toml").duration == load("hover").duration
    res = CliRunner().invoke(app, ["show", "hovr"])
    assert res.exit_code == 2 and "did you mean 'hover'" in res.output


def test_every_reference_in_the_docs_resolves_inside_the_repo():
    """Users have the repo only: no notes, issues or files outside it are cited, and every file
    a page names exists; each finding code used is explained in docs/physics.md."""
    physics = (ROOT / "docs" / "physics.md").read_text()
    for page in PAGES:
        text = page.read_text()
        for phrase in ("design notes", "issue ", "the issue's", "../shared"):
            assert phrase not in text.lower(), (page.name, phrase)
        pattern = r"\b((?:docs|benchmarks|examples|tests|src/slung)/[\w/.-]+\.(?:md|py|toml))"
        for path in re.findall(pattern, text):
            assert (ROOT / path).exists(), (page.name, path)
        for path in re.findall(r"`(slung/[\w/]+\.py)`", text):
            assert (ROOT / "src" / path).exists(), (page.name, path)
        for code in set(re.findall(r"\b([ULC][1-7]b?)\b", text)):
            assert f"| {code} |" in physics, (page.name, code)
