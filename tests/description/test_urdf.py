"""URDF generation: xacro rendering, validation, header, drift check, round trips."""

from __future__ import annotations

import shutil
import subprocess
import xml.dom.minidom

import numpy as np
import pinocchio as pin
import pytest
from helpers.reference_kinematics import eq31, table1_chain
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tawex_pin.description import urdf
from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import UrdfError


def test_generate_all_files_with_header(paper_params):
    gen = urdf.generate(paper_params)
    assert set(gen.files) == {"tawex_exo.urdf", "tawex_forearm.urdf", "tawex_assembly.urdf",
                              "tawex_assembly.closures.yaml", "tawex.params.yaml"}
    for name in ("tawex_exo.urdf", "tawex_forearm.urdf", "tawex_assembly.urdf"):
        head = gen[name].splitlines()[1]
        assert "generated from urdf/xacro/" in head and "with tawex_pin" in head
        assert "'paper'" in head


def test_named_frames_present(paper_params):
    text = urdf.render(paper_params, "assembly")
    links = {e.getAttribute("name") for e in
             xml.dom.minidom.parseString(text).getElementsByTagName("link")}
    assert {"A1", "A2", "E1", "E2", "L1", "L2", "L3", "L4", "L5", "L6", "world"} <= links


def test_committed_urdfs_have_not_drifted(paper_params):
    drifted = urdf.check_drift(paper_params, urdf.generated_dir())
    assert drifted == [], f"regenerate with `tawex urdf`: {drifted}"


def test_drift_detected(tmp_path, paper_params):
    urdf.write(paper_params, tmp_path)
    assert urdf.check_drift(paper_params, tmp_path) == []
    p = tmp_path / "tawex_exo.urdf"
    p.write_text(p.read_text().replace("exo_joint3", "exo_jointX"))
    assert urdf.check_drift(paper_params, tmp_path) == ["tawex_exo.urdf"]
    other = paper_params.with_overrides({"exo.d_y5": 0.05})
    assert "tawex_assembly.urdf" in urdf.check_drift(other, tmp_path)


def test_plain_xacro_command_reproduces_the_urdf(tmp_path, paper_params):
    exe = shutil.which("xacro")
    if exe is None:
        pytest.skip("xacro console script not on PATH")
    urdf.write(paper_params, tmp_path)
    out = subprocess.run([exe, str(urdf.template_dir() / "assembly.urdf.xacro"),
                          f"params:={tmp_path / 'tawex.params.yaml'}"],
                         capture_output=True, text=True, check=True).stdout

    def body(text: str) -> str:
        doc = xml.dom.minidom.parseString(text)
        for n in list(doc.childNodes):
            if n.nodeType == n.COMMENT_NODE:
                doc.removeChild(n)
        return doc.documentElement.toxml()

    assert body(out) == body((tmp_path / "tawex_assembly.urdf").read_text())


def test_validation_rejects_nonphysical_inertia(paper_params):
    text = urdf.render(paper_params, "exo")
    bad = text.replace('izz="' + text.split('izz="')[1].split('"')[0] + '"', 'izz="1.0"', 1)
    with pytest.raises(UrdfError, match="non-physical inertia"):
        urdf.validate_urdf(bad, "exo")
    with pytest.raises(UrdfError, match=r"Pinocchio|yourdfpy"):
        urdf.validate_urdf(text.replace("<joint name=\"exo_joint2\"",
                                        "<joint name=\"exo_joint1\""), "exo")


