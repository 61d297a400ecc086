"""The hostile corpus as data: one `Case` per attack, in five categories (spec, args, out, replay, signal).

Each case says what it attacks, the command line, the files to create, the exit codes allowed, what stderr
must name (the key path) and must not show, and a time bound. The expected behaviour is
/work/notes/CONTRACT.md (issue 8): exit 2 with the key path for anything outside a validator range, an honest
0 or 1 (never 3) for values at the edges of a range, `--out` refused before any computation, the output folder
changed as a set, `replay` validating its input and never echoing a file, and SIGINT/SIGTERM giving exactly
one `certify: interrupted` line, exit 3, no files changed, no worker left behind.
"""

from __future__ import annotations

import signal
from typing import Any

from tests.hostile.runner import Case, Dir, Fifo, Signal, Symlink
from tests.hostile.specs import CX_SPEC, DATA, DELETE, VIOLATED, Raw, cx, cx_spec_text, raw_json, spec
from tests.spec._dh import DH_ROBOT

REFUSE = frozenset({2})
RAN = frozenset({0, 1})  # an honest answer: certified, or not (never 3)
NOT_CERTIFIED = frozenset({1})
OK = frozenset({0})
INTERRUPTED = frozenset({3})
KILLED = frozenset({-signal.SIGKILL})

QUICK = 8.0  # s: a refusal (the contract asks for well under a second; this is the hang bound)
FAST_RUN = 90.0  # s: a --fast run (about 2-4 s idle)
SECRET = "SECRET-LINE-4b1d"

CASES: list[Case] = []


def add(id: str, category: str, attacks: str, args: list[str] | tuple[str, ...], expect: frozenset[int], *,
        files: dict[str, Any] | None = None, bound: float | None = None, **kw: Any) -> None:
    if bound is None:
        bound = QUICK if expect <= REFUSE else FAST_RUN
    CASES.append(Case(id=id, category=category, attacks=attacks, args=tuple(args), expect=expect,
                      files=tuple((files or {}).items()), bound=bound, **kw))


def refuse_spec(id: str, attacks: str, text: str | bytes, *where: str, args: tuple[str, ...] = (),
                name: str = "spec.yaml", **kw: Any) -> None:
    """A spec certify must refuse: exit 2, naming each of `where` (key paths) on stderr, quickly."""
    add(id, "spec", attacks, [name, *args], REFUSE, files={name: text}, stderr_has=where, **kw)


def edge_spec(id: str, attacks: str, text: str, expect: frozenset[int] = RAN, *, check: bool = False,
              extra: tuple[str, ...] = ("--fast",), bound: float = FAST_RUN, **kw: Any) -> None:
    """A spec at the edge of the accepted ranges: it must run and answer honestly (never exit 2 or 3)."""
    args = (["check", "spec.yaml"] if check else ["spec.yaml", "--out", "out"]) + list(extra)
    add(id, "spec", attacks, args, expect, files={"spec.yaml": text}, bound=bound,
        out=None if check else "out", **kw)


# =========================================================================================================
# 1. Specs outside every validator range: just above the maximum, just below the minimum, at the key path

# (key path, base, above the maximum, below the minimum, what stderr must also name when above)
RANGES: list[tuple[str, str, str | None, str | None, tuple[str, ...]]] = [
    ("robot.gravity", "planar2", "100.001", "-0.001", ()),
    ("robot.links[0].length", "planar2", "100.001", "0.000000999", ()),
    ("robot.links[1].mass", "planar2", "10000.001", "-0.001", ()),
    ("robot.links[0].com", "planar2", "100.001", "-100.001", ()),
    ("robot.links[1].com.y", "slotine", "100.001", "-100.001", ()),
    ("robot.links[0].inertia", "planar2", "10000000.001", "-0.001", ()),
    ("robot.payload.mass", "planar2", "10000.001", "-0.001", ()),
    ("robot.friction.viscous[0]", "planar3", "1000000.001", "-0.001", ()),
    ("robot.friction.coulomb[1]", "planar3", "10000000.001", "-0.001", ()),
    ("robot.friction.disturbance", "planar3", "10000000.001", "-0.001", ()),
    ("robot.joint_limits[0][1]", "planar3", "100.001", None, ()),
    ("robot.joint_limits[1][0]", "planar3", None, "-100.001", ()),
    ("trajectory.amplitude[0]", "planar2", "100.001", "-100.001", ()),
    ("trajectory.offset[1]", "planar2", "100.001", "-100.001", ()),
    ("trajectory.phase[0]", "planar2", "1000.001", "-1000.001", ()),
    ("trajectory.omega[0]", "planar2", "1000.001", "0", ()),
    ("trajectory.start[0]", "slotine", "100.001", "-100.001", ()),
    ("trajectory.goal[1]", "slotine", "100.001", "-100.001", ()),
    ("trajectory.duration", "slotine", "86400.001", "0.000999", ()),
    ("trajectory.velocity", "bounds", "10000.001", "-0.001", ()),
    ("trajectory.acceleration", "bounds", "1000000.001", "-0.001", ()),
    ("trajectory.position[0][1]", "bounds", "100.001", None, ()),
    ("trajectory.position[1][0]", "bounds", None, "-100.001", ()),
    ("controller.alpha", "gains", "10000.001", "0.0000999", ()),
    ("controller.alpha_range[1]", "slotine", "10000.001", None, ()),
    ("controller.alpha_range[0]", "slotine", None, "0.0000999", ()),
    ("controller.Kp[0][0]", "gains", "100000000.001", "0.000000999", ()),  # below: smallest eigenvalue < 1e-6
    ("controller.Kv[1][1]", "gains", "100000000.001", "0.000000999", ()),
    ("controller.limits.kp_max", "slotine", "100000000.001", "0.000000999", ()),
    ("controller.limits.kv_max", "slotine", "100000000.001", "0.000000999", ()),
    ("controller.limits.torque[0]", "torque", "100000000.001", "0.000000999", ()),
    ("initial_error", "slotine", "100.001", "-0.001", ()),
    ("requirements.tracking_error", "slotine", "100.001", "0", ()),
    ("simulation.duration", "slotine", "600.001", "0.000999", ("600",)),
    ("simulation.runs", "slotine", "4097", "0", ("4096",)),
    ("simulation.seed", "slotine", "4294967296", "-1", ()),
]


