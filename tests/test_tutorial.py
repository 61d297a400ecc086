"""docs/tutorial.md stays true: its spec, built step by step, is the complete file it shows; that file and its
variants (tighter gain limits, gains written in for `certify check`) load; and each deliberate mistake gives
the exit code 2 and the very message the tutorial prints, naming the key path. All in-process and cheap: no
block is run through the pipeline (a mistake is refused before any computation).

The blocks are found by the HTML comment on the line before their fence (`<!-- tutorial:step -->`,
`tutorial:spec`, `tutorial:weak`, `tutorial:gains`, `tutorial:mistake`, `tutorial:mistake-output`), which
GitHub does not render.
"""

from __future__ import annotations

import re
import shlex

import pytest

from certify import cli
from certify.spec import Sinusoid, parse_spec
from tests.conftest import ROOT

TUTORIAL = ROOT / "docs" / "tutorial.md"
BLOCK = re.compile(r"<!-- tutorial:([a-z-]+) -->\n```[a-z]*\n(.*?)```", re.S)


def _blocks(kind: str) -> list[str]:
    found = [body for k, body in BLOCK.findall(TUTORIAL.read_text(encoding="utf-8")) if k == kind]
    assert found, f"docs/tutorial.md has no block marked tutorial:{kind}"
    return found


def _spec() -> str:
    (spec,) = _blocks("spec")
    return spec


def _with_controller(spec: str, controller: str) -> str:
    """The spec with its `controller:` section (up to the next blank line) replaced by `controller`."""
    start = spec.index("controller:\n")
    end = spec.index("\n\n", start) + 1
    assert controller.startswith("controller:\n")
    return spec[:start] + controller + spec[end:]


def _with_mistake(spec: str, mistake: str) -> str:
    """The spec with the one line of `mistake` that differs from it put in; the other lines of `mistake` are
    context that must match the spec exactly, at one place only."""
    lines, bad = spec.splitlines(), mistake.splitlines()
    fits = []
    for i in range(len(lines) - len(bad) + 1):
        differ = [j for j in range(len(bad)) if lines[i + j] != bad[j]]
        if len(differ) == 1:
            fits.append((i, differ[0]))
    assert len(fits) == 1, f"the mistake block fits the tutorial's spec at {len(fits)} places:\n{mistake}"
    ((i, j),) = fits
    lines[i + j] = bad[j]
    return "\n".join(lines) + "\n"


def test_the_steps_make_up_the_whole_file():
    """Written one after the other, the step blocks are the file shown whole (blank lines aside)."""
    steps = [ln for step in _blocks("step") for ln in step.splitlines() if ln.strip()]
    whole = [ln for ln in _spec().splitlines() if ln.strip()]
    assert steps == whole


def test_the_tutorial_spec_loads():
    spec = parse_spec(_spec(), "my-arm.yaml")
    assert spec.name == "my-arm" and spec.robot.n == 2
    assert isinstance(spec.trajectory, Sinusoid)
    assert spec.controller.Kp is None and spec.controller.limits.kp_max == 400  # gains synthesized
    assert spec.requirements.tracking_error == 0.05
    link0, link1 = spec.robot.links
    # the tutorial's table of the uncertain-number forms, as the loader reads them
    assert (link0.length.lo, link0.length.hi) == (0.4, 0.4)
    assert (link0.mass.lo, link0.mass.nominal, link0.mass.hi) == pytest.approx((2.7, 3.0, 3.3))
    assert (link1.length.lo, link1.length.hi) == pytest.approx((0.295, 0.305))
    assert (link1.mass.lo, link1.mass.nominal, link1.mass.hi) == pytest.approx((1.35, 1.5, 1.65))
    assert (spec.robot.payload.mass.lo, spec.robot.payload.mass.nominal) == (0.0, 0.25)


@pytest.mark.parametrize("kind", ["weak", "gains"])
def test_the_controller_variants_load(kind):
    (controller,) = _blocks(kind)
    spec = parse_spec(_with_controller(_spec(), controller), "my-arm.yaml")
    if kind == "gains":  # what `certify check` gates: gains given
        assert spec.controller.Kp is not None and spec.controller.alpha == 20.5
    else:
        assert spec.controller.Kp is None and spec.controller.limits.kv_max == 3


def _console(block: str) -> tuple[list[str], str, int]:
    """(argv, the one line printed, exit code) of a console block `$ certify ...`, its line, `$ echo $?`."""
    lines = block.strip("\n").splitlines()
    assert len(lines) == 4 and lines[0].startswith("$ certify ") and lines[2] == "$ echo $?", block
    return shlex.split(lines[0][2:])[1:], lines[1], int(lines[3])


@pytest.mark.parametrize("i", range(len(_blocks("mistake"))))
def test_each_mistake_gives_exit_2_and_the_message_shown(i, tmp_path, monkeypatch, capsys):
    mistakes, outputs = _blocks("mistake"), _blocks("mistake-output")
    assert len(mistakes) == len(outputs)
    argv, message, code = _console(outputs[i])
    (tmp_path / "my-arm.yaml").write_text(_with_mistake(_spec(), mistakes[i]))
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == code == 2
    out, err = capsys.readouterr()
    assert out == "" and err == message + "\n"
    path = re.match(r"certify: invalid spec: my-arm\.yaml: ([\w.\[\]]+): ", message).group(1)
    assert path.startswith(("robot.", "controller."))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my-arm.yaml"]  # nothing written


def test_the_readme_links_the_tutorial():
    assert "(docs/tutorial.md)" in (ROOT / "README.md").read_text()
