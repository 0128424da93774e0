#!/usr/bin/python3
"""Pictures of the contact examples (issue 10 item 7), rendered headless with ParaView.

Run by scripts/pictures.sh, which installs the tools (scripts/setup_pictures.sh), runs the
examples and then calls

  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch scripts/render_contact.py RUNS REPO [CASE ...]

RUNS holds one mortise output folder per case (RUNS/<case>/results.pvd, interface_*.pvd), REPO
is the repository root; the PNGs go to the case's example folder. CASE defaults to all cases
below. Every picture shows the last time step, warped by the displacement with the scale factor
of its case (stated in the displacement pictures' titles and the READMEs), coloured by the named
field with a scalar bar. The colour range of a traction or pressure always starts at 0 (so a
uniform field, like the patch test's contact pressure 1, shows as one colour instead of its
round-off spread). With PIL (python3-pil) the four edge-contact runs (hex8) are also put side
by side in one montage.

pvbatch runs it with the system Python (/usr/bin/python3 on Debian), which has paraview.simple;
a separately installed python3 on PATH does not see it. Setup: bash scripts/setup_pictures.sh.
"""
import os
import sys

from paraview.simple import (  # pvbatch provides paraview.simple
    ColorBy, CreateView, Delete, GetColorTransferFunction, GetOpacityTransferFunction,
    GetScalarBar, LoadPalette, PVDReader, SaveScreenshot, Show, Text, UpdatePipeline,
    WarpByVector)

SIZE = [800, 600]

# Edge contact: the contact edge runs along (1, 1, 0). The bodies are seen nearly along it (the
# cube's square cross-section with its lowest edge pressed on the plate), the slave surface
# from below (its two faces either side of the edge).
EDGE_BODY_VIEW = ((1.0, 0.55, 0.3), (0, 0, 1))
EDGE_SURFACE_VIEW = ((0.12, -0.12, -1.0), (1, 1, 0))

# case -> example folder, input stem, interface name, warp scale, traction field
CASES = {
    "contact_patch_hex8_pls": dict(
        folder="examples/contact_patch", interface="contact", scale=100.0,
        traction=("contact_pressure", None), multiplier_class=True,
        label="contact patch, point_line_surface",
        # camera direction (from focal point towards the camera) and view-up
        body_view=((1.0, -1.6, 0.9), (0, 0, 1)), surface_view=((0, 0, 1), (0, 1, 0))),
    "edge_contact": dict(
        folder="examples/edge_contact", interface="edge", scale=1.0,
        traction=("line_traction", "Magnitude"), multiplier_class=False,
        label="edge contact, point_line_surface",
        body_view=EDGE_BODY_VIEW, surface_view=EDGE_SURFACE_VIEW),
    "edge_contact_mortar": dict(
        folder="examples/edge_contact", interface="edge", scale=1.0,
        traction=("contact_pressure", None), multiplier_class=False,
        label="edge contact, mortar",
        body_view=EDGE_BODY_VIEW, surface_view=EDGE_SURFACE_VIEW),
    "edge_contact_mortar_standard": dict(
        folder="examples/edge_contact", interface="edge", scale=1.0,
        traction=("contact_pressure", None), multiplier_class=False,
        label="edge contact, mortar, standard multipliers",
        body_view=EDGE_BODY_VIEW, surface_view=EDGE_SURFACE_VIEW),
    "edge_contact_nts": dict(
        folder="examples/edge_contact", interface="edge", scale=1.0,
        traction=("contact_pressure", None), multiplier_class=False,
        label="edge contact, node_to_segment",
        body_view=EDGE_BODY_VIEW, surface_view=EDGE_SURFACE_VIEW),
    "edge_contact_hex20": dict(
        folder="examples/edge_contact", interface="edge", scale=1.0,
        traction=("line_traction", "Magnitude"), multiplier_class=False,
        label="edge contact, point_line_surface, hex20",
        body_view=EDGE_BODY_VIEW, surface_view=EDGE_SURFACE_VIEW),
    # The crossed cubes: the lower edge along y, the upper along x, seen obliquely; the slave
    # surface (the upper cube's two lower faces) from below. One active node carries the force.
    "edge_to_edge_crossed": dict(
        folder="examples/edge_to_edge_crossed", interface="edges", scale=1.0,
        traction=("contact_force", "Magnitude"), multiplier_class=True,
        label="crossed edges, point_line_surface",
        body_view=((1.0, -1.3, 0.5), (0, 0, 1)), surface_view=((0.05, 0.05, -1.0), (1, 0, 0))),
    # The parallel cubes: both edges along x, seen along them (the two squares' corners meet).
    "edge_to_edge_parallel": dict(
        folder="examples/edge_to_edge_parallel", interface="edges", scale=1.0,
        traction=("line_traction", "Magnitude"), multiplier_class=True,
        label="parallel edges, point_line_surface",
        body_view=((1.0, 0.25, 0.15), (0, 0, 1)), surface_view=((0.1, 0.05, -1.0), (1, 0, 0))),
}
EDGE_MONTAGE = ["edge_contact", "edge_contact_mortar", "edge_contact_mortar_standard",
                "edge_contact_nts"]