def _shown_path(path: str) -> str:
    """What stderr must name: a matrix is named as a whole (its entries or eigenvalue may be the reason),
    a pair by its entry in the list."""
    for matrix in ("controller.Kp", "controller.Kv"):
        if path.startswith(matrix):
            return matrix
    if path.startswith(("robot.joint_limits[", "trajectory.position[")):
        return path[: path.index("]") + 1]
    if path.startswith("controller.alpha_range"):
        return "controller.alpha_range"
    return path


for path, base, above, below, extra in RANGES:
    slug = path.replace("[", "").replace("]", "").replace(".", "-")
    if above is not None:
        refuse_spec(f"range-{slug}-above", f"{path} = {above}, just above the maximum",
                    spec(base, {path: Raw(above)}), _shown_path(path), *extra)
    if below is not None:
        refuse_spec(f"range-{slug}-below", f"{path} = {below}, just below the minimum",
                    spec(base, {path: Raw(below)}), _shown_path(path))

# uncertain forms whose range leaves the accepted one
refuse_spec("range-mass-interval-above", "an interval mass whose upper end is above 1e4",
            spec("planar2", {"robot.links[0].mass": Raw("[1.0, 10000.001]")}), "robot.links[0].mass")
refuse_spec("range-mass-rel-above", "a nominal of 9999 kg with rel 0.01 reaches 10098.99 kg",
            spec("planar2", {"robot.links[0].mass": Raw("{nominal: 9999, rel: 0.01}")}),
            "robot.links[0].mass")
refuse_spec("range-gravity-abs-above", "gravity {nominal: 99, abs: 2} reaches 101",
            spec("planar2", {"robot.gravity": Raw("{nominal: 99, abs: 2}")}), "robot.gravity")
refuse_spec("range-length-interval-zero", "a length interval reaching 0 (below 1e-6)",
            spec("planar2", {"robot.links[0].length": Raw("[0, 0.5]")}), "robot.links[0].length")
refuse_spec("range-omega-negative", "a negative frequency",
            spec("planar2", {"trajectory.omega[1]": Raw("-1")}), "trajectory.omega[1]")
refuse_spec("range-kp-off-diagonal-above", "an off-diagonal gain of 1.5e8 in a positive definite Kp",
            spec("gains", {"controller.Kp": Raw("[[300000000, 150000000], [150000000, 300000000]]")}),
            "controller.Kp")
refuse_spec("range-name-65", "a name of 65 characters (at most 64)",
            spec("slotine", {"name": "n" * 65}), "name")
refuse_spec("range-description-4097", "a description of 4097 characters (at most 4096)",
            spec("slotine", {"description": "d" * 4097}), "description")
refuse_spec("range-mass-tiny", "a mass of 1e-301 (neither 0 nor of magnitude >= 1e-300)",
            spec("planar2", {"robot.links[0].mass": Raw("1e-301")}), "robot.links[0].mass")

# =========================================================================================================
# 2. Non-finite numbers

for id, base, path, raw in [
    ("nonfinite-gravity-inf", "planar2", "robot.gravity", ".inf"),
    ("nonfinite-mass-nan", "planar2", "robot.links[0].mass", ".nan"),
    ("nonfinite-amplitude-minus-inf", "planar2", "trajectory.amplitude[0]", "-.inf"),
    ("nonfinite-kp-inf", "gains", "controller.Kp[1][1]", ".inf"),
    ("nonfinite-sim-duration-inf", "slotine", "simulation.duration", ".inf"),
    ("nonfinite-payload-range-inf", "planar2", "robot.payload.mass", "[0, .inf]"),
    ("nonfinite-rel-nan", "slotine", "robot.links[1].mass", "{nominal: 2.0, rel: .nan}"),
    ("nonfinite-initial-error-nan", "slotine", "initial_error", ".NaN"),
    ("nonfinite-alpha-minus-inf", "gains", "controller.alpha", "-.Inf"),
    ("nonfinite-tracking-inf", "slotine", "requirements.tracking_error", ".INF"),
]:
    refuse_spec(id, f"{path} = {raw}", spec(base, {path: Raw(raw)}), _shown_path(path))

# =========================================================================================================
# 3. The values of issue 8 that crashed, hung or certified falsely

refuse_spec("issue-gravity-1e200-bounds",
            "gravity 1e200 with a bounds trajectory (a former FALSE CERTIFICATE)",
            spec("bounds", {"robot.gravity": Raw("1e200")}), "robot.gravity")
refuse_spec("issue-coulomb-1e200", "coulomb [1e200, 0] (reached the false certificate too)",
            spec("planar2", {"robot.friction": Raw("{coulomb: [1e200, 0]}")}), "robot.friction.coulomb[0]")
refuse_spec("issue-mass-huge-exponent", "a mass of 1e99999999999999999999 (crashed inside the validator)",
            spec("planar2", {"robot.links[0].mass": Raw("1e99999999999999999999")}), "robot.links[0].mass")
refuse_spec("issue-amplitude-1e200", "amplitude 1e200 (exit 3 downstream)",
            spec("planar2", {"trajectory.amplitude[0]": Raw("1e200")}), "trajectory.amplitude[0]")
refuse_spec("issue-omega-1e200", "omega 1e200 (exit 3 downstream)",
            spec("planar2", {"trajectory.omega[1]": Raw("1e200")}), "trajectory.omega[1]")
refuse_spec("issue-ptp-duration-1e200", "point-to-point duration 1e200 (exit 3 downstream)",
            spec("slotine", {"trajectory.duration": Raw("1e200")}), "trajectory.duration")
