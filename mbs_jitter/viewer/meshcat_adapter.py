"""The one module that talks to meshcat: draws a :class:`~mbs_jitter.viewer.scene.Scene`.

A scene is lowered to meshcat's drawing commands (msgpack messages, as meshcat's own Python
client sends them), then either

* written into one self-contained HTML page (:func:`write_html`): meshcat's viewer script
  (``main.min.js`` of the installed meshcat package) is inlined and the commands are
  embedded and replayed in order when the page loads, so that it opens offline, from a
  ``file://`` address, with no server; meshcat's own static export inlines the same script
  but replays the commands through asynchronous ``fetch`` calls whose order is not
  guaranteed, and an animation must come after the objects it animates;
* or served (:func:`serve`): meshcat's viewer page and script over HTTP and the commands
  over its websocket, on 127.0.0.1 only (the meshcat server listens on every interface;
  this one does not).

Deformations use three.js morph targets (relative displacement fields on the geometry) and
``morphTargetInfluences`` animation tracks; the browser's three.js (r132 in meshcat 0.3.2)
enables them from the geometry alone.
"""

from __future__ import annotations

import base64
import html as html_lib
import json
import os
import uuid
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from mbs_jitter.viewer.scene import BoxItem, LinesItem, MeshItem, Scene

__all__ = ["scene_commands", "html_page", "write_html", "make_server", "serve", "viewer_script", "LOCALHOST"]

LOCALHOST = "127.0.0.1"
_ROOT = "/meshcat"
#: frame rate of the animation clips (key times are sent in frames)
_FPS = 30


def _meshcat():
    # importing meshcat imports its zmq server, which uses a pyzmq module deprecated since pyzmq 17
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop is deprecated", category=DeprecationWarning)
        import meshcat
        import meshcat.geometry as g
    import umsgpack

    return meshcat, g, umsgpack


def _viewer_root() -> Path:
    """The installed meshcat package's browser files (``viewer/dist``: index.html, main.min.js)."""
    meshcat = _meshcat()[0]
    return Path(meshcat.__file__).resolve().parent / "viewer" / "dist"


def viewer_script() -> str:
    """meshcat's browser viewer script.

    Returns
    -------
    str
        The text of ``main.min.js`` of the installed meshcat package.
    """
    return (_viewer_root() / "main.min.js").read_text(encoding="utf-8")


def _path(parts) -> str:
    return _ROOT + "/" + "/".join(parts)


def _uuid() -> str:
    return str(uuid.uuid4())


def _attr(g, a: np.ndarray):
    return g.pack_numpy_array(np.ascontiguousarray(a, dtype=np.float32).T)


def _index(g, a: np.ndarray):
    return g.pack_numpy_array(np.ascontiguousarray(a, dtype=np.uint32).T)


def _object(geometry: dict, material: dict, kind: str) -> dict:
    return {"metadata": {"version": 4.5, "type": "Object"}, "geometries": [geometry], "materials": [material],
            "object": {"uuid": _uuid(), "type": kind, "geometry": geometry["uuid"], "material": material["uuid"],
                       "matrix": list(np.eye(4).flatten())}}


def _buffer_geometry(g, vertices, index, colours, morphs) -> dict:
    attrs = {"position": _attr(g, vertices)}
    if colours is not None:
        attrs["color"] = _attr(g, colours)
    data = {"attributes": attrs, "index": _index(g, index)}
    if morphs.shape[0]:
        data["morphAttributes"] = {"position": [_attr(g, m) for m in morphs]}
        data["morphTargetsRelative"] = True
    return {"uuid": _uuid(), "type": "BufferGeometry", "data": data}


def _mesh_objects(g, item: MeshItem) -> list[tuple[str, dict]]:
    out = []
    vc = item.colours is not None
    if item.triangles.shape[0]:
        geom = _buffer_geometry(g, item.vertices_m, item.triangles, item.colours, item.morphs)
        # flat shading: face normals from the screen-space derivatives, right whatever the winding
        # (a decimated thin solid mixes the orientations of its two faces)
        mat = {"uuid": _uuid(), "type": "MeshPhongMaterial", "color": 0xFFFFFF if vc else item.colour,
               "side": 2, "vertexColors": vc, "transparent": False, "opacity": 1.0, "flatShading": True,
               "shininess": 10}
        out.append((_path(item.path), _object(geom, mat, "Mesh")))
    if item.edges.shape[0]:
        geom = _buffer_geometry(g, item.vertices_m, item.edges, item.colours, item.morphs)
        mat = {"uuid": _uuid(), "type": "LineBasicMaterial", "color": 0xFFFFFF if vc else 0x202020,
               "vertexColors": vc, "linewidth": 2.0}
        out.append((_path(item.path + ("lines",)), _object(geom, mat, "LineSegments")))
    return out


