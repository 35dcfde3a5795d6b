"""The backend choice (scene.backend / clog trial --backend): cpu is the default and is recorded;
cuda where it cannot run (no extra, no device) is one line naming the option, exit 2, nothing
written."""
import os
import subprocess
import sys

import pytest

from campaign_helpers import TINY_LBM, clog_cmd, write_campaign
from clogcampaign.cli.solver import BACKENDS as CLI_BACKENDS
from clogcampaign.collect import fidelity_attrs
from clogcampaign.errors import CampaignError
from clogcampaign.spec import load_campaign
from solver import backend
from solver.errors import ParameterError
from solver.trial.run import Scene


def _env_without_simulator():
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.pop("NUMBA_ENABLE_CUDASIM", None)
    return env


def _device_here() -> bool:
    return subprocess.run([sys.executable, "-c", "import sys; from numba import cuda; "
                           "sys.exit(0 if cuda.is_available() else 1)"],
                          env=_env_without_simulator(), capture_output=True).returncode == 0


#: runs the CLI with numba_cuda made unimportable (a machine without the cuda extra)
_NO_EXTRA = r"""
import importlib.abc, sys
class _Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "numba_cuda" or name.startswith("numba_cuda."):
            raise ModuleNotFoundError(name)
        return None
sys.meta_path.insert(0, _Block())
import importlib.util
_find = importlib.util.find_spec
importlib.util.find_spec = lambda n, *a: None if n.split(".")[0] == "numba_cuda" else _find(n, *a)
from clogcampaign.cli import main
main()
"""


def test_cpu_is_the_default_and_the_dataset_records_the_backend(tmp_path):
    assert Scene().backend == "cpu" == backend.DEFAULT
    spec, _ = load_campaign(write_campaign(tmp_path, "tiny-lbm", text=TINY_LBM.format(trials=1)))
    assert spec.scene.backend == "cpu"
    assert fidelity_attrs(spec)["numerics_backend"] == "cpu"
    text = TINY_LBM.format(trials=1).replace("  fidelity: screening", "  fidelity: screening\n  backend: cuda")
    spec2, _ = load_campaign(write_campaign(tmp_path, "tiny-cuda", text=text))
    assert fidelity_attrs(spec2)["numerics_backend"] == "cuda"
    assert Scene(backend="cuda").as_dict()["backend"] == "cuda"   # the trial record's scene


def test_unknown_backend_is_refused_naming_the_key(tmp_path):
    with pytest.raises(ParameterError, match="^backend: must be one of cpu, cuda; got 'gpu'"):
        Scene(backend="gpu")
    text = TINY_LBM.format(trials=1).replace("  fidelity: screening", "  fidelity: screening\n  backend: gpu")
    with pytest.raises(CampaignError, match="scene.backend"):
        load_campaign(write_campaign(tmp_path, "bad", text=text))
    assert CLI_BACKENDS == backend.BACKENDS


def _check_refused(r, option, why, written):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"error: {option}: cuda: "), lines[0]
    assert why in lines[0], lines[0]
    assert r.stdout == ""
    for p in written:
        assert not p.exists(), p


@pytest.mark.skipif(_device_here(), reason="a CUDA device is present: cuda runs here")
def test_cuda_without_a_device_is_one_line_exit_2_nothing_written(tmp_path):
    f = write_campaign(tmp_path, "tiny-lbm", text=TINY_LBM.format(trials=1))
    out = tmp_path / "out.json"
    r = subprocess.run(clog_cmd("trial", str(f), "--backend", "cuda", "--json", str(out)), cwd=tmp_path,
                       capture_output=True, text=True, env=_env_without_simulator(), timeout=120)
    _check_refused(r, "--backend", "no usable CUDA device", [out])
    text = TINY_LBM.format(trials=1).replace("  fidelity: screening", "  fidelity: screening\n  backend: cuda")
    f2 = write_campaign(tmp_path, "tiny-cuda", text=text)
    r = subprocess.run(clog_cmd("run", str(f2), "--no-progress"), cwd=tmp_path, capture_output=True,
                       text=True, env=_env_without_simulator(), timeout=120)
    _check_refused(r, "scene.backend", "no usable CUDA device", [tmp_path / "runs"])


def test_cuda_without_the_extra_is_one_line_exit_2_nothing_written(tmp_path):
    f = write_campaign(tmp_path, "tiny-lbm", text=TINY_LBM.format(trials=1))
    out = tmp_path / "out.json"
    r = subprocess.run([sys.executable, "-c", _NO_EXTRA, "trial", str(f), "--backend", "cuda",
                        "--json", str(out)], cwd=tmp_path, capture_output=True, text=True,
                       env=_env_without_simulator(), timeout=120)
    _check_refused(r, "--backend", "needs the optional extra: pip install 'clogcampaign[cuda]'", [out])


@pytest.mark.parametrize("field,value", [("psm_weighting", "B1"), ("solid_operator", "sc3"),
                                         ("walls", "subgrid")])
def test_cuda_refuses_numerics_it_does_not_run_naming_the_field(field, value):
    """The device kernels run the paper's PSM (B2 + nebb) and halfway bounce-back only."""
    kw = {"fidelity": "custom", field: value}
    if field == "walls":
        kw.update(collision="bgk", tau=1.0)
    Scene(**kw)                                          # the CPU runs it
    with pytest.raises(ParameterError) as e:
        Scene(backend="cuda", **kw)
    assert e.value.field == field and "allowed there" in str(e.value)