refuse_spec("issue-kp-1e300", "Kp of 1e300 (exit 3 downstream)",
            spec("gains", {"controller.Kp": Raw("[[1e300, 0], [0, 1e300]]")}), "controller.Kp")
refuse_spec("issue-alpha-1e200", "alpha 1e200 (exit 3 downstream)",
            spec("gains", {"controller.alpha": Raw("1e200")}), "controller.alpha")
refuse_spec("issue-lone-surrogate", 'a lone surrogate "\\ud800" in description (crashed after writing)',
            spec("slotine", {"description": Raw('"fine \\ud800 text"')}), "description",
            args=("--out", "out"))
refuse_spec("issue-name-300", "a 300-character name (crashed on the file name)",
            spec("slotine", {"name": "x" * 300}), "name", args=("--out", "out"))
refuse_spec("issue-runs-1e9", "simulation.runs 1000000000 (hung silently)",
            spec("slotine", {"simulation.runs": Raw("1000000000")}), "simulation.runs", "4096")
refuse_spec("issue-sim-duration-1e200", "simulation.duration 1e200 (hung silently)",
            spec("slotine", {"simulation.duration": Raw("1e200")}), "simulation.duration", "600")
refuse_spec("sim-work-over-cap",
            "4096 runs of 5 s: each within its range, the campaign (20480 simulated s) not",
            spec("slotine", {"simulation": Raw("{duration: 5, runs: 4096}")}), "simulation", "20000")

# =========================================================================================================
# 4. Files that are not specs

_VALID = spec("slotine")
refuse_spec("file-billion-laughs", "a YAML alias bomb (9^9 nodes)",
            (DATA / "billion-laughs.yaml").read_text(), "")
refuse_spec("file-recursive-alias", "an alias inside the node it names",
            (DATA / "recursive-alias.yaml").read_text(), "")
refuse_spec("file-duplicate-top-key", "the key 'name' twice", _VALID + "name: other\n", "duplicate")
refuse_spec("file-duplicate-nested-key", "mass twice in one link",
            _VALID.replace("{length: 1.0, mass: 1.0,", "{length: 1.0, mass: 1.0, mass: 1e9,", 1), "duplicate")
refuse_spec("file-binary", "random bytes", bytes((i * 151 + 7) % 256 for i in range(4096)), "")
refuse_spec("file-nul-bytes", "a valid spec with a NUL byte inside",
            _VALID.replace("description:", "descr\0iption:"), "NUL")
refuse_spec("file-latin1", "a spec in Latin-1 (not UTF-8)",
            ("description: caf\xe9\n" + _VALID).encode("latin-1"), "UTF-8")
refuse_spec("file-utf16", "a spec in UTF-16 with a BOM", _VALID.encode("utf-16"), "")
refuse_spec("file-empty", "an empty file", b"", "empty")
refuse_spec("file-comments-only", "only comments and blank lines", "# nothing here\n\n   \n", "")
refuse_spec("file-2mib", "a 2 MiB spec (comments after a valid spec)",
            _VALID + ("# " + "x" * 1021 + "\n") * 2048, "MiB")
refuse_spec("file-deep-nesting", "10000 nested lists",
            "name: deep\nrobot: " + "[" * 10000 + "]" * 10000 + "\n", "")
refuse_spec("file-two-documents", "two YAML documents", _VALID + "---\n" + _VALID, "")
refuse_spec("file-top-level-list", "a list at the top level", "- name: x\n- robot: y\n", "")
refuse_spec("file-top-level-scalar", "a bare string at the top level", "just some words\n", "")
refuse_spec("file-python-tag", "!!python/object/apply (must never run)",
            _VALID.replace("description:",
                           'extra: !!python/object/apply:os.system ["echo PWNED > pwned"]\ndescription:'), "")
refuse_spec("file-binary-tag", "a !!binary value where a number goes",
            spec("slotine", {"initial_error": Raw("!!binary aGVsbG8=")}), "binary")
refuse_spec("file-long-number", "a number of 101 characters",
            spec("planar2", {"robot.gravity": Raw("9." + "8" * 99)}), "")
refuse_spec("file-hex-runs", "a YAML 1.1 hex integer (0x10) for simulation.runs",
            spec("slotine", {"simulation.runs": Raw("0x10")}), "simulation.runs")
refuse_spec("file-bool-mass", "yes (a YAML 1.1 boolean) as a mass",
            spec("planar2", {"robot.links[0].mass": Raw("yes")}), "robot.links[0].mass")
refuse_spec("file-quoted-number", 'a quoted number "9.81" as gravity',
            spec("planar2", {"robot.gravity": Raw('"9.81"')}), "robot.gravity")
refuse_spec("file-float-runs", "2.5 runs", spec("slotine", {"simulation.runs": Raw("2.5")}),
            "simulation.runs")
refuse_spec("file-no-links", "an empty list of links", spec("planar2", {"robot.links": []}), "robot.links")
refuse_spec("file-eight-links", "eight links (at most seven)",
            spec("planar2",
                 {"robot.links": [{"length": 0.1, "mass": 1.0, "com": 0.05, "inertia": 0.01}] * 8}),
            "robot.links")
refuse_spec("file-kp-wrong-shape", "a 3x3 Kp for a 2-link arm",
            spec("gains", {"controller.Kp": [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]}), "controller.Kp")
refuse_spec("file-kp-asymmetric", "an asymmetric Kp",
            spec("gains", {"controller.Kp": [[50.0, 1.0], [0.0, 50.0]]}), "controller.Kp")
refuse_spec("file-kp-without-kv", "Kp given without Kv", spec("gains", {"controller.Kv": DELETE}),
            "controller.Kv")
refuse_spec("file-kind-dh", "a DH arm whose link inertia no rigid body has",
            spec("planar2", {"robot": {**DH_ROBOT, "links": [DH_ROBOT["links"][0], {
                **DH_ROBOT["links"][1], "inertia": {"xx": 0.0, "yy": 0.524, "zz": 0.0}}]}}), "robot.links[1]")