def _minidom_check_inertias(text: str, which: str) -> None:
    """The inertia check's reading as it was written on minidom's DOM (the reference of the
    expat one); the verdict on each block is the package's."""
    try:
        root = xml.dom.minidom.parseString(text)
    except Exception as exc:
        raise UrdfError(f"{which}: not well-formed XML: {exc}") from exc
    for link in root.getElementsByTagName("link"):
        name = link.getAttribute("name")
        for inertial in link.getElementsByTagName("inertial"):
            try:
                m = float(inertial.getElementsByTagName("mass")[0].getAttribute("value"))
                el = inertial.getElementsByTagName("inertia")[0]
                g = {k: float(el.getAttribute(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz",
                                                            "izz")}
            except (IndexError, ValueError) as exc:
                raise UrdfError(f"{which}: link {name!r} has a malformed <inertial> "
                                f"({exc})") from exc
            urdf._check_inertial(which, name, m, g)  # the verdict: shared


def test_inertia_check_reads_what_the_minidom_walk_read(paper_params, authors_params):
    """The expat-event inertia check gives the verdict and message of the DOM walk it replaced,
    on the rendered URDFs and on odd texts (missing elements and attributes, nesting,
    namespaces, XML that is not well-formed)."""
    ok = '<mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
    no_izz, nan = ok.replace(' izz="1"', ""), ok.replace('ixy="0"', 'ixy="nan"')
    heavy_z, light = ok.replace('izz="1"', 'izz="9"'), ok.replace('value="1"', 'value="-1"')

    def robot(body: str, attrs: str = "") -> str:
        return f'<?xml version="1.0"?><robot name="r"{attrs}>{body}</robot>'

    texts = [urdf.render(p, w) for p in (paper_params, authors_params)
             for w in ("assembly", "exo")]
    texts += [robot(b) for b in (
        f'<link name="a"><inertial>{ok}</inertial></link>',
        '<link name="a"><inertial><mass value="1"/></inertial></link>',
        '<link name="a"><inertial><inertia ixx="1"/></inertial></link>',
        '<link name="a"><inertial><mass value="x"/></inertial></link>',
        '<link name="a"><inertial><mass/><inertia/></inertial></link>',
        f'<link name="a"><inertial>{no_izz}</inertial></link>',
        f"<link><inertial>{light}</inertial></link>",
        f'<link name="a"><inertial>{nan}</inertial></link>',
        f'<link name="a"><inertial>{heavy_z}</inertial></link>',
        f'<link name="outer"><inertial>{ok}</inertial><link name="inner"><inertial>'
        '<mass value="0"/></inertial></link></link>',
        f'<link name="a"><x><inertial><y>{ok}</y><mass value="-1"/></inertial></x></link>',
        f'<inertial>{ok.replace("1", "0")}</inertial><link name="empty"/>',
        f'<link name="a"><inertial><inertial>{ok}</inertial></inertial></link>',
        f'<link name="a"><inertial><mass value="2"/>{ok}</inertial></link>',
        '<p:link xmlns:p="urn:p" name="p"><inertial><mass value="-1"/></inertial></p:link>',
        f'<link name="a"><inertial><p:mass xmlns:p="urn:p" value="-1"/>{ok}</inertial></link>',
        f'<link name="a"><inertial><mass p:value="1" xmlns:p="urn:p"/>{ok}</inertial></link>',
        "<link name='a'><inertial></link>", "<link", "",
    )]
    texts.append(robot('<link name="d"><inertial><mass value="-2"/></inertial></link>',
                       ' xmlns="urn:default"'))
    texts += ["", "<robot", "<a/><b/>", '<?xml version="1.0"?>\n<!-- c --><link name="x"/>']
    verdicts = []
    for text in texts:
        got = want = None
        try:
            urdf._check_inertias(text, "exo")
        except UrdfError as exc:
            got = str(exc)
        try:
            _minidom_check_inertias(text, "exo")
        except UrdfError as exc:
            want = str(exc)
        assert got == want, text[:300]
        verdicts.append(got)
    assert verdicts[:4] == [None] * 4  # the rendered URDFs pass, the odd texts fail each way
    for kind in ("not well-formed", "index out of range", "to float: 'x'", "to float: ''",
                 "non-finite", "non-physical mass", "non-physical inertia", "link 'outer'",
                 "link 'd'"):
        assert any(v is not None and kind in v for v in verdicts), kind


def test_write_is_atomic_on_failure(tmp_path, paper_params):
    from tawex_pin.description.params import Params

    no_inertia = Params(exo=paper_params.exo, wrist=paper_params.wrist, inertia=None)
    with pytest.raises(UrdfError, match="inertia"):
        urdf.write(no_inertia, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_subsystem_urdfs_load_with_free_flyer(paper_params):
    for which, nq in (("exo", 13), ("forearm", 11)):
        m = pin.buildModelFromXML(urdf.render(paper_params, which), pin.JointModelFreeFlyer())
        assert m.nq == nq


def _fk_check(params, theta_a, theta_e):
    text = urdf.render(params, "assembly")
    urdf.validate_urdf(text, "assembly")
    model = pin.buildModelFromXML(text)
    data = model.createData()
    q = pin.neutral(model)
    ids = {n: model.getJointId(n) for n in model.names}
    S = params.wrist.coupling
    for k, n in enumerate(("wrist_rz1", "wrist_rx1", "wrist_rz2", "wrist_rx2")):
        q[model.joints[ids[n]].idx_q] = S[k] @ theta_a
    for i in range(6):
        q[model.joints[ids[f"exo_joint{i + 1}"]].idx_q] = theta_e[i]
    pin.framesForwardKinematics(model, data, q)
    f = {n: data.oMf[model.getFrameId(n)] for n in ("A1", "A2", "E1", "E2")}
    np.testing.assert_allclose((f["A1"].inverse() * f["A2"]).homogeneous,
                               eq31(params.wrist, theta_a), atol=1e-12)
    np.testing.assert_allclose((f["E1"].inverse() * f["E2"]).homogeneous,
                               table1_chain(params.exo, theta_e)[6], atol=1e-12)
    # yourdfpy's parse of the same text agrees on both chains too
    import io

    # its parse only (origins, axes, types): no trimesh scene graph, which the chain product
    # below does not read (test_yourdfpy_chain_is_its_own_transform compares the two)
    import yourdfpy  # (here, not at collection: 0.5-0.8 s with trimesh, on every worker)

    robot = yourdfpy.URDF.load(io.BytesIO(text.encode()), load_meshes=False,
                               build_scene_graph=False)
    cfg = {f"exo_joint{i + 1}": theta_e[i] for i in range(6)}
    cfg.update({n: float(S[k] @ theta_a) for k, n in enumerate(
        ("wrist_rz1", "wrist_rx1", "wrist_rz2", "wrist_rx2"))})
    np.testing.assert_allclose(_yourdfpy_transform(robot, cfg, "E1", "E2"),
                               table1_chain(params.exo, theta_e)[6], atol=1e-12)
    np.testing.assert_allclose(_yourdfpy_transform(robot, cfg, "A1", "A2"),
                               eq31(params.wrist, theta_a), atol=1e-12)


def _yourdfpy_transform(robot, cfg: dict[str, float], frame_from: str, frame_to: str
                        ) -> np.ndarray:
    """``frame_from -> frame_to`` from yourdfpy's joints (its parse of origins, axes, types).

    Not ``robot.get_transform``: its trimesh scene graph keeps an edge unchanged when the new
    matrix is within 1e-8 of the old one and drops near-identity matrices (1e-8), so a joint
    angle below 1e-8 rad (``c_a = 6e-8`` gives one) is lost there, 1e-8 off the 1e-12 checked.
    """
    from trimesh import transformations as tra

    by_child = {j.child: j for j in robot.robot.joints}

    def from_root(link: str) -> np.ndarray:
        T = np.eye(4)
        while link in by_child:
            j = by_child[link]
            M = j.origin if j.origin is not None else np.eye(4)
            if j.type in ("revolute", "continuous"):
                M = M @ tra.rotation_matrix(cfg.get(j.name, 0.0), j.axis)
            else:  # fixed, or floating at its origin (as yourdfpy's zero configuration)
                assert j.type in ("fixed", "floating"), j.type
            T = M @ T
            link = j.parent
        return T

    return np.linalg.inv(from_root(frame_from)) @ from_root(frame_to)


def test_yourdfpy_chain_is_its_own_transform(paper_params):
    """The chain product above equals ``robot.get_transform`` where no joint angle is below
    trimesh's 1e-8 (so it is yourdfpy's kinematics, without the scene graph's snapping)."""
    import io

    import yourdfpy

    robot = yourdfpy.URDF.load(io.BytesIO(urdf.render(paper_params, "assembly").encode()),
                               load_meshes=False)
    rng = np.random.default_rng(3)
    cfg = {n: float(rng.uniform(0.1, 1.0) * rng.choice([-1, 1]))
           for n in robot.actuated_joint_names}
    robot.update_cfg(cfg)
    for a, b in (("E1", "E2"), ("A1", "A2"), ("A1", "E2"), ("world", "L4")):
        np.testing.assert_allclose(_yourdfpy_transform(robot, cfg, a, b),
                                   robot.get_transform(b, a), atol=1e-12)


vec = st.lists(st.floats(-0.15, 0.15, allow_nan=False), min_size=3, max_size=3)
rpy = st.lists(st.floats(-30, 30, allow_nan=False), min_size=3, max_size=3)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(c_a=st.floats(0, 1), d5=vec, d6=vec, d7=vec, ds1=vec, ds3=vec, r1=rpy, rs1=rpy,
       rs2=rpy, seed=st.integers(0, 2**31 - 1))
# found by hypothesis: a wrist angle of 9e-9 rad that robot.get_transform dropped (see above)
@example(c_a=5.960464477539063e-08, d5=[0.0] * 3, d6=[0.0] * 3, d7=[0.0] * 3, ds1=[0.0] * 3,
         ds3=[0.0, 0.125, -0.03125], r1=[0.0] * 3, rs1=[0.0] * 3, rs2=[0.0] * 3, seed=549)
def test_hypothesis_round_trip(c_a, d5, d6, d7, ds1, ds3, r1, rs1, rs2, seed):
    params = load_preset("paper").with_overrides({
        "wrist.c_a": c_a, "exo.d_5": d5, "exo.d_6": d6, "exo.d_7": d7, "wrist.d_S1": ds1,
        "wrist.d_S3": ds3, "exo.R_1": {"rpy_deg": r1}, "wrist.R_S1": {"rpy_deg": rs1},
        "wrist.R_S2": {"rpy_deg": rs2}})
    rng = np.random.default_rng(seed)
    _fk_check(params, rng.uniform(-1.5, 1.5, 2), rng.uniform(-np.pi, np.pi, 6))


def test_write_into_a_file_path_raises_output_error(tmp_path, paper_params):
    from tawex_pin.exceptions import OutputError

    f = tmp_path / "not_a_dir"
    f.write_text("keep")
    with pytest.raises(OutputError, match="not_a_dir"):
        urdf.write(paper_params, f)
    assert f.read_text() == "keep"
    with pytest.raises(OutputError):
        urdf.write(paper_params, f / "sub")


def test_render_does_not_change_the_working_directory(tmp_path, monkeypatch, paper_params):
    """xacro is given the absolute template path: no os.chdir (process-wide state)."""
    import os

    ref = urdf.render(paper_params, "assembly")
    monkeypatch.chdir(tmp_path)

    def no_chdir(_path):
        raise AssertionError("render must not change the working directory")

    monkeypatch.setattr(os, "chdir", no_chdir)
    assert urdf.render(paper_params, "assembly") == ref
    assert os.getcwd() == str(tmp_path)


def test_validation_errors_are_urdf_errors(paper_params):
    with pytest.raises(UrdfError, match="well-formed"):
        urdf.validate_urdf("<robot", "exo")
    with pytest.raises(UrdfError, match="unknown subsystem"):
        urdf.validate_urdf(urdf.render(paper_params, "exo"), "arm")
    text = urdf.render(paper_params, "exo")
    bad = text.replace('<mass value="', '<mass value="x', 1)
    with pytest.raises(UrdfError, match="malformed"):
        urdf.validate_urdf(bad, "exo")
