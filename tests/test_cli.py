"""Tests of ogahc_nx.cli: user errors in one line (exit 2), bugs with their traceback (exit 1)."""
import subprocess
import sys

import networkx as nx
import pytest

import ogahc_nx as ox
from ogahc_nx import cli, errors, persistence
from ogahc_nx.analysis import pipeline

from cli_helpers import run_cli


@pytest.mark.parametrize("argv, message", [
    (["analyse", "{missing}", "--out", "{out}"], "no such file"),
    (["analyse", "{log}", "--state", "x", "--out", "{out}"], "'x'"),
    (["analyse", "{log}", "--psi", "nan", "--out", "{out}"], "NaN"),
    (["analyse", "{log}", "--psi", "abc", "--out", "{out}"], "--psi"),
    (["analyse", "{log}", "--psi", "-0.1", "--n-clusters", "3", "--out", "{out}"], "exactly one of psi"),
    (["analyse", "--env", "NoSuchEnv-v0", "--steps", "10", "--out", "{out}"], "NoSuchEnv"),
    (["analyse", "--out", "{out}"], "PATH or --env"),
    (["analyse", "{log}", "--env", "FrozenLake-v1", "--out", "{out}"], "PATH or --env"),
    (["analyse", "{log}"], "--out"),
    (["analyse", "{log}", "--online-every", "0", "--out", "{out}"], "--online-every"),
    (["analyse", "{log}", "--n-clusters", "2", "--online-every", "5", "--out", "{out}"],
     "--n-clusters cannot be used with --online-every"),
    (["analyse", "{log}", "--out", "{file}"], "not a directory"),
    (["demo", "--psi", "x"], "--psi"),
])
def test_user_errors(tmp_path, capsys, argv, message):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,l,0\n")
    (tmp_path / "file").write_text("")
    subst = {"{missing}": str(tmp_path / "missing.csv"), "{log}": str(log),
             "{out}": str(tmp_path / "out"), "{file}": str(tmp_path / "file")}
    code, stdout, err = run_cli([subst.get(a, a) for a in argv], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_user_error_from_the_console_script(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "ogahc_nx.cli", "analyse", str(tmp_path / "missing.csv"),
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "missing.csv" in proc.stderr


def tiny_log(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,r,2\n2,l,1\n1,l,0\n")
    return str(log)


@pytest.mark.parametrize("bug", [ValueError, TypeError, KeyError, nx.NetworkXError])
def test_a_library_bug_shows_its_traceback_and_asks_for_a_report(tmp_path, capsys, monkeypatch,
                                                                  bug):
    # ValueError and TypeError inside the library are bugs too, not bad input.
    def broken(*args, **kwargs):
        raise bug("injected bug")

    monkeypatch.setattr(pipeline, "boundaries_of", broken)
    out = tmp_path / "out"
    code, _, err = run_cli(["analyse", tiny_log(tmp_path), "--no-plot", "--out", str(out)],
                           capsys)
    assert code == 1
    assert "Traceback (most recent call last)" in err and "injected bug" in err
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"ogahc-nx analyse: internal error ({bug.__name__})")
    assert "bug in ogahc_nx" in last and "please report it" in last
    assert not out.exists()


def test_a_bad_file_is_one_line_exit_2(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,r\n")
    code, stdout, err = run_cli(["analyse", str(log), "--out", str(tmp_path / "out")], capsys)
    assert code == 2 and stdout == ""
    assert err.splitlines() == [
        f"ogahc-nx analyse: error: {log}, line 3: ragged row: 2 fields where the header has 3"
    ]


def test_traceback_option_shows_the_traceback_of_a_user_error(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("state,action,next_state\n0,r,1\n1,r\n")
    argv = ["analyse", str(log), "--out", str(tmp_path / "out")]
    code, _, err = run_cli(["--traceback"] + argv, capsys)
    assert code == 2
    assert "Traceback (most recent call last)" in err and "TransitionFileError" in err
    assert err.strip().splitlines()[-1].startswith("ogahc-nx analyse: error: ")
    assert "please report" not in err


def test_a_missing_extra_is_one_line_naming_it(tmp_path, capsys, monkeypatch):
    path = tmp_path / "log.parquet"
    path.write_bytes(b"PAR1")
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    code, _, err = run_cli(["analyse", str(path), "--out", str(tmp_path / "out")], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "pip install 'ogahc_nx[io]'" in err


def test_an_unrelated_import_error_is_a_bug(tmp_path, capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise ImportError("cannot import name 'nothing'")

    monkeypatch.setattr(pipeline, "boundaries_of", broken)
    code, _, err = run_cli(["analyse", tiny_log(tmp_path), "--no-plot", "--out",
                            str(tmp_path / "out")], capsys)
    assert code == 1 and "Traceback" in err


def test_keyboard_interrupt_exits_130(tmp_path, capsys, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "boundaries_of", interrupted)
    code, _, err = run_cli(["analyse", tiny_log(tmp_path), "--no-plot", "--out",
                            str(tmp_path / "out")], capsys)
    assert code == 130 and err == "ogahc-nx: interrupted\n"


def test_a_missing_subcommand_module_fails_loudly(monkeypatch):
    monkeypatch.setitem(cli.COMMANDS, "nosuch", "no_such_command_module")
    with pytest.raises(ModuleNotFoundError, match="no_such_command_module"):
        cli.build_parser()


def test_user_error_types():
    for err in (ox.TransitionFileError, ox.StateFileError, ox.ParameterError):
        assert issubclass(err, ox.InputError) and issubclass(err, ValueError)
    assert issubclass(ox.ParameterError, TypeError)
    assert ox.StateFileError is persistence.StateFileError is errors.StateFileError
    assert ox.io.TransitionFileError is errors.TransitionFileError
    assert not hasattr(cli, "UserError")
    assert cli.is_user_error(ox.StateFileError("state.json: checksum mismatch"))
    assert cli.is_user_error(FileNotFoundError(2, "no such file", "x.csv"))
    assert not cli.is_user_error(ValueError("bug"))
    assert not cli.is_user_error(nx.NetworkXError("bug"))


@pytest.mark.parametrize("value", ["-1", "inf"])
def test_rho_is_checked_once_and_its_error_names_the_option(tmp_path, capsys, value):
    log = tmp_path / "t.csv"
    log.write_text("state,action,next_state\n0,0,1\n1,0,0\n")
    code, _, err = run_cli(["analyse", str(log), f"--rho={value}", "--no-plot", "--out",
                            str(tmp_path / "o")], capsys)
    assert code == 2 and err.count("\n") == 1, err
    assert f"error: --rho must be a finite number >= 0, got {float(value)!r}" in err
    assert not (tmp_path / "o").exists()
