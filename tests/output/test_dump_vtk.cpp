// dump vtk: every file read back with VTK's own reader matches the particles; the .pvd
// collection lists every file with its time; precision, frozen and fields of dump_modify.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/simulation.h"
#include "support/dem_fixture.h"
#include "support/files.h"

namespace talus {
namespace {

using ::testing::HasSubstr;
using testing::ScriptRunner;
namespace fs = std::filesystem;

// Six grains falling onto a frozen one under gravity, in contact, so forces are non-zero.
std::string falling_grains(const fs::path& dir, const std::string& dump_extra = "") {
  std::string script = testing::glass_preamble("0 0.01 0 0.01 0 0.004", "f f p", 0.5, 0.5);
  for (int k = 0; k < 6; ++k)
    script += "create_particles 1 single " + std::to_string(0.002 + 0.00105 * k) +
              " 0.0006 0.001 diameter constant 0.001 density 2650\n";
  script += "create_particles 1 single 0.005 0.0016 0.001 diameter constant 0.0012 density 2650\n";
  script +=
      "set atom 1 vx 0.1 omega 0 0 3\ngroup base id 1\nfix glue base freeze\n"
      "fix g all gravity 9.81 vector 0 -1 0\nfix floor all wall/gran yplane 0 type 1\n"
      "fix move all nve/sphere\ntimestep 1e-6\n";
  script += "dump d all vtk 50 " + (dir / "grains_*.vtp").string() + "\n" + dump_extra;
  return script + "run 200\n";
}

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& file) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0u) << file;
  vtkSmartPointer<vtkPolyData> data = reader->GetOutput();
  return data;
}

TEST(DumpVtk, FilesReadBackWithVtkMatchTheParticles) {
  const fs::path dir = testing::fresh_dir("vtk_match");
  ScriptRunner runner;
  runner.run(falling_grains(dir));
  const Simulation& sim = runner.interpreter().simulation();
  for (long long step : {0, 50, 100, 150, 200})
    EXPECT_TRUE(fs::exists(dir / ("grains_" + std::to_string(step) + ".vtp"))) << step;
  EXPECT_FALSE(fs::exists(dir / "grains_200.vtp.tmp"));
  const auto data = read_vtp(dir / "grains_200.vtp");
  ASSERT_EQ(data->GetNumberOfPoints(), 7);
  EXPECT_EQ(data->GetNumberOfVerts(), 7);
  vtkPointData* point_data = data->GetPointData();
  for (const char* name : {"id", "type", "diameter", "velocity", "omega", "force"})
    ASSERT_NE(point_data->GetArray(name), nullptr) << name;
  EXPECT_EQ(point_data->GetArray("velocity")->GetNumberOfComponents(), 3);
  EXPECT_EQ(point_data->GetArray("velocity")->GetDataType(), VTK_DOUBLE);
  double any_force = 0.0;
  for (vtkIdType k = 0; k < 7; ++k) {
    const auto id = static_cast<long long>(point_data->GetArray("id")->GetTuple1(k));
    const std::size_t i = testing::index_of(sim, id);
    double x[3];
    data->GetPoint(k, x);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(x[d], sim.particles.x[i][d]);  // double precision: exact
      EXPECT_EQ(point_data->GetArray("velocity")->GetComponent(k, d), sim.particles.v[i][d]);
      EXPECT_EQ(point_data->GetArray("omega")->GetComponent(k, d), sim.particles.omega[i][d]);
      EXPECT_EQ(point_data->GetArray("force")->GetComponent(k, d), sim.particles.f[i][d]);
      any_force = std::max(any_force, std::fabs(sim.particles.f[i][d]));
    }
    EXPECT_EQ(point_data->GetArray("diameter")->GetTuple1(k), 2.0 * sim.particles.radius[i]);
    EXPECT_EQ(point_data->GetArray("type")->GetTuple1(k), sim.particles.type[i]);
  }
  EXPECT_GT(any_force, 0.0);
  EXPECT_DOUBLE_EQ(data->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), sim.time);
  EXPECT_EQ(data->GetFieldData()->GetArray("STEP")->GetTuple1(0), 200.0);
  fs::remove_all(dir);
}

