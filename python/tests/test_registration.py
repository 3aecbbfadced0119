"""pgmreg.registration: the demo body registered from Python, the same answer as the mocapreg
tool on the same files, and bad input as exceptions naming the file."""

import json
import subprocess

import numpy as np
import pytest

from pgmreg import pgm, registration


@pytest.fixture(scope="module")
def demo():
    return registration.demo_case(target_vertices=3000, frames=1, seed=1)


def test_demo_body_registers_onto_its_true_vertices(demo):
    mesh, frame = demo["mesh"], demo["trial"].frame(0)
    assert mesh.V.shape[1] == 3 and mesh.num_vertices > 2500
    result = registration.Registrar(mesh, [], demo["priors"]).run(frame)
    assert result["method"] == "bodyfit" and not result["missing"]
    errors = [np.linalg.norm(mesh.V[m["vertex"]] - mesh.V[demo["truth"][m["name"]]])
              for m in result["markers"]]
    assert len(errors) == 41
    # The generated body at 3,000 vertices (edges about 3 cm): most markers on their vertex or
    # the next one, none far off.
    assert np.median(errors) < 0.02
    assert max(errors) < 0.10
    assert all(0.0 <= m["confidence"] <= 1.0 for m in result["markers"])


def test_marker_frames_from_numpy(demo):
    frame = demo["trial"].frame(0)
    positions = frame.positions.copy()
    positions[:, 0] = np.nan  # the first marker missing
    mine = registration.MarkerFrame(frame.names, positions)
    assert mine.valid[0] is False and all(mine.valid[1:])
    result = registration.Registrar(demo["mesh"], [], demo["priors"], method="paper").run(mine)
    assert frame.names[0] in result["missing"]


def test_register_trial_gives_what_the_tool_gives(tmp_path, mocapreg_cli):
    registration.write_demo_case(tmp_path, target_vertices=3000, frames=3, seed=2)
    files = dict(mesh=str(tmp_path / "body.obj"), markers=str(tmp_path / "trial.c3d"),
                 priors=str(tmp_path / "priors.json"))
    mine = registration.register_trial(**files)
    subprocess.run([mocapreg_cli, "register", "--mesh", files["mesh"], "--markers",
                    files["markers"], "--priors", files["priors"], "-o",
                    str(tmp_path / "r.json"), "-q"], check=True)
    tool = json.loads((tmp_path / "r.json").read_text())
    assert {m["name"]: m["vertex"] for m in mine["markers"]} == {
        m["name"]: m["vertex"] for m in tool["markers"]}


def test_bad_input_raises_with_the_file_name(tmp_path, demo):
    broken = tmp_path / "broken.obj"
    broken.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    with pytest.raises(pgm.ParseError, match="broken.obj"):
        registration.read_mesh(broken)
    with pytest.raises(pgm.Error, match="missing.c3d"):
        registration.read_markers(tmp_path / "missing.c3d")
    with pytest.raises(pgm.Error, match="XYZ"):
        registration.Registrar(demo["mesh"], [], {"XYZ": 1, "CLAV": 2, "STRN": 3})
    with pytest.raises(pgm.Error):
        registration.MarkerFrame(["A", "B"], np.zeros((3, 3)))


def test_priors_proposed_from_the_mesh_register_the_demo(demo):
    proposal = registration.propose_priors(demo["mesh"])
    assert proposal["up"] == "+Y" and proposal["front"] == "+Z"
    assert {"CLAV", "STRN", "C7", "LKNE", "RKNE"} <= set(proposal["priors"])
    result = registration.Registrar(demo["mesh"], [], proposal["priors"]).run(demo["trial"].frame(0))
    assert len(result["markers"]) == 41
    with pytest.raises(pgm.Error, match="an axis is"):
        registration.propose_priors(demo["mesh"], up="W")


def test_a_result_as_an_html_report(tmp_path, demo):
    if not registration.report_available():
        pytest.skip("this build has no HTML report (needs web/node_modules)")
    result = registration.Registrar(demo["mesh"], [], demo["priors"]).run(demo["trial"].frame(0))
    assert all(m["fitted"] is not None and len(m["fitted"]) == 3 for m in result["markers"])
    page = tmp_path / "r.html"
    registration.write_report(page, demo["mesh"], result, "from python", truth=demo["truth"])
    text = page.read_text()
    assert "from python" in text and '"error_mm":' in text and "@REPORT_DATA@" not in text
    bad = dict(result, markers=[dict(result["markers"][0], vertex=10**8)])
    with pytest.raises(pgm.Error, match="does not have"):
        registration.write_report(tmp_path / "bad.html", demo["mesh"], bad)
    assert not (tmp_path / "bad.html").exists()
