"""A 3D offscreen renderer: frames of a World or a Recording as numpy arrays.

    >>> from millipede import render, scenes
    >>> world = scenes.forage(seed=0)
    >>> r = render.Renderer(640, 480)             # camera="follow" (default) or "fixed"
    >>> frame = r.render(world)                   # (480, 640, 3) uint8
    >>> uv = r.project(world.millipedes[0].positions)   # pixels (column, row from the top)
    >>> render.write_video(rec, "forage.mp4")     # a Recording, 640x480 at 30 fps

It draws the body (a sphere per node and the links between them), the legs (hip to foot;
in stance dark blue, in swing sky blue), the antennas, the obstacles (boxes, spheres,
cylinders, meshes), the ground (plane or height field) and the food (bluish green; eaten:
small dark grey discs), in the Okabe-Ito colour-blind-safe palette (:data:`COLOURS`). The
camera follows the creature (from behind its start, 50 degrees up, at a fixed world
azimuth so that the ground's grid shows the motion) or is fixed over the whole field.

It needs VTK (``pip install vtk``: the PyPI wheels of VTK 9 render offscreen through EGL
with no X server and no GPU, Mesa's software rasteriser). On a machine where no offscreen
context can be made, :class:`Renderer` raises RuntimeError naming VTK.

:meth:`Renderer.camera_matrix` is the 3x4 matrix P of the last frame's camera: for a point
X [m], ``P @ (X, 1)`` = w (column, row, 1) in pixels, row 0 at the top (tests check the
creature's pixels against it).
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np

from millipede._checks import int_argument, real_argument

__all__ = ["COLOURS", "Renderer", "write_video"]

#: RGB colours (0-255) of the parts: Okabe-Ito (colour-blind safe) where it matters.
COLOURS = {
    "ground": (236, 232, 220),
    "grid": (205, 200, 188),
    "obstacle": (140, 140, 140),
    "body": (230, 159, 0),
    "head": (213, 94, 0),
    "stance": (0, 114, 178),
    "swing": (86, 180, 233),
    "antenna": (40, 40, 40),
    "food": (0, 158, 115),
    "eaten": (90, 90, 90),
    "background": (250, 250, 250),
}


def _vtk():
    try:
        import vtk  # noqa: F401
        from vtk.util import numpy_support
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ModuleNotFoundError(
            "millipede.render needs VTK: pip install vtk (9.x wheels render offscreen through EGL, no X server needed)"
        ) from e
    import vtk

    return vtk, numpy_support


def _rgb(name: str) -> tuple[float, float, float]:
    return tuple(c / 255.0 for c in COLOURS[name])


class _Creature:
    """The arrays a frame draws of one millipede."""

    def __init__(self, nodes, radius, hips, feet, stance, antenna_tips, legs: bool):
        self.nodes, self.radius, self.hips, self.feet = nodes, radius, hips, feet
        self.stance, self.antenna_tips, self.legs = stance, antenna_tips, legs


def _antenna_tips(head, heading, params) -> np.ndarray:
    a = params.antenna_angle
    L = params.antenna_length
    return np.array([head + L * np.array([math.cos(heading + s), math.sin(heading + s), 0.0]) for s in (a, -a)])


def creature_of(m) -> _Creature:
    """The drawing of a live Millipede ``m`` (its nodes, leg geometry, stance, antennas)."""
    p = m.params
    x = np.array(m.positions)
    if m.has_legs:
        hips, feet = m.leg_geometry()
        stance = np.array(m.leg_stance)
    else:
        hips = feet = np.zeros((0, 2, 3))
        stance = np.zeros((0, 2), dtype=bool)
    return _Creature(x, p.body_width / 2, hips, feet, stance, _antenna_tips(x[0], float(m.headings[0]), p), m.has_legs)


def creature_of_track(track, k: int, params: dict, ground) -> _Creature:
    """The drawing of sample ``k`` of a recording's Track: the legs from the leg angles (hips
    beside the nodes, feet at leg reach, on the ground in stance, lifted in swing)."""
    from types import SimpleNamespace

    x = track.positions[k]
    h = track.headings[k]
    bw = params["body_width"]
    legs = params.get("legs", True)
    fwd = np.stack([np.cos(h), np.sin(h), np.zeros_like(h)], axis=1)
    lat = np.stack([-np.sin(h), np.cos(h), np.zeros_like(h)], axis=1)
    reach = math.sqrt(max(params["leg_length"] ** 2 - params["standing_height"] ** 2, 1e-12))
    hips, feet = np.empty((x.shape[0], 2, 3)), np.empty((x.shape[0], 2, 3))
    stance = track.leg_stance[k]
    for s, sigma in enumerate((1.0, -1.0)):
        theta = track.leg_angles[k, :, s][:, None]
        hips[:, s] = x + sigma * bw / 2 * lat
        feet[:, s] = hips[:, s] + reach * (np.cos(theta) * sigma * lat + np.sin(theta) * fwd)
        g = np.array([ground(fx, fy) for fx, fy in feet[:, s, :2]])
        lift = np.where(stance[:, s], 0.0, 0.4 * np.maximum(x[:, 2] - g, 0.0))
        feet[:, s, 2] = g + lift
    p = SimpleNamespace(antenna_angle=params["antenna_angle"], antenna_length=params["antenna_length"])
    return _Creature(x, bw / 2, hips, feet, stance, _antenna_tips(x[0], float(h[0]), p), legs)


class Renderer:
    """An offscreen VTK scene of ``width`` x ``height`` pixels (default 640 x 480, each an
    int in [16, 4096]). ``camera``: "follow" (default: behind and above the creature's body
    centre, ``distance`` [m] away, default 3 body lengths) or "fixed" (the whole field from
    above and to the side); ``elevation`` [deg] above the ground (default 50); ``azimuth``
    [deg] of the camera's view direction, counter-clockwise from +x (default 90: looking
    toward +y); ``lighting``: False draws flat colours (every pixel of a part exactly its
    COLOURS entry; the tests use it). ValueError naming a bad argument; RuntimeError if no
    offscreen OpenGL context can be made."""

    def __init__(
        self,
        width: int = 640,
        height: int = 480,
        camera: str = "follow",
        distance: float | None = None,
        elevation: float = 50.0,
        azimuth: float = 90.0,
        lighting: bool = True,
        text: bool = True,
    ):
        self.width = int_argument(width, "Renderer: width [pixels]", minimum=16, maximum=4096)
        self.height = int_argument(height, "Renderer: height [pixels]", minimum=16, maximum=4096)
        if not isinstance(camera, str) or camera not in ("follow", "fixed"):
            raise ValueError(f"Renderer: camera must be 'follow' or 'fixed', got {camera!r}")
        self.camera = camera
        self.distance = None if distance is None else real_argument(distance, "Renderer: distance [m]", positive=True)
        self.elevation = real_argument(elevation, "Renderer: elevation [deg]", minimum=1.0, maximum=90.0)
        self.azimuth = real_argument(azimuth, "Renderer: azimuth [deg]")
        self.lighting, self.text = bool(lighting), bool(text)
        vtk, self._np = _vtk()
        self._vtk = vtk
        vtk.vtkObject.GlobalWarningDisplayOff()
        rw = vtk.vtkRenderWindow()
        rw.SetOffScreenRendering(1)
        rw.SetMultiSamples(0)
        rw.SetSize(self.width, self.height)
        ren = vtk.vtkRenderer()
        ren.SetBackground(*_rgb("background"))
        rw.AddRenderer(ren)
        self._window, self._ren = rw, ren
        self._static_key = None
        self._static: list = []
        self._pixels = vtk.vtkUnsignedCharArray()
        self._focus: np.ndarray | None = None
        # the dynamic parts: spheres (nodes, heads, food, eaten) and lines (links, legs, antennas)
        self._spheres = {k: self._glyphs(_rgb(k)) for k in ("body", "head", "food", "eaten")}
        self._lines = {
            k: self._line_actor(_rgb(k), w)
            for k, w in (("body", 5.0), ("stance", 3.0), ("swing", 2.0), ("antenna", 1.5))
        }
        self._label = None
        if self.text:
            t = vtk.vtkTextActor()
            t.GetTextProperty().SetFontSize(max(10, self.height // 28))
            t.GetTextProperty().SetColor(0.1, 0.1, 0.1)
            t.SetPosition(8, self.height - 8 - max(10, self.height // 28))
            ren.AddViewProp(t)
            self._label = t
        try:
            rw.Render()
        except Exception as e:  # pragma: no cover - depends on the machine
            raise RuntimeError(f"millipede.render: VTK could not make an offscreen OpenGL context ({e})") from e

    # -- building blocks --------------------------------------------------------------------
    def _prop(self, actor, colour):
        p = actor.GetProperty()
        p.SetColor(*colour)
        if not self.lighting:
            p.SetAmbient(1.0)
            p.SetDiffuse(0.0)
            p.SetSpecular(0.0)
        return actor

    def _glyphs(self, colour):
        vtk = self._vtk
        pd = vtk.vtkPolyData()
        pd.SetPoints(vtk.vtkPoints())
        src = vtk.vtkSphereSource()
        src.SetThetaResolution(12)
        src.SetPhiResolution(8)
        src.SetRadius(1.0)
        mapper = vtk.vtkGlyph3DMapper()
        mapper.SetInputData(pd)
        mapper.SetSourceConnection(src.GetOutputPort())
        mapper.ScalingOff()
        actor = self._prop(vtk.vtkActor(), colour)
        actor.SetMapper(mapper)
        self._ren.AddActor(actor)
        return pd, src, actor

    def _line_actor(self, colour, width):
        vtk = self._vtk
        pd = vtk.vtkPolyData()
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputData(pd)
        actor = self._prop(vtk.vtkActor(), colour)
        actor.SetMapper(mapper)
        actor.GetProperty().SetLineWidth(width * self.height / 480)
        self._ren.AddActor(actor)
        return pd, actor

    def _points(self, xyz):
        pts = self._vtk.vtkPoints()
        pts.SetData(self._np.numpy_to_vtk(np.ascontiguousarray(xyz, dtype=np.float64).reshape(-1, 3), deep=True))
        return pts

    def _set_spheres(self, key, xyz, radius):
        pd, src, actor = self._spheres[key]
        xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
        pd.SetPoints(self._points(xyz))
        src.SetRadius(radius)
        pd.Modified()
        actor.SetVisibility(len(xyz) > 0)

    def _set_lines(self, key, a, b):
        """Line segments from a[i] to b[i] ((M, 3) each)."""
        pd, actor = self._lines[key]
        a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
        m = len(a)
        pd.SetPoints(self._points(np.concatenate([a, b])))
        ids = np.empty((m, 3), dtype=np.int64)
        ids[:, 0] = 2
        ids[:, 1] = np.arange(m)
        ids[:, 2] = np.arange(m) + m
        cells = self._vtk.vtkCellArray()
        cells.ImportLegacyFormat(self._np.numpy_to_vtkIdTypeArray(ids.reshape(-1), deep=True))
        pd.SetLines(cells)
        pd.Modified()
        actor.SetVisibility(m > 0)

    def _add_static(self, actor, colour):
        self._prop(actor, colour)
        self._ren.AddActor(actor)
        self._static.append(actor)

    def _mesh_actor(self, vertices, triangles):
        vtk = self._vtk
        pd = vtk.vtkPolyData()
        pd.SetPoints(self._points(vertices))
        tri = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        ids = np.concatenate([np.full((len(tri), 1), 3), tri], axis=1)
        cells = vtk.vtkCellArray()
        cells.ImportLegacyFormat(self._np.numpy_to_vtkIdTypeArray(ids.reshape(-1), deep=True))
        pd.SetPolys(cells)
        normals = vtk.vtkPolyDataNormals()
        normals.SetInputData(pd)
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputConnection(normals.GetOutputPort())
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        return actor

    def _source_actor(self, src, position=(0, 0, 0), yaw_deg=0.0, rotate_x=0.0):
        vtk = self._vtk
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputConnection(src.GetOutputPort())
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        actor.SetPosition(*position)
        if rotate_x:
            actor.RotateX(rotate_x)
        if yaw_deg:
            actor.RotateZ(yaw_deg)
        return actor

    def _build_static(self, world, bounds):
        """The ground (plane or height field, with a 10 cm grid) and the obstacles."""
        from millipede._core import Box, Cylinder, Mesh, Sphere

        vtk = self._vtk
        for a in self._static:
            self._ren.RemoveActor(a)
        self._static = []
        (x0, y0), (x1, y1) = bounds
        step = 0.1
        x0, y0 = math.floor(x0 / step) * step, math.floor(y0 / step) * step
        x1, y1 = math.ceil(x1 / step) * step, math.ceil(y1 / step) * step
        g = world.params.ground_height
        hf = world.height_field
        if hf is not None:
            h = np.asarray(hf["heights"])
            ny, nx = h.shape
            xs = hf["origin"][0] + np.arange(nx) * hf["spacing"]
            ys = hf["origin"][1] + np.arange(ny) * hf["spacing"]
            X, Y = np.meshgrid(xs, ys)
            verts = np.stack([X, Y, g + h], axis=-1).reshape(-1, 3)
            idx = np.arange(nx * ny).reshape(ny, nx)
            a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
            tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
            self._add_static(self._mesh_actor(verts, tris), _rgb("ground"))
            x0, x1 = min(x0, xs[0]), max(x1, xs[-1])
            y0, y1 = min(y0, ys[0]), max(y1, ys[-1])
        plane = vtk.vtkPlaneSource()
        plane.SetOrigin(x0, y0, g - 1e-4)
        plane.SetPoint1(x1, y0, g - 1e-4)
        plane.SetPoint2(x0, y1, g - 1e-4)
        self._add_static(self._source_actor(plane), _rgb("ground"))
        gx = np.linspace(x0, x1, int(round((x1 - x0) / step)) + 1)
        gy = np.linspace(y0, y1, int(round((y1 - y0) / step)) + 1)
        a = [(x, y0, g) for x in gx] + [(x0, y, g) for y in gy]
        b = [(x, y1, g) for x in gx] + [(x1, y, g) for y in gy]
        pd = vtk.vtkPolyData()
        pts = np.concatenate([np.array(a), np.array(b)])
        pd.SetPoints(self._points(pts))
        m = len(a)
        ids = np.stack([np.full(m, 2), np.arange(m), np.arange(m) + m], axis=1)
        cells = vtk.vtkCellArray()
        cells.ImportLegacyFormat(self._np.numpy_to_vtkIdTypeArray(ids.reshape(-1).astype(np.int64), deep=True))
        pd.SetLines(cells)
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputData(pd)
        grid = vtk.vtkActor()
        grid.SetMapper(mapper)
        if hf is None:
            self._add_static(grid, _rgb("grid"))
        for s in world.obstacles:
            if isinstance(s, Box):
                src = vtk.vtkCubeSource()
                hx, hy, hz = s.half_extents
                src.SetXLength(2 * hx)
                src.SetYLength(2 * hy)
                src.SetZLength(2 * hz)
                actor = self._source_actor(src, s.center, math.degrees(s.yaw))
            elif isinstance(s, Sphere):
                src = vtk.vtkSphereSource()
                src.SetRadius(s.radius)
                src.SetThetaResolution(20)
                src.SetPhiResolution(14)
                actor = self._source_actor(src, s.center)
            elif isinstance(s, Cylinder):
                src = vtk.vtkCylinderSource()  # along y: turned onto z
                src.SetRadius(s.radius)
                src.SetHeight(s.height)
                src.SetResolution(20)
                actor = self._source_actor(src, s.center, rotate_x=90.0)
            elif isinstance(s, Mesh):
                actor = self._mesh_actor(s.vertices, s.triangles)
            else:  # pragma: no cover - a new shape type
                continue
            self._add_static(actor, _rgb("obstacle"))

    # -- a frame ----------------------------------------------------------------------------
    def _frame(self, world, creatures, food, eaten, label: str, bounds=None) -> np.ndarray:
        key = (id(world), len(world.obstacles), world.height_field is not None)
        if bounds is None:
            bounds = _bounds(world, creatures, food, eaten)
        if key != self._static_key:
            self._build_static(world, bounds)
            self._static_key = key
            self._bounds = bounds
            self._focus = None
        nodes = [c.nodes for c in creatures]
        radius = creatures[0].radius if creatures else 0.004
        self._set_spheres("body", np.concatenate([n[1:] for n in nodes]) if nodes else [], radius)
        self._set_spheres("head", np.array([n[0] for n in nodes]) if nodes else [], radius * 1.25)
        g = world.params.ground_height
        food = np.asarray(food, dtype=float).reshape(-1, 2)
        eaten = np.asarray(eaten, dtype=float).reshape(-1, 2)
        self._set_spheres("food", np.c_[food, np.full(len(food), g + 0.006)], 0.006)
        self._set_spheres("eaten", np.c_[eaten, np.full(len(eaten), g)], 0.003)
        links_a = [n[:-1] for n in nodes]
        links_b = [n[1:] for n in nodes]
        self._set_lines("body", np.concatenate(links_a) if nodes else [], np.concatenate(links_b) if nodes else [])
        for part, want in (("stance", True), ("swing", False)):
            a, b = [], []
            for c in creatures:
                if c.legs and len(c.hips):
                    sel = c.stance == want
                    a.append(c.hips[sel])
                    b.append(c.feet[sel])
            self._set_lines(part, np.concatenate(a) if a else [], np.concatenate(b) if b else [])
        self._set_lines(
            "antenna",
            np.concatenate([np.repeat(c.nodes[:1], 2, 0) for c in creatures]) if creatures else [],
            np.concatenate([c.antenna_tips for c in creatures]) if creatures else [],
        )
        if self._label is not None:
            self._label.SetInput(label)
        self._place_camera(creatures)
        self._window.Render()
        self._window.GetPixelData(0, 0, self.width - 1, self.height - 1, 0, self._pixels, 0)
        img = self._np.vtk_to_numpy(self._pixels).reshape(self.height, self.width, 3)
        return np.ascontiguousarray(img[::-1])

    def _place_camera(self, creatures):
        cam = self._ren.GetActiveCamera()
        el, az = math.radians(self.elevation), math.radians(self.azimuth)
        view = np.array([math.cos(az) * math.cos(el), math.sin(az) * math.cos(el), -math.sin(el)])
        if self.camera == "follow" and creatures:
            c = creatures[0]
            target = c.nodes.mean(axis=0)
            length = float(np.linalg.norm(np.diff(c.nodes, axis=0), axis=1).sum()) or 0.2
            d = self.distance or max(3.0 * length, 0.15)
            if self._focus is None:
                self._focus = target
            self._focus = self._focus + 0.5 * (target - self._focus)  # a steady follow
            focus = self._focus
        else:
            (x0, y0), (x1, y1) = self._bounds
            focus = np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])
            d = self.distance or 1.25 * max(x1 - x0, y1 - y0)
        cam.SetFocalPoint(*focus)
        cam.SetPosition(*(focus - d * view))
        cam.SetViewUp(0.0, 0.0, 1.0)
        cam.SetViewAngle(40.0)
        cam.SetClippingRange(max(d * 0.01, 1e-3), d * 20 + 10)

    # -- public -----------------------------------------------------------------------------
    def render(self, world, label: str | None = None) -> np.ndarray:
        """The live ``world`` now, as a (height, width, 3) uint8 array; ``label``: the text
        in the top left corner (default: the time and the first millipede's brain mode)."""
        ms = world.millipedes
        creatures = [creature_of(m) for m in ms]
        food = np.array([f.position for f in world.food]).reshape(-1, 2)
        left = {f.id for f in world.food}
        eaten = np.array([f.position for f in world.food_added if f.id not in left]).reshape(-1, 2)
        if label is None:
            label = f"t = {world.time:.1f} s" + (f"   {ms[0].brain_mode}" if ms and ms[0].has_brain else "")
        return self._frame(world, creatures, food, eaten, label)

    def camera_matrix(self) -> np.ndarray:
        """The 3x4 projection of the last frame: pixels (column, row from the top) of a point
        X [m] are (P @ (X, 1))[:2] / (P @ (X, 1))[2]."""
        cam = self._ren.GetActiveCamera()
        m = cam.GetCompositeProjectionTransformMatrix(self.width / self.height, -1.0, 1.0)
        M = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
        W, H = self.width, self.height
        S = np.array([[W / 2, 0, 0, W / 2], [0, -H / 2, 0, H / 2], [0, 0, 0, 1.0]])
        return S @ M

    def project(self, points) -> np.ndarray:
        """Pixel coordinates (column, row from the top) of ``points`` (M, 3) [m] in the last
        frame, (M, 2) float."""
        X = np.asarray(points, dtype=float).reshape(-1, 3)
        q = np.c_[X, np.ones(len(X))] @ self.camera_matrix().T
        return q[:, :2] / q[:, 2:3]

    def close(self) -> None:
        """Frees the OpenGL context."""
        if self._window is not None:
            self._window.Finalize()
            self._window = None


def _bounds(world, creatures, food, eaten):
    pts = [np.asarray(food, float).reshape(-1, 2), np.asarray(eaten, float).reshape(-1, 2)]
    pts += [c.nodes[:, :2] for c in creatures]
    for s in world.obstacles:
        c = getattr(s, "center", None)
        pts.append((np.asarray(c)[:2] if c is not None else np.asarray(s.vertices)[:, :2]).reshape(-1, 2))
    p = np.concatenate(pts + [np.zeros((0, 2))])
    if not len(p):
        p = np.zeros((1, 2))
    lo, hi = p.min(axis=0) - 0.15, p.max(axis=0) + 0.15
    return (float(lo[0]), float(lo[1])), (float(hi[0]), float(hi[1]))


def write_video(
    rec,
    path,
    fps: int = 30,
    width: int = 640,
    height: int = 480,
    speed: float = 1.0,
    camera: str = "follow",
    millipede: int = 0,
) -> Path:
    """Writes a 3D video of the Recording ``rec`` to ``path`` (.mp4 through ffmpeg, piped raw
    frames, H.264; or .gif through Pillow), ``fps`` frames per second (default 30) of
    ``width`` x ``height`` pixels (640 x 480), ``speed`` simulated seconds per video second
    (default 1), the camera following millipede ``millipede`` (or ``camera="fixed"``).
    Returns the path written. ValueError naming a bad argument (checked before any frame)."""
    from millipede.plots.video import video_path
    from millipede.plots.world import food_positions, world_of

    fps = int_argument(fps, "write_video: fps", minimum=1, maximum=240)
    speed = real_argument(speed, "write_video: speed", positive=True)
    out, how = video_path(path)
    world = world_of(rec)
    if world is None:
        from millipede._core import World

        world = World()
    tracks = list(rec.tracks)
    if not tracks:
        raise ValueError("write_video: the recording has no tracks")
    order = sorted(range(len(tracks)), key=lambda i: tracks[i].millipede != millipede)
    tracks = [tracks[i] for i in order]
    times = tracks[0].times
    duration = float(times[-1] - times[0]) if times.size else 0.0
    n_frames = max(1, int(duration / speed * fps) + 1)
    frame_times = times[0] + np.arange(n_frames) * speed / fps
    from millipede._core import MillipedeParams

    spec_params = [c.get("params", {}) for c in (rec.spec or {}).get("millipedes", [])]
    params = []
    for t in tracks:
        p = MillipedeParams().to_dict()
        if t.millipede < len(spec_params):
            p.update(spec_params[t.millipede])
        params.append(p)
    food, _ = food_positions(rec)
    eaten_at = {tuple(np.round(e["position"], 9)): e["time"] for e in rec.eaten() if e.get("position")}
    food_times = np.array([eaten_at.get(tuple(np.round(f, 9)), math.inf) for f in food])
    ground = world.ground_height_at
    r = Renderer(width, height, camera=camera)
    proc = None
    frames = [] if how == "pillow" else None
    if how == "ffmpeg":
        ffmpeg = shutil.which("ffmpeg")
        proc = subprocess.Popen(
            [
                ffmpeg,
                "-loglevel",
                "error",
                "-y",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgb24",
                "-s",
                f"{width}x{height}",
                "-r",
                str(fps),
                "-i",
                "-",
                "-an",
                "-c:v",
                "libx264",
                "-preset",
                "veryfast",
                "-pix_fmt",
                "yuv420p",
                str(out),
            ],
            stdin=subprocess.PIPE,
        )
    try:
        for t_f in frame_times:
            creatures = []
            mode = ""
            for t, p in zip(tracks, params):
                k = int(np.clip(np.searchsorted(t.times, t_f), 0, t.times.size - 1))
                creatures.append(creature_of_track(t, k, p, ground))
                if t is tracks[0]:
                    mode = t.modes[k]
            gone = food_times <= t_f
            label = f"t = {t_f:.1f} s   {mode}" + (
                f"   {int(gone.sum())} of {len(food)} food eaten" if len(food) else ""
            )
            img = r._frame(world, creatures, food[~gone], food[gone], label)
            if proc is not None:
                proc.stdin.write(img.tobytes())
            else:
                frames.append(img)
    finally:
        if proc is not None:
            proc.stdin.close()
            if proc.wait() != 0:
                raise RuntimeError(f"write_video: ffmpeg failed writing {out}")
        r.close()
    if frames is not None:
        from PIL import Image

        ims = [Image.fromarray(f) for f in frames]
        ims[0].save(out, save_all=True, append_images=ims[1:], duration=int(1000 / fps), loop=0)
    return out