// The collection lists the five files in order with their simulated times.
TEST(DumpVtk, CollectionListsEveryFileWithItsTime) {
  const fs::path dir = testing::fresh_dir("vtk_pvd");
  ScriptRunner runner;
  runner.run(falling_grains(dir));
  std::ifstream in(dir / "grains.pvd");
  std::stringstream text;
  text << in.rdbuf();
  const std::string pvd = text.str();
  const std::regex entry(R"re(<DataSet timestep="([^"]+)" group="" part="0" file="([^"]+)"/>)re");
  std::vector<std::pair<double, std::string>> entries;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it)
    entries.emplace_back(std::stod((*it)[1]), (*it)[2]);
  ASSERT_EQ(entries.size(), 5u) << pvd;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    EXPECT_NEAR(entries[k].first, 50e-6 * k, 1e-15);
    EXPECT_EQ(entries[k].second, "grains_" + std::to_string(50 * k) + ".vtp");
    EXPECT_TRUE(fs::exists(dir / entries[k].second));
  }
  EXPECT_THAT(pvd, HasSubstr("<VTKFile type=\"Collection\""));
  fs::remove_all(dir);
}

TEST(DumpVtk, ModifyPrecisionFrozenAndFields) {
  const fs::path dir = testing::fresh_dir("vtk_modify");
  ScriptRunner runner;
  runner.run(falling_grains(dir, "dump_modify d precision single frozen no fields id torque\n"));
  const auto data = read_vtp(dir / "grains_100.vtp");
  EXPECT_EQ(data->GetNumberOfPoints(), 6);  // the frozen grain is left out
  EXPECT_EQ(data->GetPoints()->GetDataType(), VTK_FLOAT);
  EXPECT_EQ(data->GetPointData()->GetNumberOfArrays(), 2);
  ASSERT_NE(data->GetPointData()->GetArray("torque"), nullptr);
  EXPECT_EQ(data->GetPointData()->GetArray("torque")->GetDataType(), VTK_FLOAT);
  EXPECT_EQ(data->GetPointData()->GetArray("velocity"), nullptr);
  fs::remove_all(dir);
}

// An atom-style variable as a point-data array (and as a column of dump custom).
TEST(DumpVtk, AtomStyleVariablesAreFields) {
  const fs::path dir = testing::fresh_dir("vtk_atomvar");
  ScriptRunner runner;
  const std::string custom = (dir / "grains.dump").string();
  runner.run(falling_grains(dir,
                            "variable speed atom sqrt(vx*vx+vy*vy+vz*vz)\nvariable up atom y-radius\n"
                            "dump_modify d fields id v_speed v_up\ndump c all custom 200 " +
                                custom + " id v_speed\ndump_modify c precision 17\n"));
  const Simulation& sim = runner.interpreter().simulation();
  const auto data = read_vtp(dir / "grains_200.vtp");
  vtkDataArray* speed = data->GetPointData()->GetArray("v_speed");
  vtkDataArray* up = data->GetPointData()->GetArray("v_up");
  ASSERT_NE(speed, nullptr);
  ASSERT_NE(up, nullptr);
  for (vtkIdType k = 0; k < data->GetNumberOfPoints(); ++k) {
    const std::size_t i =
        testing::index_of(sim, static_cast<long long>(data->GetPointData()->GetArray("id")->GetTuple1(k)));
    EXPECT_DOUBLE_EQ(speed->GetTuple1(k), norm(sim.particles.v[i]));
    EXPECT_DOUBLE_EQ(up->GetTuple1(k), sim.particles.x[i].y - sim.particles.radius[i]);
  }
  std::ifstream in(custom);
  std::string line, last;
  while (std::getline(in, line)) last = line;
  std::istringstream row(last);
  long long id = 0;
  double value = 0.0;
  row >> id >> value;
  EXPECT_DOUBLE_EQ(value, norm(sim.particles.v[testing::index_of(sim, id)]));
  EXPECT_THAT(runner.error_of("print \"${speed}\"\n"), HasSubstr("has one value per particle"));
  EXPECT_THAT(runner.error_of("variable bad equal x+1\nprint \"$(v_bad)\"\n"),
              HasSubstr("'x' is a per-particle value"));
  EXPECT_THAT(runner.error_of("dump e all vtk 10 e_*.vtp v_nope\n"), HasSubstr("no variable named 'nope'"));
  EXPECT_THAT(runner.error_of("variable s string abc\ndump e all vtk 10 e_*.vtp v_s\n"),
              HasSubstr("needs an atom-style variable"));
  fs::remove_all(dir);
}

