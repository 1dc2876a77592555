"""``python -m models``: its help lists every command, and ``plate`` without the [fe]
extra stops before computing anything."""

import pytest

import models.plant.plate_fe.cli as offline
from models.__main__ import COMMANDS, main


def test_help_lists_every_command_with_its_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "{all,fig11,draw,plate}" in out
    for name, line in COMMANDS.items():
        assert f"  {name:7s} {line}" in out


def test_plate_without_the_fe_extra_says_so_before_computing(monkeypatch, capsys):
    def must_not_run(*args, **kwargs):
        raise AssertionError("computed before checking for the [fe] extra")

    monkeypatch.setattr(offline, "_has_mesher", lambda: False)
    monkeypatch.setattr(offline, "reduce_plate", must_not_run)
    monkeypatch.setattr(offline, "load_design", must_not_run)
    assert main(["plate"]) == 2
    err = capsys.readouterr().err
    assert "needs the [fe] extra" in err and 'pip install -e ".[fe]"' in err
    assert "--no-draw" in err
