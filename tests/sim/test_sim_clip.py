"""The side-by-side clip: its settings, and a short one decoded."""

import math

import numpy as np
import pytest

from hexocp.exceptions import InvalidInputError
from hexocp.sim.clip import CLIP_FPS, SEPARATOR, ClipSpec, make_clip


def test_clip_spec_checks_its_values():
    ClipSpec()
    with pytest.raises(InvalidInputError, match=r"must be 2 to 4 of"):
        ClipSpec(schemes=("WT",))
    with pytest.raises(InvalidInputError, match=r"must be 2 to 4 of"):
        ClipSpec(schemes=("WO", "WX"))
    with pytest.raises(InvalidInputError, match="clip speed=4 must divide 30"):
        ClipSpec(speed=4)
    with pytest.raises(InvalidInputError, match="width=641 px must be even"):
        ClipSpec(width=641)


@pytest.mark.slow
def test_a_short_clip_puts_the_runs_side_by_side(tmp_path):
    pytest.importorskip("mujoco")
    import imageio.v2 as imageio

    clip = ClipSpec(schemes=("WO", "WT"), duration=2.2, speed=3, width=160, height=90, quality=8)
    out = make_clip(clip, tmp_path / "clip.mp4", poster=tmp_path / "poster.png", processes=1)
    reader = imageio.get_reader(str(tmp_path / "clip.mp4"))
    frames = [f for f in reader]
    assert reader.get_meta_data()["fps"] == CLIP_FPS
    reader.close()
    assert out["frames"] == len(frames) == math.ceil(2.2 * CLIP_FPS / 3)  # 10 frames per simulated second
    assert frames[0].shape == (90, 2 * 160 + SEPARATOR, 3)
    poster = imageio.imread(tmp_path / "poster.png")
    assert poster.shape == frames[0].shape
    assert np.all(poster[:, 160 : 160 + SEPARATOR] == 255)  # the white bar between the panels
    assert 2.0 <= out["poster_time_s"] <= 2.2  # WO's worst moment after the 2 s settle time
    assert set(out["schemes"]) == {"WO", "WT"} and all(m["video_frames"] == 22 for m in out["schemes"].values())