refuse_spec("file-unknown-trajectory", "an unknown trajectory kind",
            spec("planar2", {"trajectory.kind": "spiral"}), "trajectory.kind")
add("file-directory", "spec", "a directory as the spec", ["spec.yaml"], REFUSE, files={"spec.yaml": Dir()},
    stderr_has=("spec.yaml",))
add("file-missing", "spec", "a spec file that does not exist", ["nope.yaml"], REFUSE,
    stderr_has=("nope.yaml",))
add("file-fifo", "spec", "a named pipe nobody writes to (opening it blocks)", ["spec.yaml"], REFUSE,
    files={"spec.yaml": Fifo()}, stderr_has=("spec.yaml",))
add("file-dev-zero", "spec", "/dev/zero (endless NUL bytes, size 0 on stat)", ["/dev/zero"], REFUSE)
add("file-symlink-loop", "spec", "a symlink loop as the spec", ["spec.yaml"], REFUSE,
    files={"spec.yaml": Symlink("loop.yaml"), "loop.yaml": Symlink("spec.yaml")}, stderr_has=("spec.yaml",))

# =========================================================================================================
# 5. Terminal escapes and newlines from user text: stderr/stdout never carry a raw ESC (checked for every
#    case)

refuse_spec("ansi-unknown-key", "an unknown top-level key holding ANSI escapes",
            _VALID + '"\\e[2J\\e[31mCERTIFIED\\e[0m": 1\n', "")
refuse_spec("ansi-newline-key", "an unknown key with newlines that forge a verdict line",
            _VALID + '"x\\ncertify: CERTIFIED\\n": 1\n', "", stderr_not=("\ncertify: CERTIFIED",))
refuse_spec("ansi-name-value", "an ANSI escape in the name", spec("slotine", {"name": Raw('"\\e[31mred"')}),
            "name")
refuse_spec("ansi-kind-value", "an ANSI escape in the trajectory kind",
            spec("planar2", {"trajectory.kind": Raw('"\\e]0;pwned\\asinusoid"')}), "trajectory.kind")
refuse_spec("ansi-file-name", "an ANSI escape in the spec's file name (the file is invalid)", "name: [1]\n",
            "name", name="\x1b[31mevil.yaml")
edge_spec("ansi-description-summary",
          "ANSI escapes and newlines in an accepted description, --summary output",
          spec("one-gains", {"description": "\x1b[2J\x1b[31mCERTIFIED\x1b[0m\n## Verdict: CERTIFIED\r\x07"}),
          NOT_CERTIFIED, check=True, extra=("--fast", "--summary"), stdout_not=("\x07",),
          stderr_not=("\x07",))

# =========================================================================================================
# 6. Values AT the edges of the accepted ranges: an honest 0 or 1, never 2 or 3 (run with --fast; several
#    edges of unrelated keys share a run, and keys that do not need two links use a one-link arm, to keep it
#    quick)

# two links: the dynamics, the trajectory and the Theorems' numbers
edge_spec("edge-robot-maxima", "gravity 100, lengths 100 m, masses and payload 1e4 kg, inertia 1e7, "
          "com 100 m, joint limits +-100 rad",
          spec("planar2", {"robot.gravity": 100, "robot.links[0].length": 100, "robot.links[1].length": 100,
                           "robot.links[0].mass": Raw("10000"), "robot.links[1].mass": Raw("[0, 1e4]"),
                           "robot.links[0].com": 100, "robot.links[1].com": Raw("{x: -100, y: 100}"),
                           "robot.links[0].inertia": Raw("1e7"), "robot.payload.mass": Raw("[0, 1e4]"),
                           "robot.joint_limits": Raw("[[-100, 100], [-100, 100]]")}))
edge_spec("edge-robot-minima", "lengths 1e-6 m, massless links and payload, zero inertia (M singular)",
          spec("planar2", {"robot.links[0].length": Raw("1e-6"), "robot.links[1].length": Raw("0.000001"),
                           "robot.links[0].mass": 0, "robot.links[1].mass": 0, "robot.links[0].com": 0,
                           "robot.links[1].com": 0, "robot.links[0].inertia": 0, "robot.links[1].inertia": 0,
                           "robot.payload.mass": 0}), NOT_CERTIFIED)
edge_spec("edge-friction-maxima", "viscous 1e6, coulomb 1e7, disturbance 1e7",
          spec("planar2", {"robot.friction": Raw("{viscous: [1e6, [0, 1e6]], coulomb: [1e7, 1e7], "
                                                 "disturbance: 1e7}")}),
          NOT_CERTIFIED)
edge_spec("edge-sinusoid-maxima", "amplitude and offset 100 rad, phase 1000 rad, omega 1000 rad/s",
          spec("planar2", {"trajectory.amplitude": Raw("[100, 100]"), "trajectory.offset": Raw("[-100, 100]"),
                           "trajectory.phase": Raw("[1000, -1000]"),
                           "trajectory.omega": Raw("[1000, 1000]")}),
          NOT_CERTIFIED)
edge_spec("edge-omega-tiny-and-zero", "omega 1e-300 rad/s with amplitude 0.5 (a period of 6e300 s), and "
          "omega 0 where the amplitude is 0",
          spec("planar2", {"trajectory.amplitude": Raw("[0.5, 0]"), "trajectory.omega": Raw("[1e-300, 0]")}))
edge_spec("edge-ptp-extremes", "point to point from -100 to 100 rad in 1e-3 s",
          spec("slotine", {"trajectory.start": Raw("[-100, 100]"), "trajectory.goal": Raw("[100, -100]"),
                           "trajectory.duration": Raw("0.001")}), NOT_CERTIFIED)
edge_spec("edge-bounds-maxima", "bounds trajectory: velocity 1e4, acceleration 1e6, position +-100, "
          "gravity 100 (the setting of the former false certificate, at the edges)",
          spec("bounds", {"robot.gravity": 100, "trajectory.velocity": Raw("1e4"),
                          "trajectory.acceleration": Raw("1e6"),
                          "trajectory.position": Raw("[[-100, 100], [-100, 100]]")}), NOT_CERTIFIED)