def _box_object(g, item: BoxItem) -> dict:
    geom = g.Box(list(np.asarray(item.size_m, float))).lower({})
    mat = {"uuid": _uuid(), "type": "MeshLambertMaterial", "color": item.colour, "side": 2}
    obj = _object(geom, mat, "Mesh")
    m = np.eye(4)
    m[:3, 3] = item.centre_m
    obj["object"]["matrix"] = list(m.T.flatten())
    return obj


def _lines_object(g, item: LinesItem) -> dict:
    n = item.points_m.shape[0]
    geom = _buffer_geometry(g, item.points_m, np.arange(n).reshape(-1, 2), item.colours, np.zeros((0, n, 3)))
    mat = {"uuid": _uuid(), "type": "LineBasicMaterial", "color": 0xFFFFFF, "vertexColors": True, "linewidth": 2.0}
    return _object(geom, mat, "LineSegments")


def _animation(scene: Scene, mesh_paths: dict[tuple, list[str]]) -> dict:
    clips = []

    def clip(path: str, tracks: list) -> None:
        clips.append({"path": path, "clip": {"fps": _FPS, "name": "default", "tracks": tracks}})

    for tr in scene.tracks:
        # three.js AnimationClip.parse reads key times in frames of 1 / fps
        times = [float(x) * _FPS for x in tr.times_s]
        if tr.positions_m is not None or tr.quaternions is not None:
            tracks = []
            if tr.positions_m is not None:
                tracks.append({"name": ".position", "type": "vector3",
                               "keys": [{"time": t, "value": [float(x) for x in p]} for t, p in zip(times, tr.positions_m)]})
            if tr.quaternions is not None:
                tracks.append({"name": ".quaternion", "type": "quaternion",
                               "keys": [{"time": t, "value": [float(x) for x in q]} for t, q in zip(times, tr.quaternions)]})
            clip(_path(tr.path), tracks)
        if tr.influences is not None:
            tracks = [{"name": f".morphTargetInfluences[{j}]", "type": "number",
                       "keys": [{"time": t, "value": float(w)} for t, w in zip(times, row)]}
                      for j, row in enumerate(tr.influences)]
            for p in mesh_paths.get(tuple(tr.path), []):
                clip(p + "/<object>", tracks)
    return {"type": "set_animation", "animations": clips,
            "options": {"play": True, "repetitions": float("inf")}, "path": ""}


def _camera_property(scene: Scene) -> dict:
    x, y, z = (float(v) for v in scene.camera_m)
    # the default camera sits in a frame turned by +90 deg about x (three.js is y-up): world (x, y, z)
    # is (x, z, -y) there
    return {"type": "set_property", "path": "/Cameras/default/rotated/<object>", "property": "position",
            "value": [x, z, -y]}


def scene_commands(scene: Scene) -> list[bytes]:
    """meshcat drawing commands of a scene.

    Parameters
    ----------
    scene : Scene
        the scene.

    Returns
    -------
    list[bytes]
        list of msgpack-encoded commands, in the order they must be replayed (objects, then
        transforms, then the animation).
    """
    _, g, umsgpack = _meshcat()
    cmds: list[dict] = [
        {"type": "set_property", "path": "/Background", "property": "visible", "value": False},
        {"type": "set_property", "path": "/Grid", "property": "visible", "value": False},
        {"type": "set_property", "path": "/Axes", "property": "visible", "value": False},
        _camera_property(scene),
    ]
    mesh_paths: dict[tuple, list[str]] = {}
    for item in scene.items:
        if isinstance(item, MeshItem):
            objs = _mesh_objects(g, item)
            mesh_paths[tuple(item.path)] = [p for p, _ in objs]
            cmds += [{"type": "set_object", "object": o, "path": p} for p, o in objs]
        elif isinstance(item, BoxItem):
            cmds.append({"type": "set_object", "object": _box_object(g, item), "path": _path(item.path)})
        elif isinstance(item, LinesItem):
            cmds.append({"type": "set_object", "object": _lines_object(g, item), "path": _path(item.path)})
        else:
            raise TypeError(f"unknown scene item {type(item).__name__}")
    for path, T in scene.transforms:
        cmds.append({"type": "set_transform", "path": _path(path), "matrix": [float(x) for x in np.asarray(T).T.flatten()]})
    if scene.tracks:
        cmds.append(_animation(scene, mesh_paths))
    return [umsgpack.packb(c) for c in cmds]


