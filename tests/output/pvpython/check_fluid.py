# ParaView check of the fluid collection a dump vtk writes beside the particles (run by
# tests/output/test_paraview.cpp through ../shared/tools/pvpython): opens NAME_fluid.pvd with
# ParaView's PVD reader, prints the time steps, the cells and cell arrays of the last step and
# the range of the fluid speed, and renders a mid-width slice of the velocity with arrows to a PNG.
#   pvpython check_fluid.py NAME_fluid.pvd OUT.png
import sys

from paraview.simple import (CellDatatoPointData, ColorBy, CreateView, Glyph, PVDReader, SaveScreenshot,
                             Show, Slice)

pvd, png = sys.argv[1], sys.argv[2]
reader = PVDReader(FileName=pvd)
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
print("TIMESTEPS", len(times), " ".join("%.9g" % t for t in times))
reader.UpdatePipeline(times[-1])
info = reader.GetDataInformation()
print("CELLS", info.GetNumberOfCells())
print("ARRAYS", ",".join(sorted(reader.CellData.keys())))
print("SPEED", "%.9g %.9g" % reader.CellData["velocity"].GetRange(-1))
print("PRESSURE", "%.9g %.9g" % reader.CellData["pressure"].GetRange(0))
bounds = info.GetBounds()
points = CellDatatoPointData(Input=reader)
cut = Slice(Input=points)
cut.SliceType = "Plane"
cut.SliceType.Origin = [0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[4] + bounds[5])]
cut.SliceType.Normal = [0, 1, 0]
view = CreateView("RenderView")
view.ViewSize = [640, 480]
view.ViewTime = times[-1]
shown = Show(cut, view)
ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
arrows = Glyph(Input=cut, GlyphType="Arrow")
arrows.OrientationArray = ["POINTS", "velocity"]
arrows.ScaleArray = ["POINTS", "velocity"]
Show(arrows, view)
view.ResetCamera()
SaveScreenshot(png, view, ImageResolution=[640, 480])
print("PNG", png)