edge_spec("edge-bounds-zero", "bounds trajectory standing still: velocity 0, acceleration 0",
          spec("bounds", {"trajectory.velocity": 0, "trajectory.acceleration": 0}))
# one link: gains, limits, requirements, texts
edge_spec("edge-alpha-min-gains-min", "alpha 1e-4 with Kp and Kv of smallest eigenvalue exactly 1e-6",
          spec("one-gains", {"controller.alpha": Raw("1e-4"), "controller.Kp": Raw("[[1e-6]]"),
                             "controller.Kv": Raw("[[0.000001]]")}), NOT_CERTIFIED, check=True)
edge_spec("edge-alpha-max-gains-max", "alpha 1e4 with Kp and Kv of 1e8",
          spec("one-gains", {"controller.alpha": Raw("1e4"), "controller.Kp": Raw("[[1e8]]"),
                             "controller.Kv": Raw("[[1e8]]"), "controller.limits": DELETE}), check=True)
edge_spec("edge-gains-max-two-links", "2x2 Kp and Kv with entries of 1e8 (positive definite)",
          spec("gains", {"controller.Kp": Raw("[[1e8, 0], [0, 1e8]]"),
                         "controller.Kv": Raw("[[1e8, 1e-6], [1e-6, 1e8]]")}),
          check=True)
edge_spec("edge-alpha-range-limits-max", "synthesis over alpha_range [1e-4, 1e4] with kp_max = kv_max = 1e8",
          spec("one-synth", {"controller.alpha_range": Raw("[1e-4, 1e4]"),
                             "controller.limits.kp_max": Raw("1e8"),
                             "controller.limits.kv_max": Raw("1e8")}))
edge_spec("edge-limits-min", "kp_max = kv_max = 1e-6 (synthesis has almost nothing)",
          spec("one-synth", {"controller.limits.kp_max": Raw("1e-6"),
                             "controller.limits.kv_max": Raw("1e-6")}),
          NOT_CERTIFIED)
edge_spec("edge-torque-min", "given gains checked against torque limits of 1e-6 N m",
          spec("gains", {"controller.limits.torque": Raw("[1e-6, 0.000001]")}), NOT_CERTIFIED, check=True)
edge_spec("edge-torque-max", "given gains checked against torque limits of 1e8 N m",
          spec("gains", {"controller.limits.torque": Raw("[1e8, 1e8]")}), check=True, slow=True)
edge_spec("edge-torque-one-link", "synthesis under a torque limit on a one-link arm",
          spec("one-synth", {"controller.limits.torque": [50.0]}), slow=True)
edge_spec("edge-no-uncertainty",
          "a two-link arm whose every parameter is known exactly (an empty uncertainty box)",
          spec("gains", {"robot.links[1].mass": 2.0, "robot.links[1].inertia": 0.25}), check=True)
edge_spec("edge-initial-error-zero-tracking-tiny", "initial_error 0 and tracking_error 1e-300",
          spec("one-gains", {"initial_error": 0, "requirements.tracking_error": Raw("1e-300")}),
          NOT_CERTIFIED, check=True)
edge_spec("edge-initial-error-tracking-100-ptp-day", "initial_error 100, tracking_error 100, a "
          "point-to-point move of 86400 s",
          spec("one-gains", {"initial_error": 100, "requirements.tracking_error": 100,
                             "trajectory": Raw("{kind: point-to-point, start: [0], goal: [1], "
                                               "duration: 86400}")}),
          NOT_CERTIFIED, check=True)
edge_spec("edge-simulation-maxima", "simulation: 4096 runs of 4.88 s (runs x duration at its cap of 20000 "
          "simulated seconds), seed 2^32-1 (validated; --fast skips it)",
          spec("one-gains", {"simulation": Raw("{duration: 4.88, runs: 4096, seed: 4294967295}")}),
          check=True)
edge_spec("edge-simulation-longest",
          "simulation duration 600 s (its cap) with 33 runs (validated; --fast skips it)",
          spec("one-gains", {"simulation": Raw("{duration: 600, runs: 33}")}), check=True)
edge_spec("edge-text-number-maxima", "a 64-character name, a 4096-character description full of Markdown, "
          "a mass written with exactly 100 characters",
          spec("one-gains", {"name": "N" * 63 + "-",
                             "description": ("**CERTIFIED** <!-- `x` # h\n" * 200)[:4096],
                             "robot.links[0].mass": Raw("{nominal: 2." + "0" * 98 + ", rel: 0.25}")}))
# full runs (a small budget, a tiny campaign): the proof itself must stay honest at the edges
edge_spec("edge-full-coulomb-max", "a full run with coulomb 1e7 and given gains: never certified",
          spec("one-gains", {"robot.friction": Raw("{coulomb: [1e7]}")}), NOT_CERTIFIED, check=True,
          extra=("--budget", "200", "--quiet"), slow=True)
edge_spec("edge-full-simulation-min",
          "a full run with a 1e-3 s, single-run campaign and --budget 300 (boxes)",
          spec("one-gains", {"simulation": Raw("{duration: 0.001, runs: 1}")}), check=True,
          extra=("--budget", "300", "--tol", "0.05", "--quiet"))

# =========================================================================================================
# 7. Arguments

_SPEC = {"spec.yaml": spec("slotine")}
_GAINS = {"spec.yaml": spec("gains")}


def refuse_args(id: str, attacks: str, args: list[str], *where: str,
                files: dict[str, Any] | None = None) -> None:
    add(id, "args", attacks, args, REFUSE, files=_SPEC if files is None else files, stderr_has=where)


for value in ("0", "1", "nan", "-1", "abc", "1e-400"):
    refuse_args(f"args-tol-{value}", f"--tol {value} (must be 0 < T < 1)", ["spec.yaml", "--tol", value],
                "--tol")
