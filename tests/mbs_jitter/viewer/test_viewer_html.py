"""The exported page is self-contained and carries the scene's commands in order; the server binds 127.0.0.1."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import umsgpack

from mbs_jitter.viewer import appendage_mode_scene, appendage_modes, coupled_mode_scene, coupled_modes
from mbs_jitter.viewer import meshcat_adapter as mc
from viewer_helpers import plate_wing, small_spacecraft

#: the XML namespace URIs three.js writes into SVG/XHTML elements (identifiers, never fetched)
NAMESPACES = {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}


def _commands(page: str) -> list[dict]:
    blob = re.search(r"var mbsCommands = (\[.*?\]);", page, re.S).group(1)
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(blob)]


def test_page_is_self_contained(tmp_path):
    scene = coupled_mode_scene(coupled_modes(small_spacecraft()), 1)
    out = mc.write_html(scene, tmp_path / "sub" / "view.html")
    page = out.read_text(encoding="utf-8")
    # no external script, style sheet or image: everything inline
    assert re.search(r"<script[^>]+src=", page) is None
    assert re.search(r"<link\b", page) is None
    urls = set(re.findall(r"https?://[^\s\"'()<>]+", page))
    assert urls <= NAMESPACES, urls - NAMESPACES
    # meshcat's viewer script is inlined whole
    assert mc.viewer_script()[:2000] in page
    assert [p.name for p in (tmp_path / "sub").iterdir()] == ["view.html"]  # no temporary file left


def test_commands_in_order_with_morph_targets():
    scene = coupled_mode_scene(coupled_modes(small_spacecraft(), "free"), 2)
    cmds = _commands(mc.html_page(scene))
    kinds = [c["type"] for c in cmds]
    # the animation comes after every object it animates
    assert kinds[-1] == "set_animation" and kinds.count("set_animation") == 1
    objects = {c["path"]: c["object"] for c in cmds if c["type"] == "set_object"}
    body = objects["/meshcat/spacecraft/north_wing/joint/body"]
    geom = body["geometries"][0]["data"]
    n = np.frombuffer(geom["attributes"]["position"]["array"].data, dtype=np.float32).size // 3
    assert n == scene.items[[i.path for i in scene.items].index(("spacecraft", "north_wing", "joint", "body"))].vertices_m.shape[0]
    assert len(geom["morphAttributes"]["position"]) == 1 and geom["morphTargetsRelative"] is True
    anim = {a["path"]: a["clip"]["tracks"] for a in cmds[-1]["animations"]}
    assert [t["name"] for t in anim["/meshcat/spacecraft/north_wing/joint/body/<object>"]] == [".morphTargetInfluences[0]"]
    assert {t["name"] for t in anim["/meshcat/spacecraft"]} == {".position", ".quaternion"}
    assert "/meshcat/spacecraft/south_wing/joint" in anim  # free joints move


def test_mode_list_in_the_page():
    scene = appendage_mode_scene(appendage_modes(plate_wing("w")), 3)
    page = mc.html_page(scene)
    rows = re.findall(r"<tr( class=shown)?><td>mode (\d)</td><td>([0-9.]+) Hz</td></tr>", page)
    assert [(r[1], float(r[2])) for r in rows] == [("1", 0.5), ("2", 1.5), ("3", 3.0)]
    assert [r[1] for r in rows if r[0]] == ["3"]


def test_server_binds_localhost_only():
    scene = appendage_mode_scene(appendage_modes(plate_wing("w")), 1)
    server, url = mc.make_server(scene, 0)
    try:
        addrs = {s.getsockname()[0] for s in server._sockets.values()}
        assert addrs == {"127.0.0.1"}
        port = next(iter(server._sockets.values())).getsockname()[1]
        assert url == f"http://127.0.0.1:{port}/static/"
    finally:
        server.stop()