def _panel(scene: Scene) -> str:
    esc = html_lib.escape
    rows = "".join(f"<tr{' class=shown' if i + 1 == scene.shown_mode else ''}><td>{esc(str(label))}</td>"
                   f"<td>{f:.6g} Hz</td></tr>" for i, (label, f) in enumerate(scene.modes))
    notes = "".join(f"<li>{esc(n)}</li>" for n in scene.notes)
    table = f"<table id='mbs-modes'>{rows}</table>" if rows else ""
    coloured = any(isinstance(i, MeshItem) and i.colours is not None for i in scene.items)
    legend = ("<div id='mbs-legend'>displacement: 0 <span style='display:inline-block;width:8em;height:0.8em;"
              "background:linear-gradient(to right,#00f,#0ff,#0f0,#ff0,#f00)'></span> largest</div>"
              if coloured else "")
    return (f"<div id='mbs-panel'><b id='mbs-title'>{esc(scene.title)}</b>{legend}{table}"
            f"<details><summary>notes</summary><ul id='mbs-notes'>{notes}</ul></details></div>")


def html_page(scene: Scene) -> str:
    """One self-contained HTML page of the scene.

    Parameters
    ----------
    scene : Scene
        the scene.

    Returns
    -------
    str
        The page's text: meshcat's viewer script inlined, the commands embedded and replayed in
        order on load, the title, mode list and notes in an overlay; no network access.
    """
    cmds = [base64.b64encode(c).decode("ascii") for c in scene_commands(scene)]
    meta = {"title": scene.title, "paths": list(scene.paths()), "duration_s": scene.duration_s,
            "modes": [[str(a), float(f)] for a, f in scene.modes]}
    script = viewer_script().replace("</script", "<\\/script")
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{html_lib.escape(scene.title)}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#mbs-panel {{ position: absolute; left: 8px; top: 8px; max-width: 36em; max-height: 90vh; overflow: auto;
  background: rgba(255, 255, 255, 0.85); padding: 6px 10px; font-size: 12px; border-radius: 4px; }}
#mbs-panel table {{ border-collapse: collapse; margin-top: 4px; display: block; max-height: 30vh; overflow: auto; }}
#mbs-panel tr.shown {{ font-weight: bold; color: #b00000; }}
#mbs-panel td {{ padding: 0 8px 0 0; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
{_panel(scene)}
<script>{script}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var mbsCommands = {json.dumps(cmds)};
for (var i = 0; i < mbsCommands.length; i++) {{
  var bin = atob(mbsCommands[i]);
  var bytes = new Uint8Array(bin.length);
  for (var j = 0; j < bin.length; j++) bytes[j] = bin.charCodeAt(j);
  viewer.handle_command_bytearray(bytes);
}}
window.mbsScene = {json.dumps(meta)};
window.mbsScene.ready = true;
</script>
</body>
</html>
"""


def write_html(scene: Scene, path: str | os.PathLike) -> Path:
    """Write the scene's self-contained page.

    Parameters
    ----------
    scene : Scene
        the scene.
    path : str or path-like
        the HTML file (its folder is created; written atomically by :func:`mbs_io.write_text`,
        with the mode of an ordinary file, 0644 under umask 022).

    Returns
    -------
    Path
        The path written.
    """
    from mbs_io import write_text

    return write_text(path, html_page(scene))


def make_server(scene: Scene, port: int = 7000):
    """An HTTP + websocket server of the scene on 127.0.0.1 (not started).

    Parameters
    ----------
    scene : Scene
        the scene.
    port : int, optional
        TCP port on 127.0.0.1; 0 picks a free port.

    Returns
    -------
    server : tornado.httpserver.HTTPServer
        the server, not started. The page is meshcat's viewer; the scene's commands are
        sent to every browser that connects.
    url : str
        the page's address.
    """
    import tornado.httpserver
    import tornado.netutil
    import tornado.web
    import tornado.websocket

    if not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"port = {port!r} must be an integer in 0..65535")
    commands = scene_commands(scene)

    class _Socket(tornado.websocket.WebSocketHandler):
        def open(self):  # noqa: D401 - tornado hook
            for c in commands:
                self.write_message(c, binary=True)

        def on_message(self, message):  # images requested by the viewer are not used here
            return None

    app = tornado.web.Application([
        (r"/static/(.*)", tornado.web.StaticFileHandler, {"path": str(_viewer_root()), "default_filename": "index.html"}),
        (r"/", _Socket),
    ])
    sockets = tornado.netutil.bind_sockets(port, address=LOCALHOST)
    server = tornado.httpserver.HTTPServer(app)
    server.add_sockets(sockets)
    bound = sockets[0].getsockname()[1]
    return server, f"http://{LOCALHOST}:{bound}/static/"


def serve(scene: Scene, port: int = 7000, on_ready: Callable[[str], None] | None = None) -> None:
    """Serve the scene on 127.0.0.1 until interrupted (Ctrl-C).

    Parameters
    ----------
    scene : Scene
        the scene.
    port : int, optional
        TCP port on 127.0.0.1; 0 picks a free port.
    on_ready : callable or None, optional
        called with the page's address once the server listens.
    """
    import tornado.ioloop

    server, url = make_server(scene, port)
    if on_ready is not None:
        on_ready(url)
    try:
        tornado.ioloop.IOLoop.current().start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