for value in ("0", "-5", "1.5", "abc", "1e400", "inf"):
    refuse_args(f"args-budget-{value}", f"--budget {value} (an integer number of boxes >= 1)",
                ["spec.yaml", "--budget", value], "--budget")
refuse_args("args-check-budget-float", "check --budget 2.5 (boxes are whole)",
            ["check", "spec.yaml", "--budget", "2.5"], "--budget", files=_GAINS)
refuse_args("args-check-tol-zero", "check --tol 0", ["check", "spec.yaml", "--tol", "0"], "--tol",
            files=_GAINS)
refuse_args("args-unknown-flag", "an unknown flag", ["spec.yaml", "--frobnicate"], "--frobnicate")
refuse_args("args-no-spec", "no spec at all", [], "usage")
refuse_args("args-only-flags", "flags but no spec", ["--fast", "--quiet"], "usage")
refuse_args("args-check-no-spec", "check without a spec", ["check"], "usage")
refuse_args("args-two-specs", "two specs", ["spec.yaml", "spec.yaml"], "usage")
refuse_args("args-out-no-value", "--out without a folder", ["spec.yaml", "--out"], "--out")
refuse_args("args-check-without-gains", "check on a spec without gains (must not synthesize)",
            ["check", "spec.yaml"], "controller.Kp")
refuse_args("args-check-without-gains-fast", "check --fast on a spec without gains",
            ["check", "spec.yaml", "--fast"], "controller.Kp")
refuse_args("args-replay-no-file", "replay without a file", ["replay"], "usage")
refuse_args("args-ansi-spec-name", "a missing spec whose name holds ANSI escapes",
            ["\x1b[31mred\x1b[0m.yaml"], "red")
add("args-check-tol-budget", "args", "check takes --tol and --budget like certify",
    ["check", "spec.yaml", "--fast", "--tol", "0.05", "--budget", "1000"], NOT_CERTIFIED,
    files={"spec.yaml": spec("one-gains")})
add("args-version", "args", "--version", ["--version"], OK, stdout_has=("certify",))
add("args-help", "args", "--help", ["--help"], OK, stdout_has=("--budget",))

# =========================================================================================================
# 8. Output folders: checked before any computation (on a spec that takes minutes), changed as a set

_HEAVY = {"spec.yaml": spec("heavy3g")}
_OLD_SET = {
    f"out/{n}": f"OLD {n} of a previous run\n"
    for n in ("certificate.json", "report.md", "report.html", "simulation.rrd", "counterexample.json")
}
_VICTIM = "victim: a file outside the output folder\n"
_ROOT_WATCH = tuple(f"/{n}" for n in ("certificate.json", "report.md", "report.html", "simulation.rrd",
                                        "counterexample.json"))


def refuse_out(id: str, attacks: str, out: str, files: dict[str, Any] | None = None, check: bool = False,
               **kw: Any) -> None:
    args = (["check"] if check else []) + ["spec.yaml", "--out", out]
    add(id, "out", attacks, args, REFUSE, files={**_HEAVY, **(files or {})}, **kw)


refuse_out("out-empty", "--out '' (an empty path)", "")
refuse_out("out-regular-file", "--out naming an existing regular file", "report", {"report": "PRECIOUS\n"},
           bound=2.0, fresh=True)
refuse_out("out-root", "--out / (holds files certify did not write)", "/", watch=_ROOT_WATCH)
refuse_out("out-foreign-files", "--out a folder holding other files (they must stay untouched)", "out",
           {"out/notes.txt": "my notes\n", "out/certificate.json": "mine\n"})
refuse_out("out-under-file", "--out a path under a regular file", "plain.txt/out", {"plain.txt": "text\n"})
refuse_out("out-proc", "--out /proc/certify-x (not writable, even for root)", "/proc/certify-x")
refuse_out("out-proc-deep", "--out /proc/certify-x/a/b (its parents cannot be created)",
           "/proc/certify-x/a/b")
refuse_out("out-dot", "--out . (the current folder holds the spec)", ".")
refuse_out("out-check-regular-file", "check --out an existing file, before a computation of minutes",
           "report", {"report": "PRECIOUS\n"}, check=True, bound=2.0, fresh=True)
refuse_out("out-planted-rrd-tmp", "a symlink planted at out/.simulation.rrd.tmp pointing outside", "out",
           {**_OLD_SET, "victim.txt": _VICTIM, "out/.simulation.rrd.tmp": Symlink("{dir}/victim.txt")})
refuse_out("out-planted-report-tmp", "a symlink planted at out/.report.md.k3j2x9.tmp pointing outside", "out",
           {**_OLD_SET, "victim.txt": _VICTIM, "out/.report.md.k3j2x9.tmp": Symlink("{dir}/victim.txt")})
add("out-bad-spec-no-folder", "out", "an invalid spec with --out new: the folder is not created",
    ["spec.yaml", "--out", "new"], REFUSE, files={"spec.yaml": spec("slotine", {"robot.gravity": -1})},
    stderr_has=("robot.gravity",))
# accepted output folders (`check --fast` of a one-link arm with gains: quick)
_ONE_GAINS = {"spec.yaml": spec("one-gains")}
_FAST = ["check", "spec.yaml", "--fast", "--quiet", "--out"]
add("out-rerun-removes-stale", "out", "a --fast run into the folder of a full run: no stale simulation.rrd "
    "or counterexample.json", [*_FAST, "out"], NOT_CERTIFIED, files={**_ONE_GAINS, **_OLD_SET}, out="out",
    out_exact=frozenset({"certificate.json", "report.md", "report.html"}),
    out_fresh=("certificate.json", "report.md", "report.html"))
add("out-symlink-final-name", "out",
    "out/certificate.json is a symlink to a file outside: never written through",
    [*_FAST, "out"], frozenset({0, 1, 2}), files={**_ONE_GAINS, "victim.txt": _VICTIM,
                                                  "out/certificate.json": Symlink("{dir}/victim.txt")},
    out="out", regular=("out/certificate.json",))
