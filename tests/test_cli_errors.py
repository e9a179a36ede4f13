def test_a_bug_is_one_line_and_its_traceback_comes_with_debug(monkeypatch, capsys):
    """An error no check foresaw (a bug) is one line and a hint, exit 1; --debug or DAK_DEBUG=1 adds its traceback."""
    import dak.workflows.shaping
    from dak import cli

    def broken(*args, **kwargs):
        raise RuntimeError("something no check foresaw")

    monkeypatch.setattr(dak.workflows.shaping, "shape_from_file", broken)
    monkeypatch.delenv("DAK_DEBUG", raising=False)
    assert cli.main(["shape", "m.json", "--pressure", "0.5"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("dak shape: error: RuntimeError: something no check foresaw\n") and "Traceback" not in err
    assert "DAK_DEBUG=1" in err
    assert cli.main(["--debug", "shape", "m.json", "--pressure", "0.5"]) == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err
    monkeypatch.setenv("DAK_DEBUG", "1")
    assert cli.main(["shape", "m.json", "--pressure", "0.5"]) == 1
    assert "in broken" in capsys.readouterr().err
