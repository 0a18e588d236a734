"""The command line at the edges (issue 10 items 4, 5, 7, 10–13; issue 13 item 1).

Every hostile input is one parametrised id.  A rejected input must give exit 2
(bad input) or 1 (an unusable standard stream), exactly one line per problem on
stderr starting with ``error: ``, no control character in it, no traceback,
and nothing on stdout.  The stream and signal cases run real processes
(``python -m grasp2f``); they are started together by one fixture so that the
file stays fast, and each is still its own test id.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grasp2f.cli import ExitCode, app
from grasp2f.config import CONFIG_MAX_BYTES, CONFIG_MAX_DEPTH, CONFIG_MAX_INT
from grasp2f.errors import ConfigError, ConfigProblem, printable

ROOT = Path(__file__).resolve().parents[1]
CFG = str(ROOT / "configs" / "whalen1988.toml")
runner = CliRunner()
CONTROL = {chr(c) for c in range(0x20)} | {"\x7f"}


def run(*args, input=None):
    return runner.invoke(app, list(args), input=input)


def assert_one_error_line(r, code=ExitCode.BAD_INPUT, lines=1):
    """Exit ``code``, nothing on stdout, ``lines`` clean ``error: `` lines on stderr."""
    assert r.exit_code == code, (r.exit_code, r.stdout, r.stderr)
    assert r.stdout == ""
    err = r.stderr
    assert err.endswith("\n") and err.count("\n") == lines, err
    for line in err.splitlines():
        assert line.startswith("error: "), line
        assert not (set(line) & CONTROL), repr(line)
    assert "Traceback" not in err and "Usage:" not in err and "╭" not in err
    return err


# ---------------------------------------------------------------------------------------------------------------
# 10 and 12: option values and usage errors are one `error: --option: …` line, not typer's usage box

S = "grasp.squeeze=0:1:0.5"
OPTION_CASES = [
    ("chunk-0", ["sweep", CFG, "--set", S, "--chunk", "0"], "error: --chunk: must be ≥ 1 (got 0)"),
    ("grid-points-15", ["feasible", CFG, "--grid-points", "15"], "error: --grid-points: must be ≥ 16 (got 15)"),
    ("grid-points-float", ["feasible", CFG, "--grid-points", "1e3"],
     "error: --grid-points: '1e3' is not a whole number"),
    ("step-0", ["envelope", CFG, "--step", "0"], "error: --step: must be ≥ 0.01 (got 0)"),
    ("step-nan", ["envelope", CFG, "--step", "nan"], "error: --step: must be a finite number (got nan)"),
    ("step-too-big", ["envelope", CFG, "--step", "400"], "error: --step: must be ≤ 360 (got 400)"),
    ("dpi-19", ["plot", CFG, "grasp", "-o", "x.png", "--dpi", "19"], "error: --dpi: must be ≥ 20 (got 19)"),
    ("angle-abc", ["tolerance", CFG, "--angle", "abc"], "error: --angle: 'abc' is not a number"),
    ("squeeze-abc", ["feasible", CFG, "-s", "abc"], "error: --squeeze: 'abc' is not a number"),
    ("vary-typo", ["tolerance", CFG, "--vary", "alfa"],
     "error: --vary: 'alfa' is not one of alpha, force, moment, all (did you mean 'alpha'?)"),
    ("missing-output", ["plot", CFG, "grasp"], "error: --output: required option missing (see `grasp2f plot --help`)"),
    ("missing-set", ["sweep", CFG], "error: --set: required option missing (see `grasp2f sweep --help`)"),
    ("missing-config", ["feasible"],
     "error: no CONFIG given and no ./grasp2f.toml here (create one with grasp2f init)"),
    ("unknown-option", ["feasible", CFG, "--nope"],
     "error: --nope: no such option for `grasp2f feasible` (see `grasp2f feasible --help`)"),
    ("option-of-other-command", ["feasible", CFG, "--angle", "3"],
     "error: --angle: no such option for `grasp2f feasible` (did you mean --load-angle?)"),
    ("option-needs-value", ["tolerance", CFG, "--angle"], "error: --angle: needs a value"),
    ("flag-takes-no-value", ["feasible", CFG, "--json=3"], "error: --json: takes no value"),
    ("unknown-command", ["nocmd"], "error: 'nocmd': no such command (see `grasp2f --help`)"),
    ("command-typo", ["tolerence", CFG], "error: 'tolerence': no such command (did you mean 'tolerance'?)"),
    ("control-chars-in-option", ["feasible", CFG, "--no\x1b[31mpe"],
     "error: --no\\x1b[31mpe: no such option for `grasp2f feasible` (see `grasp2f feasible --help`)"),
    ("angle-and-angles", ["squeeze", CFG, "--angle", "30", "--angles", "10:20:1"],
     "error: --angle and --angles: give one of them (one grasp angle, or a sweep of angles)"),
    ("squeeze-max-without-adaptive", ["tolerance", CFG, "--squeeze-max", "2"],
     "error: --squeeze-max: only used with --adaptive (the bands at the fixed squeeze do not depend on it)"),
    ("set-step-inf", ["sweep", CFG, "--set", "grasp.angle_deg=1:2:inf"],
     "error: --set 'grasp.angle_deg=1:2:inf': STEP must be a finite number (got inf)"),
    ("set-step-tiny", ["sweep", CFG, "--set", "grasp.angle_deg=1:2:1e-300"],
     "error: --set 'grasp.angle_deg=1:2:1e-300': STEP 1e-300 gives 1e+300 values, at most 10000000 are allowed "
     "(use STEP ≥ 1e-07)"),
    ("set-step-0", ["sweep", CFG, "--set", "grasp.angle_deg=1:2:0"],
     "error: --set 'grasp.angle_deg=1:2:0': STEP must be > 0 (got 0)"),
    ("set-lo-above-hi", ["sweep", CFG, "--set", "grasp.angle_deg=2:1:1"],
     "error: --set 'grasp.angle_deg=2:1:1': LO must not exceed HI (got LO 2, HI 1)"),
    ("set-lo-nan", ["sweep", CFG, "--set", "grasp.angle_deg=nan:2:1"],
     "error: --set 'grasp.angle_deg=nan:2:1': LO must be a finite number (got nan)"),
    ("set-range-overflows", ["sweep", CFG, "--set", "grasp.angle_deg=-1e308:1e308:1"],
     "error: --set 'grasp.angle_deg=-1e308:1e308:1': HI − LO is larger than the largest float; narrow the range"),
    ("set-two-parts", ["sweep", CFG, "--set", "grasp.angle_deg=1:2"],
     "error: --set 'grasp.angle_deg=1:2': a range is LO:HI:STEP, e.g. grasp.angle_deg=0:1:0.25"),
    ("set-grid-too-large", [  # 990001 × 1001 = 990 991 001 points
     "sweep", CFG, "--set", "grasp.angle_deg=1:100:0.0001", "--set", "load.moment=0:1:0.001"],
     "error: --set: the grid has 9.91e+08 points (the product of the axes), at most 10000000 are allowed"),
    ("set-integer-400-digits", ["sweep", CFG, "--set", "object.radius=" + "9" * 400],
     "error: --set 'object.radius=" + "9" * 46 + "…': integer out of range: at most 2^53 = 9007199254740992 in "
     "magnitude; write larger values as floats, e.g. 1e20"),
    ("set-integer-2^53+1", ["sweep", CFG, "--set", f"object.radius=1,{2**53 + 1}"], "integer out of range"),
    ("grid-points-400-digits", ["feasible", CFG, "--grid-points", "9" * 400],
     "error: --grid-points: must be ≤ 1000000 (got " + "9" * 20 + "… (400 characters))"),
    ("chunk-too-large", ["sweep", CFG, "--set", S, "--chunk", "100000000"],
     "error: --chunk: must be ≤ 10000000 (got 100000000)"),
    ("empty-config-name", ["feasible", ""], "error: CONFIG: the file name is empty"),
    ("init-no-folder", ["init", "/nonexistent-grasp2f-dir/x.toml"],
     "error: /nonexistent-grasp2f-dir/x.toml: folder /nonexistent-grasp2f-dir does not exist"),
    ("init-parent-is-file", ["init", CFG + "/x.toml"], f"error: {CFG}/x.toml: {CFG} is not a folder"),
    ("alpha-inf", ["withstand", CFG, "--load-angle", "0:inf"],
     "error: --load-angle '0:inf': HI must be a finite number (got inf)"),
    ("force-word", ["withstand", CFG, "--force", "x:2"],
     "error: --force 'x:2': LO 'x' is not a number (decimal digits 0-9, e.g. 0.25)"),
    ("angles-tiny-step", ["squeeze", CFG, "--angles", "10:20:1e-300"],
     "error: --angles '10:20:1e-300': STEP 1e-300 gives 1e+301 values, at most 100000 are allowed "
     "(use STEP ≥ 0.0001)"),
    ("size-word", ["plot", CFG, "grasp", "-o", "x.png", "--size", "a"],
     "error: --size: expected W,H in inches, e.g. 10,5 (got 'a')"),
    ("size-nan", ["plot", CFG, "grasp", "-o", "x.png", "--size", "nan,5"],
     "error: --size: W and H must be between 0.5 and 100 inches (got 'nan,5')"),
    ("png-too-many-pixels", ["plot", CFG, "grasp", "-o", "x.png", "--size", "100,5", "--dpi", "1200"],
     "error: --size 100,5 at --dpi 1200 is 120000×6000 pixels; a PNG side must be under 65536 pixels"),
]


@pytest.mark.parametrize("args, line", [c[1:] for c in OPTION_CASES], ids=[c[0] for c in OPTION_CASES])
def test_option_errors_are_one_line(args, line):
    err = assert_one_error_line(run(*args))
    assert err == line + "\n" if line.startswith("error: ") else line in err


# ---------------------------------------------------------------------------------------------------------------
# 5 and 11: hostile config files

def _deep_array(n):
    return "[object]\nradius = " + "[" * n + "]" * n + "\n"


FILE_CASES = [
    # (id, file content, substring of the one error line)
    ("array-nested-1000", _deep_array(1000), f"nested more than {CONFIG_MAX_DEPTH} levels deep"),
    ("array-nested-100", _deep_array(100), f"object.radius[0][0][0][0]…: nested more than {CONFIG_MAX_DEPTH}"),
    ("array-nested-17", _deep_array(17), "nested more than"),
    ("inline-table-nested-1000", "x = " + "{a=" * 1000 + "1" + "}" * 1000 + "\n", "nested more than"),
    ("table-headers-1000-deep", "[" + ".".join(["a"] * 1000) + "]\nb = 1\n", "a.a.a.a.a.a…: nested more than"),
    ("integer-400-digits", "[object]\nradius = " + "9" * 400 + "\n",
     f"object.radius: integer out of range: at most 2^53 = {CONFIG_MAX_INT} in magnitude (got an integer of about "
     "10^400)"),
    ("integer-5000-digits", "[object]\nradius = " + "9" * 5000 + "\n", "integer out of range"),
    ("integer-2^53+1", f"[object]\nradius = {2**53 + 1}\n", f"(got {2**53 + 1})"),
    ("negative-integer-huge", "[load]\nmoment = -" + "1" * 30 + "\n", "load.moment: integer out of range"),
    ("over-size-cap", "# padding\n" * (CONFIG_MAX_BYTES // 10 + 1), "larger than 1 MiB"),
    ("key-with-escape", Path(CFG).read_text().replace("[limits]\n", '[limits]\n"fric\\u001b[31mtion" = 1\n'),
     'limits."fric\\u001b[31mtion": unknown key'),  # the key as TOML would write it
]
FILE_CASES = [(i, c.encode(), n) for i, c, n in FILE_CASES] + [
    ("utf16-bom", "\ufeff[object]".encode("utf-16-le"), "a UTF-16 byte-order mark (FF FE)"),
    ("utf16-be-bom", "\ufeff[object]".encode("utf-16-be"), "a UTF-16 byte-order mark (FE FF)"),
    ("latin1-bytes", b"[object]\nname = '\xe9'\n", "not UTF-8 text (byte 0xe9 at offset 17)"),
]


@pytest.mark.parametrize("content, needle", [c[1:] for c in FILE_CASES], ids=[c[0] for c in FILE_CASES])
def test_hostile_config_files(tmp_path, content, needle):
    f = tmp_path / "c.toml"
    f.write_bytes(content)
    err = assert_one_error_line(run("check", str(f)))
    assert err.startswith(f"error: {f}: ") and needle in err, err


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_unbounded_devices_are_capped(device):
    t = time.perf_counter()
    err = assert_one_error_line(run("check", device))
    assert err == f"error: {device}: larger than 1 MiB, the limit for a config file (is this the right file?)\n"
    assert time.perf_counter() - t < 2.0  # read at most 1 MiB + 1 byte, not until memory runs out


def test_stdin_is_capped_too():
    err = assert_one_error_line(run("check", "-", input=b"#" * (CONFIG_MAX_BYTES + 1)))
    assert err.startswith("error: <stdin>: larger than 1 MiB")


def test_exactly_the_cap_is_read(tmp_path):
    """A file of exactly CONFIG_MAX_BYTES is read (the cap is inclusive); one byte more is not."""
    text = Path(CFG).read_text()
    f = tmp_path / "c.toml"
    f.write_text(text + "#" * (CONFIG_MAX_BYTES - len(text.encode()) - 1) + "\n")
    assert f.stat().st_size == CONFIG_MAX_BYTES
    assert run("check", str(f)).exit_code == 0
    f.write_text(text + "#" * (CONFIG_MAX_BYTES - len(text.encode())) + "\n")
    assert_one_error_line(run("check", str(f)))


def test_utf8_bom_is_accepted(tmp_path):
    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + Path(CFG).read_bytes())
    r = run("check", str(f), "--json")
    assert r.exit_code == 0, r.stderr
    plain = json.loads(run("check", CFG, "--json").stdout)["config"]
    assert json.loads(r.stdout)["config"] == plain


def test_many_huge_integers_are_reported_one_line_each_up_to_20(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("[object]\n" + "".join(f"k{i} = {10**30}\n" for i in range(25)))
    err = assert_one_error_line(run("check", str(f)), lines=21)
    assert err.splitlines()[-1] == f"error: {f}: 5 more integers out of range"


NAMES = [("newline", "a\nb.toml", "a\\nb.toml"), ("escape", "a\x1b[2Jb.toml", "a\\x1b[2Jb.toml"),
         ("cr-tab", "a\r\tb.toml", "a\\r\\tb.toml"), ("bidi", "a\u202eb.toml", "a\\u202eb.toml"),
         ("not-utf8", os.fsdecode(b"a\xffb.toml"), "a\\xffb.toml")]


@pytest.mark.parametrize("name, shown", [n[1:] for n in NAMES], ids=[n[0] for n in NAMES])
def test_file_names_are_escaped_in_error_lines(tmp_path, name, shown):
    missing = run("check", str(tmp_path / name))
    assert assert_one_error_line(missing) == f"error: {tmp_path}/{shown}: no such file\n"
    bad = tmp_path / name
    bad.write_text(Path(CFG).read_text().replace("friction = 1.0", "friction = -0.5"))
    r = run("feasible", str(bad), str(bad), "--jsonl")  # a batch: one line per bad config
    line = f"error: {tmp_path}/{shown}: limits.friction: must be ≥ 0 (got -0.5)\n"
    assert assert_one_error_line(r, lines=2) == 2 * line


def test_printable_escapes_exactly_the_controls():
    # expected from the definition: C0, DEL, C1 as \xNN (\n \r \t named), separators and bidi as \uNNNN,
    # surrogate-escaped bytes as the byte; everything else (≥, λ′, backslash) untouched
    raw = "a\nb\x00\x1b\x7f\x85\u2028\u202e\udcff ≥ λ′ \\n"
    assert printable(raw) == "a\\nb\\x00\\x1b\\x7f\\x85\\u2028\\u202e\\xff ≥ λ′ \\n"
    assert ConfigError("x\ny", [ConfigProblem("f\x1b", "m\r")]).lines() == ["error: x\\ny: f\\x1b: m\\r"]


# ---------------------------------------------------------------------------------------------------------------
# 7: plot outputs that cannot be written are bad input, not internal errors; nothing is left behind

def _plot(out, *extra):
    return run("plot", CFG, "grasp", "-o", str(out), "--size", "2,2", "--dpi", "20", *extra)


def test_plot_output_is_a_folder(tmp_path):
    err = assert_one_error_line(_plot(tmp_path))
    assert err == f"error: --output: {tmp_path} is a folder; give a file name, e.g. {tmp_path}/grasp.png\n"


def test_plot_output_is_a_folder_with_image_suffix(tmp_path):
    d = tmp_path / "fig.png"
    d.mkdir()
    assert "is a folder" in assert_one_error_line(_plot(d))


def test_plot_parent_is_a_file(tmp_path):
    (tmp_path / "file").write_text("x")
    err = assert_one_error_line(_plot(tmp_path / "file" / "x.png"))
    assert err == f"error: --output: {tmp_path}/file is not a folder\n"


def test_plot_parent_missing(tmp_path):
    assert "does not exist" in assert_one_error_line(_plot(tmp_path / "no" / "x.png"))


def test_plot_into_proc():
    assert assert_one_error_line(_plot("/proc/x.png")).startswith("error: --output: /proc/x.png: cannot write: ")


def test_plot_unwritable_folder(tmp_path, monkeypatch):
    # the suite may run as root, for whom chmod 0500 does not stop a write; make the folder unwritable where
    # the check asks and the write happens, as a read-only mount would be
    import tempfile

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    err = assert_one_error_line(_plot(tmp_path / "x.png"))
    assert err == f"error: --output: {tmp_path}/x.png: cannot write: Permission denied\n"
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **k: Path(p) != tmp_path and real_access(p, mode, **k))
    assert assert_one_error_line(_plot(tmp_path / "x.png")) == f"error: --output: folder {tmp_path} is not writable\n"
    assert list(tmp_path.iterdir()) == []


def test_plot_bad_mathtext_title(tmp_path):
    err = assert_one_error_line(_plot(tmp_path / "x.png", "--title", "$\\foo$"))
    assert err.startswith("error: --title: matplotlib cannot typeset '$\\foo$': Unknown symbol: \\foo")
    assert list(tmp_path.iterdir()) == []  # the temporary image was removed


def test_plot_interrupted_leaves_no_file(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    def interrupted(self, *a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(Figure, "savefig", interrupted)
    r = _plot(tmp_path / "x.png")
    assert r.exit_code == ExitCode.INTERRUPTED and r.stderr == "interrupted\n" and r.stdout == ""
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------------------------------
# 13: concurrent writers of one file never collide

def test_concurrent_atomic_writes(tmp_path):
    from grasp2f.files import atomic_write_text as _atomic_write

    target = tmp_path / "grasp2f.toml"
    texts = [f"# writer {i}\n" + "x = 1\n" * (2000 + i) for i in range(36)]
    barrier, errors = threading.Barrier(36), []

    def writer(text):
        barrier.wait()
        try:
            for _ in range(5):
                _atomic_write(target, text)
        except Exception as exc:
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(t,)) for t in texts]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert target.read_text() in texts  # one writer's whole file, never a mix
    assert [p.name for p in tmp_path.iterdir()] == ["grasp2f.toml"]  # no temporary file left
    assert target.stat().st_mode & 0o777 == 0o666 & ~_umask()


def test_atomic_write_goes_through_symlinks_and_keeps_the_mode(tmp_path):
    """Writing a file that is a symlink replaces its target and keeps the link; an existing file keeps its mode."""
    from grasp2f.files import atomic_write_text

    real = tmp_path / "real" / "out.json"
    real.parent.mkdir()
    real.write_text("old")
    real.chmod(0o640)
    link = tmp_path / "out.json"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new" and real.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in real.parent.iterdir()) == ["out.json"]  # no temporary file left
    dangling = tmp_path / "later.json"
    dangling.symlink_to(tmp_path / "real" / "later.json")
    atomic_write_text(dangling, "made")
    assert dangling.is_symlink() and (tmp_path / "real" / "later.json").read_text() == "made"
    # through the command line: `init --force` onto a linked config rewrites the target
    from typer.testing import CliRunner

    r = CliRunner().invoke(app, ["init", str(link), "--force"])
    assert r.exit_code == 0 and link.is_symlink() and "[object]" in real.read_text()


def _umask():
    m = os.umask(0)
    os.umask(m)
    return m


def test_init_folder_and_unwritable(tmp_path, monkeypatch):
    assert assert_one_error_line(run("init", str(tmp_path))).endswith("is a folder; give a file name, e.g. "
                                                                      f"{tmp_path}/grasp2f.toml\n")
    import tempfile

    def full(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(tempfile, "mkstemp", full)
    err = assert_one_error_line(run("init", str(tmp_path / "g.toml")))
    assert err == f"error: {tmp_path}/g.toml: cannot write: No space left on device\n"


# ---------------------------------------------------------------------------------------------------------------
# 4 and issue 13.1: real processes for full, closed and broken streams, Ctrl-C, and stderr warnings

STREAM_COMMANDS = {
    "help": ["--help"], "cmd-help": ["feasible", "--help"], "version": ["--version"], "schema": ["schema"],
    "check": ["check", CFG], "feasible": ["feasible", CFG], "jsonl": ["evaluate", CFG, CFG, "--jsonl"],
    "json": ["tolerance", CFG, "--json"], "sweep": ["sweep", CFG, "--set", "grasp.squeeze=0:3:0.25"],
    "squeeze": ["squeeze", CFG, "--angles", "60:170:10"], "envelope": ["envelope", CFG], "evaluate": ["evaluate", CFG],
    "withstand": ["withstand", CFG, "--load-angle", "170:190", "--json"],
    "motion-jsonl": ["motion", str(ROOT / "configs" / "can_si.toml"), str(ROOT / "configs" / "pick_place.csv"),
                     "--jsonl"],
}  # (optimize and report take seconds; checked by hand: same one line, exit 1)


def _full():
    return open("/dev/full", "w", encoding="utf-8")


def _broken_pipe():
    r, w = os.pipe()
    os.close(r)  # the reader is gone before the first byte: every write is EPIPE
    return os.fdopen(w, "w", encoding="utf-8")


STREAMS = {  # mode: (stdout, exit code, stderr)
    "dev-full": (_full, 1, "error: cannot write output: No space left on device\n"),
    "closed-stdout": (lambda: None, 1, "error: cannot write output: stdout is closed\n"),
    # documented choice (cli._output_failed, README): the reader left, nothing failed → exit 0, no message
    "broken-pipe": (_broken_pipe, 0, ""),
}


@pytest.mark.parametrize("args", list(STREAM_COMMANDS.values()), ids=list(STREAM_COMMANDS))
@pytest.mark.parametrize("mode", list(STREAMS))
def test_unwritable_stdout(mode, args, capsys):
    """Every command, help and version included, on a full, closed or broken stdout (in this process)."""
    make, code, message = STREAMS[mode]
    stream, saved = make(), sys.stdout
    sys.stdout = stream
    try:
        rc = app(args, standalone_mode=False)
    finally:
        sys.stdout = saved
        if stream is not None:
            stream.close()  # after a failure fd points at /dev/null: the pending bytes flush without error
    err = capsys.readouterr().err
    assert (rc, err) == (code, message)


PY = [sys.executable, "-m", "grasp2f"]
REAL = {  # the same in real processes: the interpreter's own exit-time flush, fds closed by the shell
    "dev-full-help": (["--help"], "> /dev/full", 1, "error: cannot write output: No space left on device\n"),
    "dev-full-feasible": (["feasible", CFG], "> /dev/full", 1, "error: cannot write output: No space left on device\n"),
    "closed-stdout-json": (["tolerance", CFG, "--json"], ">&-", 1, "error: cannot write output: stdout is closed\n"),
    "closed-stdin": (["check", "-"], "<&-", 1, "error: cannot read the config from stdin: stdin is closed\n"),
}


@pytest.fixture(scope="module")
def procs():
    """Start the real-process cases at once; results by id."""
    started = {}
    for key, (args, redir, _, _) in REAL.items():
        started[key] = subprocess.Popen(["sh", "-c", f'exec "$@" {redir}', "sh", *PY, *args],
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    return {key: (p.wait(timeout=60), p.communicate()[1].decode()) for key, p in started.items()}


@pytest.mark.parametrize("key", list(REAL))
def test_real_process_streams(procs, key):
    assert procs[key] == REAL[key][2:]


ANGLE_RANGE = "must be a grasp angle θ in [1e-09, 180 − 1e-09] degrees: the model is singular at 0° and 180°"
WARN_FREE = {  # hostile option values: an answer (exit 0, empty stderr) or one error line (exit 2), never a warning
    # at the edge of the valid range: answers
    "tiny-angle": (["evaluate", CFG, "--angle", "1e-9"], 0, ""),
    "near-180": (["tolerance", CFG, "--angle", "179.999999999"], 0, ""),
    "huge-load-angle": (["tolerance", CFG, "--load-angle", "1e308"], 0, ""),
    "huge-moment": (["tolerance", CFG, "--moment", "1e300"], 0, ""),
    "tiny-moment": (["evaluate", CFG, "--moment", "1e-300"], 0, ""),
    "huge-force": (["evaluate", CFG, "--force", "1e308"], 0, ""),
    "tiny-squeeze-angle": (["squeeze", CFG, "--angle", "1e-9"], 0, ""),
    "huge-force-box": (["withstand", CFG, "--force", "0:1e308"], 0, ""),
    "huge-envelope-squeeze": (["envelope", CFG, "--squeeze", "1e300"], 0, ""),
    "huge-feasible-squeeze": (["feasible", CFG, "-s", "1e300"], 0, ""),
    "huge-negative-moment": (["evaluate", CFG, "--moment", "-1e300"], 0, ""),
    "huge-squeeze": (["evaluate", CFG, "--squeeze", "1e300"], 0, ""),
    # just outside it: bad input, one line naming the option
    "angle-1e-300": (["evaluate", CFG, "--angle", "1e-300"], 2,
                     f"error: --angle (grasp.angle_deg): {ANGLE_RANGE} (got 1e-300)\n"),
    "angle-past-180-1e-9": (["tolerance", CFG, "--angle", "179.999999999999"], 2,
                            f"error: --angle (grasp.angle_deg): {ANGLE_RANGE} (got 179.999999999999)\n"),
    "squeeze-angle-1e-300": (["squeeze", CFG, "--angle", "1e-300"], 2,
                             f"error: --angle (grasp.angle_deg): {ANGLE_RANGE} (got 1e-300)\n"),
    "moment-1e308": (["tolerance", CFG, "--moment", "1e308"], 2,
                     "error: --moment (load.moment): 1e+308 normalises to M* = M/(r F_nom) = 1e+308: out of range "
                     "(at most 1e+300 and not 0)\n"),
    "moment-minus-1e308": (["evaluate", CFG, "--moment", "-1e308"], 2,
                           "error: --moment (load.moment): -1e+308 normalises to M* = M/(r F_nom) = -1e+308: out of "
                           "range (at most 1e+300 and not 0)\n"),
    "feasible-squeeze-1e308": (["feasible", CFG, "-s", "1e308"], 2,
                               "error: --squeeze (feasible.squeeze): 1e+308 normalises to λ' = λ/F_nom = 1e+308: out "
                               "of range (at most 1e+300 and not 0)\n"),
    "squeeze-1e308": (["evaluate", CFG, "--squeeze", "1e308"], 2,
                      "error: --squeeze (grasp.squeeze): 1e+308 normalises to λ' = λ/F_nom = 1e+308: out of range "
                      "(at most 1e+300 and not 0)\n"),
}


@pytest.mark.parametrize("args, code, stderr", list(WARN_FREE.values()), ids=list(WARN_FREE))
def test_no_warning_reaches_stderr(args, code, stderr):
    import warnings

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        r = run(*args, "--json")
    assert [str(w.message) for w in seen] == []
    assert (r.exit_code, r.stderr) == (code, stderr)
    assert r.exception is None or isinstance(r.exception, SystemExit)
    if code == 0:
        assert json.loads(r.stdout)["schema"] == f"grasp2f.{args[0]}/1"
    else:
        assert r.stdout == ""


def test_head_one_of_a_sweep():
    """The issue's own pipeline: `grasp2f sweep … | head -1` gives one record, no message, exit 0."""
    p = subprocess.Popen([*PY, "sweep", CFG, "--set", "grasp.squeeze=0:3:0.25", "--command", "tolerance"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = p.stdout.readline()
    p.stdout.close()
    err = p.stderr.read()
    assert p.wait(timeout=30) == 0 and err == b""
    assert json.loads(first)["schema"] == "grasp2f.sweep/1"


def _sigint_as_a_terminal_sends_it():
    """Run in the child before exec: SIGINT at its default disposition and unblocked.

    An ignored signal stays ignored through exec, and a shell starts a background job (`pytest … &`,
    `trap "" INT`) with SIGINT ignored; Python then installs no KeyboardInterrupt handler and the child
    would never stop.  A user's grasp2f, started from a terminal, gets SIGINT at its default."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


class _Deadline:
    """Kill the child after ``seconds``: every read of its pipes then ends at EOF and the test fails, never hangs."""

    def __init__(self, p, seconds):
        self.p, self.seconds, self.fired = p, seconds, False
        self.timer = threading.Timer(seconds, self._kill)
        self.timer.daemon = True

    def _kill(self):
        self.fired = True
        self.p.kill()

    def __enter__(self):
        self.timer.start()
        return self

    def __exit__(self, *exc):
        self.timer.cancel()
        if self.p.poll() is None:
            self.p.kill()
        self.p.wait()
        for f in (self.p.stdout, self.p.stderr):
            if f is not None:
                f.close()
        assert not self.fired, f"the child did not end within {self.seconds} s (killed)"


def test_ctrl_c_during_a_sweep():
    """SIGINT after the output started: exit 130, one line, no traceback, only whole JSON lines on stdout."""
    p = subprocess.Popen([*PY, "sweep", CFG, "--set", "grasp.angle_deg=1:179:0.0001", "--set", "grasp.squeeze=0:2:0.5",
                          "--chunk", "1000"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         preexec_fn=_sigint_as_a_terminal_sends_it)
    with _Deadline(p, 30):
        first = p.stdout.readline()
        assert json.loads(first)["schema"] == "grasp2f.sweep/1"
        p.send_signal(signal.SIGINT)
        rest = p.stdout.read()  # through the same buffered reader as `first` (communicate() would skip its buffer)
        err = p.stderr.read()
        code = p.wait(timeout=30)
    assert code == ExitCode.INTERRUPTED == 130
    assert err == b"interrupted\n"
    out = first + rest
    assert out.endswith(b"\n")  # whole lines only
    assert all(json.loads(line)["command"] == "evaluate" for line in out.splitlines())


@pytest.mark.parametrize("delay", [0.25, 0.5], ids=lambda d: f"{d}s")
def test_ctrl_c_while_starting_up_is_one_line_and_130(delay):
    """A Ctrl-C while the command line is still being imported ends like one during a run.

    (Within the interpreter's own start-up, ~15 ms idle and more under load, a SIGINT ends the
    process by the signal, as for any program — the shell reports 130 too.)"""
    p = subprocess.Popen([*PY, "sweep", CFG, "--set", "grasp.angle_deg=1:179:0.0001"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=_sigint_as_a_terminal_sends_it)
    with _Deadline(p, 30):
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
    if p.returncode == -signal.SIGINT:  # inside the interpreter's own start-up or shutdown: the signal's default
        assert err in (b"", b"interrupted\n")  # action, as for any program (the shell says 130); never a traceback
        return
    assert p.returncode == 130
    assert "Traceback" not in err.decode() and err.decode().strip() == "interrupted"


def test_atomic_write_into_a_fifo_or_a_link_loop_is_what_open_would_do(tmp_path):
    """A target that is not a regular file is written in place (never replaced); a loop of links is an OSError."""
    import errno

    from grasp2f.errors import ModelError
    from grasp2f.files import atomic_write_text, check_output_path

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "out.html"
    link.symlink_to(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    atomic_write_text(link, "through the pipe")
    reader.join(timeout=10)
    assert got == ["through the pipe"] and stat.S_ISFIFO(os.stat(fifo).st_mode) and link.is_symlink()
    loop = tmp_path / "loop.html"
    loop.symlink_to(loop)
    with pytest.raises(OSError) as exc:
        atomic_write_text(loop, "x")
    assert exc.value.errno == errno.ELOOP and loop.is_symlink()
    with pytest.raises(ModelError, match="does not exist"):  # "x.html/" names a folder
        check_output_path(str(tmp_path / "x.html") + "/", "-o", "report.html")


def test_a_key_given_twice_names_the_key_and_its_first_line(tmp_path):
    f = tmp_path / "twice.toml"
    f.write_text("[object]\nradius = 0.5\n[hand]\nfinger1 = [1, 1]\nfinger1 = [1, 1, 0.5]\n[limits]\nfriction = 1\n")
    r = CliRunner().invoke(app, ["check", str(f)])
    assert r.exit_code == 2 and r.stdout == ""
    assert "`finger1` is given twice in [hand] (first on line 4); keep one of them" in r.stderr