def last_time(reader):
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    return times[-1]


def new_view(time):
    view = CreateView("RenderView")
    view.ViewSize = SIZE
    view.ViewTime = time
    view.OrientationAxesVisibility = 1
    return view


def title(view, text):
    t = Text(Text=text)
    d = Show(t, view)
    d.WindowLocation = "Upper Center"
    d.FontSize = 17
    d.Color = [0, 0, 0]
    return t


def point_range(source, name, mode, time):
    UpdatePipeline(time=time, proxy=source)
    info = source.PointData[name]
    comp = -1 if mode == "Magnitude" else 0
    return info.GetRange(comp)


def colour(displays, view, name, mode, bar_title, lo, hi):
    """Colour every display by the point field name (mode "Magnitude" or None) over [lo, hi]."""
    for display in displays:
        if mode:
            ColorBy(display, ("POINTS", name, mode))
        else:
            ColorBy(display, ("POINTS", name))
    display = displays[0]
    lut = GetColorTransferFunction(name)
    if mode:
        lut.VectorMode = mode
    lut.ApplyPreset("Cool to Warm", True)
    if hi <= lo:
        hi = lo + 1.0
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(lo, hi)
    GetOpacityTransferFunction(name).RescaleTransferFunction(lo, hi)
    display.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = bar_title
    bar.ComponentTitle = ""
    bar.TitleColor = [0, 0, 0]
    bar.LabelColor = [0, 0, 0]
    bar.RangeLabelFormat = "%-#.4g"
    bar.WindowLocation = "Any Location"
    bar.Position = [0.83, 0.1]
    bar.ScalarBarLength = 0.6
    return lut


def camera(view, direction, up, zoom=1.0):
    view.CameraFocalPoint = [0, 0, 0]
    view.CameraPosition = list(direction)
    view.CameraViewUp = list(up)
    view.ResetCamera(False)
    cam = view.GetActiveCamera()
    cam.Dolly(zoom)


def save(view, path):
    SaveScreenshot(path, view, ImageResolution=SIZE, TransparentBackground=0)
    shrink(path)
    print("render_contact: wrote", path)


def shrink(path):
    """Recompress the PNG at the highest zlib level when PIL is there (full colour: a 256-colour
    palette would band the colour scale)."""
    try:
        from PIL import Image
    except ImportError:
        return
    Image.open(path).convert("RGB").save(path, optimize=True)


