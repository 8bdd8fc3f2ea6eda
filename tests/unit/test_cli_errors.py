"""Which exceptions `poet` turns into one line with exit status 2, and that the others keep their traceback."""

import argparse
import importlib

import pytest

import poet.cli
from envs.errors import EnvSettingsError
from terrains import EncodingError, validate_encoding


def test_every_input_error_names_an_exception_class():
    for module, name in poet.cli.INPUT_ERRORS:
        cls = getattr(importlib.import_module(module), name)
        assert isinstance(cls, type) and issubclass(cls, Exception), (module, name)


def _main_raising(monkeypatch, error):
    def handler(args):
        raise error

    parser = argparse.ArgumentParser()
    parser.set_defaults(handler=handler)
    monkeypatch.setattr(poet.cli, "build_parser", lambda: parser)
    return poet.cli.main([])


def test_an_input_error_is_one_line_and_exit_2(monkeypatch, capsys):
    with pytest.raises(EncodingError) as caught:
        validate_encoding([0.5] * 7)
    assert _main_raising(monkeypatch, caught.value) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("poet: error: terrain encoding must have 8 values")
    assert _main_raising(monkeypatch, EnvSettingsError("push_force and push_time go together")) == 2


@pytest.mark.parametrize("error", [ValueError("a bug"), KeyError("a bug"), ZeroDivisionError()])
def test_any_other_exception_keeps_its_traceback(monkeypatch, error):
    with pytest.raises(type(error)):
        _main_raising(monkeypatch, error)
