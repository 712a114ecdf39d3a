"""FRF points fitted from Python give the CLI's `swayid fit --frf` report
value for value (the same core call), from a path or from text."""

import json
import subprocess

import pytest

import swayid

CSV = """f_hz,gain,phase_deg,coherence
0.05,1.824,25.9,0.95
0.15,2.379,-6.2,0.92
0.25,2.487,-26.7,0.89
0.35,2.474,-46.1,0.86
0.45,2.334,-64.9,0.83
0.55,2.102,-82.1,0.8
0.65,1.839,-97.3,0.77
0.75,1.59,-110.3,0.74
"""


def test_points_fit_equals_the_cli(tmp_path, swayid_bin):
    path = tmp_path / "normative.csv"
    path.write_text(CSV)
    cli = json.loads(subprocess.run(
        [swayid_bin, "fit", "--frf", str(path), "--mass", "75", "--height", "1.8",
         "--starts", "4", "--format", "json"],
        check=True, capture_output=True, text=True).stdout)
    subject = {"mass_kg": 75, "height_m": 1.8}
    for points in (path, CSV):
        result = swayid.fit_points(points, subject, starts=4)
        assert result.to_dict() == cli
        assert result.vaf_pct is None
        assert "time series" in result["vaf_note"]


def test_bad_points_name_the_row():
    with pytest.raises(swayid.InputError) as error:
        swayid.fit_points("f_hz,re,im\n0.05,1,x\n", {"mass_kg": 75, "height_m": 1.8})
    assert error.value.field == "im[0]"
