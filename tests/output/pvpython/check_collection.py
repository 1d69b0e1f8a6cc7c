# ParaView check of a dump vtk collection (run by tests/output/test_paraview.cpp through
# ../shared/tools/pvpython): opens the .pvd with ParaView's PVD reader, prints the number of
# time steps, the points and arrays of the last step, and renders it coloured by speed to a PNG.
#   pvpython check_collection.py FILE.pvd OUT.png
import sys

from paraview.simple import ColorBy, CreateView, PVDReader, SaveScreenshot, Show

pvd, png = sys.argv[1], sys.argv[2]
reader = PVDReader(FileName=pvd)
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
print("TIMESTEPS", len(times), " ".join("%.9g" % t for t in times))
reader.UpdatePipeline(times[-1])
print("POINTS", reader.GetDataInformation().GetNumberOfPoints())
print("ARRAYS", ",".join(sorted(reader.PointData.keys())))
speed = reader.PointData["velocity"].GetRange(-1)
print("SPEED", "%.9g %.9g" % speed)
view = CreateView("RenderView")
view.ViewSize = [640, 480]
view.ViewTime = times[-1]
display = Show(reader, view)
display.SetRepresentationType("Points")
display.PointSize = 6
ColorBy(display, ("POINTS", "velocity", "Magnitude"))
view.ResetCamera()
SaveScreenshot(png, view, ImageResolution=[640, 480])
print("PNG", png)