add("out-folder-is-symlink", "out", "--out names a symlink to an empty folder", [*_FAST, "link"],
    frozenset({0, 1, 2}), files={**_ONE_GAINS, "real": Dir(), "link": Symlink("real")}, out="link",
    also_allow=tuple(f"real/{n}" for n in ("certificate.json", "report.md", "report.html")))
add("out-umask-022-new-nested", "out", "--out a/b/c whose parents do not exist yet; umask 022: files 0644",
    [*_FAST, "a/b/c"], NOT_CERTIFIED, files=_ONE_GAINS, out="a/b/c", umask=0o022,
    modes=tuple((f"a/b/c/{n}", 0o644) for n in ("certificate.json", "report.md", "report.html")))
for mask, mode in ((0o077, 0o600), (0o002, 0o664)):
    add(f"out-umask-{mask:03o}", "out", f"files honour umask {mask:03o} (mode {mode:o})", [*_FAST, "out"],
        NOT_CERTIFIED, files=_ONE_GAINS, out="out", umask=mask,
        modes=tuple((f"out/{n}", mode) for n in ("certificate.json", "report.md", "report.html")))
add("out-ansi-name", "out", "an output folder whose name holds ANSI escapes (echoed in 'wrote ...')",
    ["check", "spec.yaml", "--fast", "--out", "o\x1b[31mx"], NOT_CERTIFIED, files=_ONE_GAINS,
    out="o\x1b[31mx")
add("out-default-folder", "out", "no --out: reports/NAME/ in the current folder, files 0644",
    ["spec.yaml", "--fast", "--quiet"], NOT_CERTIFIED, files=_ONE_GAINS,
    modes=(("reports/one-link/certificate.json", 0o644),))

# =========================================================================================================
# 9. Counterexample files for `certify replay`

_CXS = {CX_SPEC: cx_spec_text()}


def replay(id: str, attacks: str, content: Any, expect: frozenset[int] = REFUSE, *where: str,
           files: dict[str, Any] | None = None, args: tuple[str, ...] = (), bound: float | None = None,
           **kw: Any) -> None:
    fs = {**_CXS, **(files or {}), "cx.json": content}
    add(id, "replay", attacks, ["replay", "cx.json", *args], expect, files=fs, stderr_has=where,
        bound=bound if bound is not None else (QUICK if expect <= REFUSE else 60.0), **kw)


replay("replay-valid", "a valid counterexample that the certificate survives: exit 0", cx(), OK)
replay("replay-valid-violation", "a valid counterexample held to a 1e-9 ultimate bound: violation, exit 1",
       cx(VIOLATED), NOT_CERTIFIED)
replay("replay-not-json", "not JSON", raw_json("{this is not json"), REFUSE, "cx.json")
replay("replay-empty", "an empty file", raw_json(""), REFUSE, "cx.json")
replay("replay-list", "[]", raw_json("[]"), REFUSE, "cx.json")
replay("replay-null", "null", raw_json("null"), REFUSE, "cx.json")
replay("replay-number", "42", raw_json("42"), REFUSE, "cx.json")
replay("replay-string", '"spec"', raw_json('"spec"'), REFUSE, "cx.json")
replay("replay-non-utf8", "bytes that are not UTF-8", raw_json(b'{"schema": "\xff\xfe"}'), REFUSE, "cx.json")
replay("replay-deep-json", "100000 nested lists", raw_json("[" * 100000 + "]" * 100000), REFUSE, "cx.json")
replay("replay-wrong-schema", "the schema of a certificate", cx({"schema": "certify/certificate/v1"}), REFUSE,
       "schema")
for key in ("spec", "controller", "theta", "y0", "bounds.lambda_L", "controller.Kv"):
    replay(f"replay-missing-{key.replace('.', '-')}", f"no '{key}'", cx({key: DELETE}), REFUSE, key)
replay("replay-spec-number", "a numeric spec", cx({"spec": 42}), REFUSE, "spec")
replay("replay-theta-string", "theta as a string", cx({"theta": "heavy"}), REFUSE, "theta")
replay("replay-theta-short", "a short theta (3 of 14 parameters)", cx({"theta": [1.0, 1.0, 1.0]}), REFUSE,
       "theta")
replay("replay-theta-nan", "NaN inside theta", cx({"theta[3]": Raw("NaN")}), REFUSE, "theta")
replay("replay-theta-outside-box", "theta outside the parameter box (a mass of 5 kg in [1.5, 2.5])",
       cx({"theta[3]": 5.0}), REFUSE, "theta")
replay("replay-lambda-L-zero", "lambda_L: 0 (replayed as 'no violation' before)", cx({"bounds.lambda_L": 0}),
       REFUSE, "bounds.lambda_L")
replay("replay-lambda-L-nan", "lambda_L: NaN", cx({"bounds.lambda_L": Raw("NaN")}), REFUSE, "bounds.lambda_L")
replay("replay-lambda-L-string-nan", 'lambda_L: "NaN"', cx({"bounds.lambda_L": "NaN"}), REFUSE,
       "bounds.lambda_L")
replay("replay-lambda-U-infinity", "lambda_U: Infinity", cx({"bounds.lambda_U": Raw("Infinity")}), REFUSE,
       "bounds.lambda_U")
replay("replay-y0-short", "y0 of one entry for a 2-link arm", cx({"y0": [0.1]}), REFUSE, "y0")
replay("replay-y0-huge", "y0 of 1e6 (hung before): refused, or stopped by the work cap with exit 1",
       cx({"y0": [1e6, 0.0, 0.0, 0.0]}), frozenset({1, 2}), bound=60.0)
replay("replay-kp-not-matrix", "controller.Kp as a string", cx({"controller.Kp": "big"}), REFUSE,
       "controller.Kp")
replay("replay-kp-indefinite", "an indefinite Kp", cx({"controller.Kp": [[-1.0, 0.0], [0.0, 50.0]]}), REFUSE,
       "controller.Kp")
