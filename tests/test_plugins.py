"""User plug-ins: a recipe's ``plugins:`` and ``$XMORPH_PLUGINS`` register terms, losses and formats."""

import pytest
import torch
from tensordict import TensorDict

from xmorph import plugins
from xmorph.errors import SpecError
from xmorph.motion import formats
from xmorph.retarget import losses as L
from xmorph.retarget.config import build_config
from xmorph.retarget.modules import RetargetNet
from xmorph.spec import load_task
from xmorph.spec.recipe import load_recipe
from xmorph.track import terms

PLUGIN = '''
import torch
from xmorph.motion.formats import register_importer
from xmorph.retarget.losses import retarget_loss
from xmorph.track.terms import reward


@reward
def plugin_level(env, sigma: float = 0.3):
    return torch.exp(-env.s.gravity_b[:, :2].square().sum(-1) / sigma**2)


@retarget_loss
def plugin_root_speed(loss, batch):
    n = loss.net.robot("target").num_joints
    return batch["target", "features"][..., n:n + 3].square().mean()


@register_importer("plugin_fmt", (".plug",))
def read(path, opts):
    return []
'''


@pytest.fixture
def registries(monkeypatch):
    """Restore every registry a plugin may write to, and the plugin bookkeeping, after the test."""
    monkeypatch.delenv(plugins.ENV, raising=False)
    tables = [terms.REWARDS, terms.OBSERVATIONS, terms.TERMINATIONS, L.EXTRA_LOSSES, formats.IMPORTERS,
              formats.EXPORTERS, plugins._LOADED]
    saved = [dict(t) for t in tables]
    yield
    for table, old in zip(tables, saved):
        table.clear()
        table.update(old)


def _recipe(tmp_path, plugin_text=PLUGIN, extra=""):
    (tmp_path / "ext").mkdir(exist_ok=True)
    (tmp_path / "ext" / "my_terms.py").write_text(plugin_text)
    path = tmp_path / "recipes" / "r.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text("name: r\nextends: go2_locomotion\nplugins: [../ext/my_terms.py]\n"
                    "track:\n  rewards:\n    plugin_level: {weight: 0.5, sigma: 0.2}\n"
                    "retarget:\n  loss:\n    extra: {plugin_root_speed: 2.0" + extra + "}\n")
    return path


def test_recipe_plugins_register_terms_losses_and_formats(tmp_path, registries):
    recipe = load_recipe(_recipe(tmp_path))
    assert [t.params for t in recipe.config("track").rewards if t.term == "plugin_level"] == [{"sigma": 0.2}]
    assert recipe.config("retarget").loss.extra == {"plugin_root_speed": 2.0}
    assert "plugin_fmt" in formats.IMPORTERS
    assert str((tmp_path / "ext" / "my_terms.py").resolve()) in plugins.loaded()
    # recorded for spawned workers, imported once per process
    assert str((tmp_path / "ext" / "my_terms.py").resolve()) in plugins.os.environ[plugins.ENV]
    assert plugins.load_env_plugins()[0] is plugins._LOADED[plugins.loaded()[0]]


def test_extra_loss_is_weighted_logged_and_in_the_total(tmp_path, registries):
    load_recipe(_recipe(tmp_path))
    task = load_task("go2_locomotion")
    cfg = build_config({"model": dict(token_dim=8, ff_dim=16, latent_dim=8, skeleton_dim=8, kernel_size=5,
                                      dis_hidden=8, dis_layers=2, dis_kernel_size=5),
                        "loss": {"extra": {"plugin_root_speed": 3.0}}}, task=task.name)
    torch.manual_seed(0)
    module = L.RetargetLoss(RetargetNet(task, cfg.model), cfg.loss, 30.0)
    td = TensorDict({("source", "features"): torch.randn(3, 16, 33), ("target", "features"): torch.randn(2, 16, 16)},
                    batch_size=[])
    out = module(td)
    assert module.loss_keys[-1] == "loss_plugin_root_speed" and out["loss_plugin_root_speed"] > 0
    builtin = sum(out[k] for k in L.LOSS_KEYS)
    assert torch.allclose(L.total_loss(out), builtin + out["loss_plugin_root_speed"])


def test_plugin_errors_name_the_file_and_the_key(tmp_path, registries):
    with pytest.raises(SpecError, match=r"plugins\[0\]: plugin .*my_terms.py failed to import: NameError: .* \(line 2\)"):
        load_recipe(_recipe(tmp_path, plugin_text="x = 1\nundefined_name\n"))
    with pytest.raises(SpecError, match=r"retarget.loss.extra.nope: unknown loss term"):
        load_recipe(_recipe(tmp_path, extra=", nope: 1.0"))
    with pytest.raises(SpecError, match=r"plugin file .*missing.py does not exist"):
        plugins.load_plugins(["missing.py"], tmp_path, "r.yaml")
    with pytest.raises(SpecError, match=r"plugin module 'no_such_module_xyz' failed to import"):
        plugins.load_plugins(["no_such_module_xyz"])


def test_env_var_plugins_are_imported_by_the_cli(tmp_path, registries, monkeypatch, capsys):
    from xmorph.cli import main

    (tmp_path / "fmt.py").write_text(PLUGIN)
    monkeypatch.setenv(plugins.ENV, str(tmp_path / "fmt.py"))
    with pytest.raises(SystemExit):
        main(["motion", "import", "--help"])
    assert "plugin_fmt" in capsys.readouterr().out  # a plugin format is a --format choice
    monkeypatch.setenv(plugins.ENV, str(tmp_path / "absent.py"))
    assert main(["spec", "info", "go2"]) == 1
    assert "absent.py does not exist" in capsys.readouterr().err.replace("\n", "")


def test_a_track_config_carries_its_plugins_to_envs_in_fresh_processes(tmp_path, registries):
    from xmorph.track.env import TrackingEnv

    cfg = load_recipe(_recipe(tmp_path), "smoke").config("track")
    assert cfg.plugins == plugins.loaded()
    for table in (terms.REWARDS, plugins._LOADED):  # as in a spawned worker or an `xmorph eval` process
        table.pop(next(k for k in table if "plugin_level" in k or "my_terms" in k))
    env = TrackingEnv(cfg, num_envs=2)
    assert "plugin_level" in terms.REWARDS
    td = env.rand_step(env.reset())
    assert torch.isfinite(td["next", "reward"]).all()
