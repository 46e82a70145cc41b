"""The learned floor's training command end to end on a tiny configuration (slow; needs torch)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest

ROOT = Path(__file__).resolve().parents[2]
TRAINING = ROOT / "training" / "floor"


def _torch_python() -> str:
    if importlib.util.find_spec("torch") is not None:
        return sys.executable
    train_venv = ROOT / ".venv-train" / "bin" / "python"
    if train_venv.exists():
        return str(train_venv)
    pytest.skip("torch is absent: `make floor-model` builds .venv-train with it")


@pytest.mark.slow
def test_tiny_training_run_renders_trains_and_exports_a_model_that_runs(tmp_path: Path) -> None:
    python, data, model = _torch_python(), tmp_path / "data", tmp_path / "floor.onnx"
    for split, count in (("train", 16), ("val", 8)):
        subprocess.run([python, TRAINING / "make_data.py", "--split", split, "--count", str(count), "-o", data,
                        "--jobs", "1"], check=True, timeout=300)  # fmt: skip
    subprocess.run([python, "-W", "ignore", TRAINING / "train.py", "--data", data, "--epochs", "1", "--batch", "8",
                    "--threads", "1", "-o", model], check=True, timeout=600)  # fmt: skip
    record = json.loads(model.with_suffix(".json").read_text())
    assert record["train_samples"] == 16 and len(record["curve"]) == 1
    assert 0.0 <= record["best_val_mean_iou"] <= 1.0
    session = ort.InferenceSession(model.read_bytes(), providers=["CPUExecutionProvider"])
    shape = session.get_inputs()[0].shape
    out = session.run(None, {session.get_inputs()[0].name: np.zeros(shape, np.float32)})[0]
    assert out.shape == (1, 1, shape[2], shape[3])