def render_case(case, runs, repo):
    c = CASES[case]
    run = os.path.join(runs, case)
    out_dir = os.path.join(repo, c["folder"])
    scale = c["scale"]
    scale_text = "true scale" if scale == 1.0 else "deformation x%g" % scale
    written = []
    for f in ("results.pvd", "interface_%s.pvd" % c["interface"]):
        if not os.path.exists(os.path.join(run, f)):
            raise SystemExit("render_contact: no %s (run the example into %s first)"
                             % (os.path.join(run, f), run))

    volume = PVDReader(FileName=os.path.join(run, "results.pvd"))
    volume.PointArrays = ["displacement"]
    t_vol = last_time(volume)
    warped = WarpByVector(Input=volume, Vectors=["POINTS", "displacement"], ScaleFactor=scale)

    surface = PVDReader(FileName=os.path.join(run, "interface_%s.pvd" % c["interface"]))
    t_srf = last_time(surface)
    warped_srf = WarpByVector(Input=surface, Vectors=["POINTS", "displacement"], ScaleFactor=scale)
    # a second filter on the same data: a source has one representation per view, and the
    # nodes are drawn as spheres on top of the surface
    nodes_srf = WarpByVector(Input=surface, Vectors=["POINTS", "displacement"], ScaleFactor=scale)

    # 1. the deformed bodies coloured by the displacement magnitude
    view = new_view(t_vol)
    d = Show(warped, view)
    d.SetRepresentationType("Surface With Edges")
    d.EdgeColor = [0.15, 0.15, 0.15]
    lo, hi = point_range(warped, "displacement", "Magnitude", t_vol)
    colour([d], view, "displacement", "Magnitude", "displacement magnitude", lo, hi)
    title(view, "%s: displacement magnitude (t = %g, %s)" % (c["label"], t_vol, scale_text))
    camera(view, *c["body_view"], zoom=1.1)
    path = os.path.join(out_dir, "%s_displacement.png" % case)
    save(view, path)
    written.append(path)
    Delete(view)

    # 2. the slave surface coloured by the contact traction (pressure or line load), its nodes
    #    drawn as spheres in the same colours (the fields are nodal values)
    name, mode = c["traction"]
    view = new_view(t_srf)
    d = Show(warped_srf, view)
    d.SetRepresentationType("Surface With Edges")
    d.EdgeColor = [0.15, 0.15, 0.15]
    lo, hi = point_range(warped_srf, name, mode, t_srf)
    bar_title = ("%s magnitude" % name) if mode else name
    nodes = Show(nodes_srf, view)
    nodes.SetRepresentationType("Points")
    nodes.RenderPointsAsSpheres = 1
    nodes.PointSize = 10
    colour([d, nodes], view, name, mode, bar_title, min(0.0, lo), hi)
    title(view, "%s: %s on the slave surface (t = %g)" % (c["label"], bar_title, t_srf))
    camera(view, *c["surface_view"], zoom=1.2)
    path = os.path.join(out_dir, "%s_%s.png" % (case, name))
    save(view, path)
    written.append(path)
    Delete(view)

    # 3. the multiplier class of each slave node (1 surface, 2 line, 3 point)
    if c["multiplier_class"]:
        view = new_view(t_srf)
        base = Show(warped_srf, view)
        base.SetRepresentationType("Wireframe")
        base.ColorArrayName = ["POINTS", ""]
        base.AmbientColor = base.DiffuseColor = [0.3, 0.3, 0.3]
        nodes = Show(nodes_srf, view)
        nodes.SetRepresentationType("Points")
        nodes.RenderPointsAsSpheres = 1
        nodes.PointSize = 14
        ColorBy(nodes, ("POINTS", "multiplier_class"))
        lut = GetColorTransferFunction("multiplier_class")
        lut.InterpretValuesAsCategories = 1
        lut.Annotations = ["1", "1 surface", "2", "2 line", "3", "3 point"]
        lut.IndexedColors = [0.23, 0.30, 0.75, 0.20, 0.65, 0.25, 0.85, 0.15, 0.15]
        nodes.SetScalarBarVisibility(view, True)
        bar = GetScalarBar(lut, view)
        bar.Title = "multiplier_class"
        bar.ComponentTitle = ""
        bar.TitleColor = [0, 0, 0]
        bar.LabelColor = [0, 0, 0]
        bar.WindowLocation = "Any Location"
        bar.Position = [0.87, 0.3]
        title(view, "%s: multiplier class of the slave nodes" % c["label"])
        camera(view, *c["surface_view"], zoom=1.1)
        path = os.path.join(out_dir, "%s_multiplier_class.png" % case)
        save(view, path)
        written.append(path)
        Delete(view)

    for s in (nodes_srf, warped_srf, surface, warped, volume):
        Delete(s)
    return written


def montage(repo, cases):
    """The edge-contact formulations side by side (rows: displacement, traction)."""
    try:
        from PIL import Image
    except ImportError:
        print("render_contact: PIL not available, no montage (separate PNGs only)")
        return
    rows = []
    for case in cases:
        c = CASES[case]
        d = os.path.join(repo, c["folder"])
        rows.append([os.path.join(d, "%s_displacement.png" % case),
                     os.path.join(d, "%s_%s.png" % (case, c["traction"][0]))])
    if not all(os.path.exists(p) for r in rows for p in r):
        return
    w, h = SIZE[0] // 2, SIZE[1] // 2
    sheet = Image.new("RGB", (w * len(rows), 2 * h), "white")
    for i, (top, bottom) in enumerate(rows):
        for j, p in enumerate((top, bottom)):
            im = Image.open(p).convert("RGB").resize((w, h), Image.LANCZOS)
            sheet.paste(im, (i * w, j * h))
    path = os.path.join(repo, CASES[cases[0]]["folder"], "edge_contact_montage.png")
    sheet.save(path, optimize=True)
    print("render_contact: wrote", path)


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    runs, repo = argv[1], argv[2]
    cases = argv[3:] or list(CASES)
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        print("render_contact: unknown case(s) %s; known: %s" % (unknown, list(CASES)))
        return 2
    LoadPalette("WhiteBackground")
    for case in cases:
        render_case(case, runs, repo)
    if all(c in cases for c in EDGE_MONTAGE):
        montage(repo, EDGE_MONTAGE)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