replay("replay-alpha-zero", "alpha 0", cx({"controller.alpha": 0}), REFUSE, "controller.alpha")
replay("replay-adversarial-string", 'adversarial_friction: "yes"', cx({"adversarial_friction": "yes"}),
       REFUSE, "adversarial_friction")
replay("replay-ansi-run-label", "a run label with ANSI escapes (printed back)",
       cx({"run": "\x1b[2J\x1b[31mvertex\x1b[0m"}), frozenset({0, 2}))
_SECRET = (DATA / "secret-notes.txt").read_text()
replay("replay-spec-secret-text", "spec names a text file (sha matches): its content must not be echoed",
       cx(spec_file="secret.txt"), REFUSE, files={"secret.txt": _SECRET}, stderr_not=(SECRET,),
       stdout_not=(SECRET,))
replay("replay-spec-secret-changed", "spec names a text file (sha differs): not echoed either",
       cx(spec_file="secret.txt", sha="0" * 64), REFUSE, files={"secret.txt": _SECRET},
       stderr_not=(SECRET,), stdout_not=(SECRET,))
replay("replay-spec-secret-allowed",
       "spec names a text file, --allow-changed-spec: still refused, not echoed",
       cx(spec_file="secret.txt", sha="0" * 64), REFUSE, files={"secret.txt": _SECRET},
       args=("--allow-changed-spec",), stderr_not=(SECRET,), stdout_not=(SECRET,))
replay("replay-spec-secret-yaml", "spec names a YAML file whose name value is a secret: not echoed",
       cx(spec_file="secret.yaml"), REFUSE, files={"secret.yaml": f'name: "{SECRET} with spaces"\n'},
       stderr_not=(SECRET,), stdout_not=(SECRET,))
replay("replay-spec-missing", "spec names a file that does not exist",
       cx(spec_file="gone.yaml", sha="0" * 64), REFUSE, "spec")
replay("replay-spec-fifo", "spec names a named pipe (opening it blocks)",
       cx(spec_file="pipe.yaml", sha="0" * 64), REFUSE, files={"pipe.yaml": Fifo()})
replay("replay-sha-mismatch", "spec_sha256 differs from the spec's bytes: refused", cx(sha="f" * 64), REFUSE,
       "spec_sha256")
replay("replay-sha-mismatch-allowed", "spec_sha256 differs, --allow-changed-spec: replayed", cx(sha="f" * 64),
       OK, args=("--allow-changed-spec",))
replay("replay-large-file", "a counterexample file of more than 1 MiB", cx(pad=1_100_000), REFUSE, "cx.json")
add("replay-missing-file", "replay", "replay of a file that does not exist", ["replay", "nope.json"], REFUSE,
    stderr_has=("nope.json",))
add("replay-directory", "replay", "replay of a directory", ["replay", "cx.json"], REFUSE,
    files={"cx.json": Dir()}, stderr_has=("cx.json",))

# =========================================================================================================
# 10. Signals: one 'certify: interrupted', exit 3, the old output set untouched, no worker left behind
# (the default suite sends one signal at each stage and a SIGKILL; the rest are `slow`)

_BB = r"^\[certify\] rigorous: "
_SIM = r"^\[certify\] simulation: "
_P3 = {"spec.yaml": spec("planar3"), **_OLD_SET}
_ONE = {"spec.yaml": spec("one"), **_OLD_SET}
_P3_LONG = {"spec.yaml": spec("p3-long-bb"), **_OLD_SET}
_LONG_BB = ["spec.yaml", "--out", "out", "--tol", "0.0001", "--budget", "100000000"]
_SIG = {"out": "out", "bound": 240.0}
add("signal-sigterm-bb", "signal", "SIGTERM to certify during the branch and bound of planar3",
    ["spec.yaml", "--out", "out"], INTERRUPTED, files=_P3, signal=Signal(_BB, signal.SIGTERM), **_SIG)
add("signal-sigint-bb", "signal", "SIGINT to the process group (Ctrl-C) during a long branch and bound",
    _LONG_BB, INTERRUPTED, files=_P3_LONG, signal=Signal(_BB, signal.SIGINT, "group"), **_SIG, slow=True)
add("signal-sigterm-group-bb", "signal",
    "SIGTERM to the whole group (a container stop) during a branch and bound (its workers die too)",
    _LONG_BB, INTERRUPTED, files=_P3_LONG, signal=Signal(_BB, signal.SIGTERM, "group"), **_SIG, slow=True)
add("signal-sigterm-sim", "signal", "SIGTERM to certify during the simulation campaign",
    ["spec.yaml", "--out", "out"], INTERRUPTED, files=_ONE, signal=Signal(_SIM, signal.SIGTERM), **_SIG,
    slow=True)
add("signal-sigint-sim", "signal", "SIGINT to the process group during the simulation campaign",
    ["spec.yaml", "--out", "out"], INTERRUPTED, files=_ONE, signal=Signal(_SIM, signal.SIGINT, "group"),
    **_SIG)
add("signal-sigterm-group-sim", "signal", "SIGTERM to the whole group (a container stop) during the campaign",
    ["spec.yaml", "--out", "out"], INTERRUPTED, files=_ONE, signal=Signal(_SIM, signal.SIGTERM, "group"),
    **_SIG, slow=True)
add("signal-sigkill-bb", "signal",
    "SIGKILL of the parent during a long branch and bound: workers gone within 5 s",
    _LONG_BB, KILLED, files=_P3_LONG, signal=Signal(_BB, signal.SIGKILL), **_SIG, slow=True)
add("signal-sigkill-sim", "signal", "SIGKILL of the parent during the campaign: workers gone within 5 s",
    ["spec.yaml", "--out", "out"], KILLED, files=_ONE, signal=Signal(_SIM, signal.SIGKILL), **_SIG)


def by_id() -> dict[str, Case]:
    ids = [c.id for c in CASES]
    dup = {i for i in ids if ids.count(i) > 1}
    assert not dup, f"duplicate case ids: {sorted(dup)}"
    return {c.id: c for c in CASES}
