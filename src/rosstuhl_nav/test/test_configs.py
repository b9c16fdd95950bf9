"""The shipped pipeline configurations build and localize a synthetic re-drive correctly."""
import glob
import math
import os

import numpy as np
import pytest
import yaml

from rosstuhl_nav import image_aligner, synthetic
from rosstuhl_nav.image_aligner import SyntheticMemory
from omnicam.pipeline import PipelineError
from rosstuhl_nav.preprocessing import make_preprocessor

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")
ROUTE = synthetic.route([(0, 0), (5, 0), (8, 3)], step=0.5)
WORLD = synthetic.World(11, avoid=synthetic.route([(0, 0), (5, 0), (8, 3)], step=0.2)[:, :2])


def info():
    from omnicam.msg import OmniCameraInfo
    return OmniCameraInfo(**synthetic.omni_model())


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(CONFIG, "pipeline_*.yaml"))),
                         ids=os.path.basename)
def test_config_localizes_a_redrive(path):
    with open(path) as f:
        config = yaml.safe_load(f)
    pre = make_preprocessor(config["pipeline"])
    images = np.stack([pre(WORLD.omni_image(*p), info()) for p in ROUTE])
    memory = SyntheticMemory(images, np.arange(len(ROUTE), dtype=np.int64), np.zeros(len(ROUTE), bool))
    al = image_aligner.ImageAligner(pre, idf=config["idf"])
    al.load(memory)
    al.set_window(0, -1)
    hits = 0
    for k in range(len(ROUTE) - 1):
        x, y = (ROUTE[k][:2] + ROUTE[k + 1][:2]) / 2         # between two snapshots, yawed 15 deg
        yaw = ROUTE[k][2] + math.radians(15)
        idx, headings, idfs, *_ = al.align(WORLD.omni_image(x, y - 0.1, yaw), info())
        best = int(np.argmin(idfs))
        hits += idx[best] in (k, k + 1)
        expected = ROUTE[idx[best]][2] - yaw                   # turn by this to face like the snapshot
        assert abs(headings[best] - expected) < math.radians(8)
    assert hits >= len(ROUTE) - 2, f"{hits} of {len(ROUTE) - 1} views localized"


def test_bad_pipelines_are_refused_with_the_element_named():
    with pytest.raises(PipelineError, match="Unwarp"):
        make_preprocessor([{"Unwarp": None}])
    with pytest.raises(PipelineError, match="list"):
        make_preprocessor({"Unwrap": None})
    assert make_preprocessor([])(np.zeros((3, 4, 3), np.uint8), None).shape == (3, 4)
