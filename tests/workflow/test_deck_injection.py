"""No string reaches a deck that could end its comment or quoted word there: every string field
of the config, the config's path and every command-line argument that reaches a deck is either
refused before anything is written, or spelled as a number. A `shell touch FILE` payload never
creates FILE."""

from dataclasses import replace

import pytest

from mbs.workflow.bed import box
from mbs.workflow import config, render

from mbs_cli import cli_in_process, QUICK, run_mbs

# what each payload would do in a LAMMPS deck if it got through
PAYLOADS = {
    "newline": "x\nshell touch {marker}\nprint hi",
    "carriage return": "x\rshell touch {marker}",
    "line separator": "x\u2028shell touch {marker}",
    "continuation": "x &",
    "triple quote": 'x """',
    "single quote": "x' shell touch {marker} '",
    "variable": "x ${{marker}}",
    "comment": "x # y",
}

STRING_KEYS = [f"{section}.{name}" for section, keys in config.SCHEMA.items()
               for name, key in keys.items() if key.kind is str]


def test_every_string_key_is_covered():
    # the config's string fields, so a new one is tried here automatically
    assert set(STRING_KEYS) >= {"bed.name", "bed.description", "contacts.mode", "flow.shelter"}


def _toml_string(text: str) -> str:
    return '"' + text.encode("unicode_escape").decode().replace('"', '\\"') + '"'


@pytest.mark.parametrize("key", STRING_KEYS)
@pytest.mark.parametrize("payload", list(PAYLOADS))
def test_config_string_refused_before_anything_runs(tmp_path, capsys, key, payload):
    marker = tmp_path / "INJECTED"
    value = PAYLOADS[payload].format(marker=marker)
    out = tmp_path / "pack"
    code, err = cli_in_process(capsys, "pack", QUICK, "--set", f"{key}={_toml_string(value)}", "-o", out)
    assert code == 2, err
    assert key in err
    assert not marker.exists()
    assert not (out / "in.pack").exists()


@pytest.mark.parametrize("payload", ["newline", "carriage return", "triple quote", "variable"])
def test_config_path_refused(tmp_path, capsys, payload):
    marker = tmp_path / "INJECTED"
    folder = tmp_path / PAYLOADS[payload].format(marker=marker).replace("/", "_")
    folder.mkdir()
    cfg = folder / "quick.toml"
    cfg.write_text(QUICK.read_text())
    for command in (["pack", cfg, "-o", tmp_path / "p"],
                    ["run", cfg, "--tau-star", "0.1", "-o", tmp_path / "r"],
                    ["sweep", cfg, "--tau-star", "0.1,0.2", "-o", tmp_path / "s"]):
        code, err = cli_in_process(capsys, *command)
        assert code == 2, err
        assert "config path" in err
    assert not marker.exists()
    assert not any((tmp_path / d).exists() for d in ("p", "r", "s"))


def test_installed_command_refuses_a_newline_path(tmp_path):
    """End to end: the `mbs` program, a folder whose name holds a LAMMPS command."""
    marker = tmp_path / "INJECTED"
    folder = tmp_path / f"cfg\nshell touch {marker.name}\n#"
    folder.mkdir()
    (folder / "quick.toml").write_text(QUICK.read_text())
    proc = run_mbs("run", folder / "quick.toml", "--tau-star", "0.1", "-o", "r", cwd=tmp_path,
                   check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert "config path" in proc.stderr
    assert not list(tmp_path.rglob(marker.name)) and not (tmp_path / "r").exists()


def test_the_renderer_itself_refuses(tmp_path):
    """A config changed after validation (library use) still cannot inject: the one rendering
    function checks every string of the context, the config path included."""
    bed = box.resolve(config.load(QUICK))
    stable = bed.config
    for engine_name in ("lammps", "liggghts"):
        bad = replace(bed, config=dict(stable, bed=dict(stable["bed"],
                                                        description="x\nshell touch F")))
        with pytest.raises(render.DeckTextError, match="bed.description"):
            render.render_pack(bad, "", engine_name)
        with pytest.raises(render.DeckTextError, match="bed.description"):
            render.render_run(bad, 0.1, "", engine_name)
        with pytest.raises(render.DeckTextError, match="config path"):
            render.render_run(bed, 0.1, "a\nshell touch F", engine_name)
        with pytest.raises(render.DeckTextError, match="flow.shelter"):
            render.render_run(replace(bed, config=dict(stable, flow=dict(
                stable["flow"], shelter="none\nshell x"))), 0.1, "", engine_name)


def test_shipped_text_passes():
    # the rule refuses syntax, not prose: '&' inside a description is fine
    assert render.deck_text("Gotoh, Harada & Sakai (2000): 5 classes", "k")
    for path in QUICK.parent.glob("*.toml"):
        render.check_deck_strings(config.load(path), "")


@pytest.mark.parametrize("tau", ["nan", "inf", "-inf", "1e400", "0.1\nshell"])
def test_tau_star_argument_is_a_finite_number(tmp_path, capsys, tau):
    """--tau-star reaches the deck only as a number; non-finite ones are refused up front."""
    marker = tmp_path / "INJECTED"
    code, err = cli_in_process(capsys, "run", QUICK, "--tau-star", tau.replace("shell", f"shell touch {marker}"),
                     "-o", tmp_path / "r")
    assert code == 2, err
    assert "--tau-star" in err
    assert not (tmp_path / "r").exists() and not marker.exists()


def test_every_template_branch_passes_the_rule():
    """The templates' own text passes the same rule in every branch (contact mode, surface and
    shelter rules, both engines), so the check never stops a good config after packing."""
    import itertools
    for mode, surface, shelter in itertools.product(config.CONTACT_MODES, config.SURFACE_RULES,
                                                    config.SHELTER_RULES):
        cfg = config.load(QUICK, [f'contacts.mode="{mode}"', f'flow.surface="{surface}"',
                                  f'flow.shelter="{shelter}"', 'contacts.dt_policy="shorten"'])
        bed = box.resolve(cfg)
        for engine_name in ("lammps", "liggghts"):
            assert "mbs_flow" in render.render_run(bed, 0.1, str(QUICK), engine_name)
            assert render.render_pack(bed, str(QUICK), engine_name)