// With a fluid_grid, each dump also writes the fluid cells as ImageData with its collection;
// read back, the grid and the pressure and velocity match the solver's fields to the bit.
TEST(DumpVtk, FluidFieldsAreWrittenAsImageData) {
  const fs::path dir = testing::fresh_dir("dump_vtk_fluid");
  ScriptRunner runner;
  runner.run(
      "atom_style sphere\nboundary p f f\nregion box block 0 0.004 0 0.006 0 0.008\ncreate_box 1 box\n"
      "create_particles 1 single 0.002 0.003 0.006 diameter constant 0.001 density 2650\n"
      "fix g all gravity 9.81 vector 0 0 -1\nfix move all nve/sphere\ntimestep 1e-5\nthermo 0\n"
      "fluid_grid uniform cell 0.002\nfix cfd all fluid/couple\n"
      "dump d all vtk 100 " +
      (dir / "tank_*.vtp").string() + "\nrun 300\n");
  const std::string collection = testing::slurp(dir / "tank_fluid.pvd");
  for (int step : {0, 100, 200, 300})
    EXPECT_THAT(collection, HasSubstr("tank_fluid_" + std::to_string(step) + ".vti"));
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName((dir / "tank_fluid_300.vti").string().c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 3);
  EXPECT_EQ(dims[1], 4);
  EXPECT_EQ(dims[2], 5);
  const FluidSnapshot s = runner.interpreter().simulation().fluid->snapshot();
  vtkDataArray* pressure = image->GetCellData()->GetArray("pressure");
  vtkDataArray* velocity = image->GetCellData()->GetArray("velocity");
  ASSERT_NE(pressure, nullptr);
  ASSERT_NE(velocity, nullptr);
  for (const char* name : {"void_fraction", "particle_velocity", "exchange"})
    EXPECT_NE(image->GetCellData()->GetArray(name), nullptr) << name;
  ASSERT_EQ(pressure->GetNumberOfTuples(), 24);
  double fastest = 0.0;
  for (vtkIdType k = 0; k < 24; ++k) {
    EXPECT_EQ(pressure->GetComponent(k, 0), s.pressure[static_cast<std::size_t>(k)]);
    EXPECT_EQ(velocity->GetComponent(k, 2), s.velocity[static_cast<std::size_t>(k)].z);
    fastest = std::max(fastest, std::abs(velocity->GetComponent(k, 2)));
  }
  EXPECT_GT(fastest, 0.0);  // the falling grain drags the water
}

TEST(DumpVtk, ErrorsNameTheProblem) {
  ScriptRunner runner;
  runner.run(testing::glass_preamble("0 0.01 0 0.01 0 0.004", "f f p", 0.5, 0.5));
  EXPECT_THAT(runner.error_of("dump d all vtk 10 out.vtp\n"), HasSubstr("needs one '*'"));
  EXPECT_THAT(runner.error_of("dump d all vtk 10 out_*.vtk\n"), HasSubstr("must end in .vtp"));
  EXPECT_THAT(runner.error_of("dump d all vtk 10 out_*.vtp velocty\n"), HasSubstr("did you mean 'velocity'"));
  EXPECT_THAT(runner.error_of("dump d all vtk 10 /no/such/dir/p_*.vtp\nrun 0\n"),
              HasSubstr("cannot write '/no/such/dir/p_0.vtp': the directory '/no/such/dir' does not exist"));
  runner.run("undump d\ndump e all vtk 10 p_*.vtp\n");
  EXPECT_THAT(runner.error_of("dump_modify e precision half\n"), HasSubstr("single, double"));
  EXPECT_THAT(runner.error_of("dump_modify e colour red\n"), HasSubstr("not known for dump e"));
}

}  // namespace
}  // namespace talus
