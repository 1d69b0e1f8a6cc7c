# Renders one snapshot of a collapse as the paper's Figs. 2 and 3: the grains coloured by their
# speed, seen across the periodic width, and, under water, the fluid velocity of the slice at
# mid-width as arrows. Run with ParaView's pvpython (xvfb-run when there is no display):
#   pvpython tools/render_snapshot.py post/collapse_100000.vtp [post/collapse_fluid_100000.vti] out.png
# Options after the files: --width PIXELS (default 1400), --speed MAX (colour scale in m/s,
# default: the largest grain speed), --arrows SCALE (arrow length per m/s, default 0.05 m).
import argparse

from paraview.simple import (CellDatatoPointData, ColorBy, CreateView, GetColorTransferFunction, Glyph,
                             Render, SaveScreenshot, Show, Slice, XMLImageDataReader, XMLPolyDataReader)

parser = argparse.ArgumentParser(description="Render a collapse snapshot (grains by speed, fluid arrows).")
parser.add_argument("files", nargs="+", help="grains .vtp, optional fluid .vti, output .png")
parser.add_argument("--width", type=int, default=1400)
parser.add_argument("--speed", type=float, default=0.0)
parser.add_argument("--arrows", type=float, default=0.05)
args = parser.parse_args()
if len(args.files) not in (2, 3):
    parser.error("give GRAINS.vtp [FLUID.vti] OUT.png")
grains_file, png = args.files[0], args.files[-1]
fluid_file = args.files[1] if len(args.files) == 3 else None

grains = XMLPolyDataReader(FileName=[grains_file])
grains.UpdatePipeline()
bounds = list(grains.GetDataInformation().GetBounds())
view = CreateView("RenderView")
height = args.width // 2
view.ViewSize = [args.width, height]
view.OrientationAxesVisibility = 0

spheres = Glyph(Input=grains, GlyphType="Sphere")
spheres.ScaleArray = ["POINTS", "diameter"]
spheres.ScaleFactor = 1.0
spheres.GlyphMode = "All Points"
shown = Show(spheres, view)
ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
speed = GetColorTransferFunction("velocity")
speed.ApplyPreset("Viridis (matplotlib)", True)
top = args.speed if args.speed > 0 else max(grains.PointData["velocity"].GetRange(-1)[1], 1e-6)
speed.RescaleTransferFunction(0.0, top)
shown.SetScalarBarVisibility(view, True)

if fluid_file:
    fluid = XMLImageDataReader(FileName=[fluid_file])
    fluid.UpdatePipeline()
    bounds = list(fluid.GetDataInformation().GetBounds())
    points = CellDatatoPointData(Input=fluid)
    cut = Slice(Input=points)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = [0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[4] + bounds[5])]
    cut.SliceType.Normal = [0, 0, 1]
    arrows = Glyph(Input=cut, GlyphType="Arrow")
    arrows.OrientationArray = ["POINTS", "velocity"]
    arrows.ScaleArray = ["POINTS", "velocity"]
    arrows.ScaleFactor = args.arrows
    drawn = Show(arrows, view)
    drawn.ColorArrayName = ["POINTS", ""]
    drawn.DiffuseColor = [0.1, 0.1, 0.1]

# Looking along the periodic width (z), the spreading direction across the picture (after a
# first render, which resets the camera).
Render(view)
centre = [0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[4] + bounds[5])]
view.CameraFocalPoint = centre
view.CameraPosition = [centre[0], centre[1], centre[2] + 10 * (bounds[1] - bounds[0])]
view.CameraViewUp = [0, 1, 0]
view.CameraParallelProjection = 1
view.CameraParallelScale = 0.55 * max(bounds[3] - bounds[2], (bounds[1] - bounds[0]) * height / args.width)
view.CenterOfRotation = centre
Render(view)
SaveScreenshot(png, view, ImageResolution=[args.width, height])
print("PNG", png)
