/// \brief `dump ID GROUP vtk N DIR/NAME_*.vtp [FIELD ...]`: one VTK XML PolyData file per dump,
/// written with the VTK library (appended raw binary, zlib-compressed), the particles as vertices
/// with point data (id, type, diameter, velocity, angular velocity, force, ...), the simulated
/// time and step as field data (TimeValue, STEP), and a ParaView collection NAME.pvd listing
/// every file with its time. Each .vtp and the .pvd are written to a temporary name and renamed,
/// so a file on disk is always complete, and the .pvd can be opened while the run goes on.
/// When a fluid_grid exists, each dump also writes the fluid as VTK XML ImageData
/// NAME_fluid_STEP.vti (cell data: velocity, pressure, void_fraction, particle_velocity,
/// exchange) listed in NAME_fluid.pvd (`dump_modify ID fluid no` turns this off).
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "output/dump.h"
#include "particles/atom_variables.h"
#include "script/interpreter.h"

namespace talus {
namespace {

namespace fs = std::filesystem;

/// The point-data arrays a vtk dump can write.
const std::vector<std::string>& vtk_fields() {
  static const std::vector<std::string> names{"id",       "type",  "diameter", "radius", "mass",  "density",
                                              "velocity", "omega", "force",    "torque", "frozen"};
  return names;
}

class DumpVtk : public Dump {
 public:
  explicit DumpVtk(DumpContext& c) : Dump(c.id, c.group, c.group_bit, c.every, c.file), in_(c.interpreter) {
    const std::string& name = file();
    if (name.find('*') == std::string::npos || name.find('*') != name.rfind('*'))
      throw ScriptError(
          "dump vtk needs one '*' in the file name (replaced by the step), e.g. out/particles_*.vtp");
    if (fs::path(name).filename().string().find('*') == std::string::npos)
      throw ScriptError("dump vtk: the '*' must be in the file name, not in a directory, got '" + name + "'");
    if (name.size() < 4 || name.substr(name.size() - 4) != ".vtp")
      throw ScriptError("dump vtk writes VTK XML PolyData: the file name must end in .vtp, got '" + name +
                        "'");
    // NAME_*.vtp -> NAME.pvd (the separator before '*' is dropped).
    std::string stem = name.substr(0, name.find('*'));
    while (!stem.empty() && (stem.back() == '_' || stem.back() == '.' || stem.back() == '-')) stem.pop_back();
    if (stem.empty() || stem.back() == '/') stem += "particles";
    collection_ = stem + ".pvd";
    fluid_stem_ = stem + "_fluid";
    fluid_collection_ = fluid_stem_ + ".pvd";
    set_fields(c.args);
    keep_earlier_entries(collection_, entries_, c.interpreter.simulation().time);
    keep_earlier_entries(fluid_collection_, fluid_entries_, c.interpreter.simulation().time);
  }

  bool modify(const std::string& keyword, Arguments& args) override {
    if (keyword == "precision") {
      single_ = args.keyword("vtk precision", {"single", "double"}) == "single";
    } else if (keyword == "frozen") {
      include_frozen_ = args.yes_no("frozen");
    } else if (keyword == "fluid") {
      write_fluid_ = args.yes_no("fluid");
    } else if (keyword == "compression") {
      compress_ = args.yes_no("compression");
    } else if (keyword == "fields") {
      set_fields(args);
    } else {
      return false;
    }
    return true;
  }

 protected:
  void write(const Simulation& sim) override {
    const ParticleStore& p = sim.particles;
    std::vector<std::size_t> chosen;
    for (std::size_t i = 0; i < p.size(); ++i)
      if ((p.mask[i] & group_bit()) && (include_frozen_ || !p.frozen[i])) chosen.push_back(i);
    const auto count = static_cast<vtkIdType>(chosen.size());

    vtkNew<vtkPolyData> data;
    vtkNew<vtkPoints> points;
    points->SetDataType(single_ ? VTK_FLOAT : VTK_DOUBLE);
    points->SetNumberOfPoints(count);
    vtkNew<vtkCellArray> vertices;
    vertices->AllocateExact(count, count);
    for (vtkIdType k = 0; k < count; ++k) {
      const Vec3& x = p.x[chosen[static_cast<std::size_t>(k)]];
      points->SetPoint(k, x.x, x.y, x.z);
      vertices->InsertNextCell(1, &k);
    }
    data->SetPoints(points);
    data->SetVerts(vertices);

    for (const auto& field : fields_) {
      if (field == "id") {
        vtkNew<vtkTypeInt64Array> ids;
        ids->SetName("id");
        ids->SetNumberOfTuples(count);
        for (vtkIdType k = 0; k < count; ++k) ids->SetValue(k, p.id[chosen[static_cast<std::size_t>(k)]]);
        data->GetPointData()->AddArray(ids);
      } else if (field == "type" || field == "frozen") {
        vtkNew<vtkIntArray> values;
        values->SetName(field.c_str());
        values->SetNumberOfTuples(count);
        for (vtkIdType k = 0; k < count; ++k) {
          const std::size_t i = chosen[static_cast<std::size_t>(k)];
          values->SetValue(k, field == "type" ? p.type[i] : p.frozen[i]);
        }
        data->GetPointData()->AddArray(values);
      } else if (field.rfind("v_", 0) == 0) {
        const std::vector<double> values = evaluate_atom_variable(in_, field.substr(2));
        vtkSmartPointer<vtkDataArray> array = new_real_array(field);
        array->SetNumberOfTuples(count);
        for (vtkIdType k = 0; k < count; ++k)
          array->SetComponent(k, 0, values[chosen[static_cast<std::size_t>(k)]]);
        data->GetPointData()->AddArray(array);
      } else {
        add_real_array(data, field, chosen, p);
      }
    }
    vtkNew<vtkDoubleArray> time;
    time->SetName("TimeValue");
    time->InsertNextValue(sim.time);
    data->GetFieldData()->AddArray(time);
    vtkNew<vtkTypeInt64Array> step;
    step->SetName("STEP");
    step->InsertNextValue(sim.step);
    data->GetFieldData()->AddArray(step);

    const std::string target = file_for_step(sim.step);
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(data);
    write_atomically(writer, target);
    entries_.push_back({sim.time, fs::path(target).filename().string(), sim.step});
    write_collection(collection_, entries_, target);
    if (sim.fluid && write_fluid_) write_fluid(sim);
  }

 private:
  struct Entry {
    double time;
    std::string file;
    long long step;
  };

  /// The fluid grid as ImageData with cell data, and its collection.
  void write_fluid(const Simulation& sim) {
    const FluidSnapshot s = sim.fluid->snapshot();
    vtkNew<vtkImageData> image;
    image->SetDimensions(s.cells[0] + 1, s.cells[1] + 1, s.cells[2] + 1);
    image->SetOrigin(s.origin.x, s.origin.y, s.origin.z);
    image->SetSpacing(s.cell, s.cell, s.cell);
    const auto count = static_cast<vtkIdType>(s.pressure.size());
    auto add_vector = [&](const char* name, const std::vector<Vec3>& values) {
      vtkSmartPointer<vtkDataArray> array = new_real_array(name);
      array->SetNumberOfComponents(3);
      array->SetNumberOfTuples(count);
      for (vtkIdType k = 0; k < count; ++k) {
        const Vec3& v = values[static_cast<std::size_t>(k)];
        array->SetComponent(k, 0, v.x);
        array->SetComponent(k, 1, v.y);
        array->SetComponent(k, 2, v.z);
      }
      image->GetCellData()->AddArray(array);
    };
    auto add_scalar = [&](const char* name, const std::vector<double>& values) {
      vtkSmartPointer<vtkDataArray> array = new_real_array(name);
      array->SetNumberOfTuples(count);
      for (vtkIdType k = 0; k < count; ++k) array->SetComponent(k, 0, values[static_cast<std::size_t>(k)]);
      image->GetCellData()->AddArray(array);
    };
    add_vector("velocity", s.velocity);
    add_scalar("pressure", s.pressure);
    add_scalar("void_fraction", s.void_fraction);
    add_vector("particle_velocity", s.particle_velocity);
    add_scalar("exchange", s.exchange);
    vtkNew<vtkDoubleArray> time;
    time->SetName("TimeValue");
    time->InsertNextValue(sim.time);
    image->GetFieldData()->AddArray(time);
    const std::string target = fluid_stem_ + "_" + std::to_string(sim.step) + ".vti";
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(image);
    write_atomically(writer, target);
    fluid_entries_.push_back({sim.time, fs::path(target).filename().string(), sim.step});
    write_collection(fluid_collection_, fluid_entries_, target);
  }

  /// Writes `target` through a temporary name (appended binary, zlib unless compression no).
  void write_atomically(vtkXMLWriter* writer, const std::string& target) const {
    const std::string temporary = target + ".tmp";
    writer->SetFileName(temporary.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    if (compress_)
      writer->SetCompressorTypeToZLib();
    else
      writer->SetCompressorTypeToNone();
    const fs::path directory = fs::path(target).parent_path();
    if (!directory.empty() && !fs::is_directory(directory))
      throw ScriptError("dump vtk: cannot write '" + target + "': the directory '" + directory.string() +
                        "' does not exist");
    // VTK's own messages are silenced while writing: the error below says what failed.
    const int warnings = vtkObject::GetGlobalWarningDisplay();
    vtkObject::GlobalWarningDisplayOff();
    const bool written = writer->Write() == 1 && writer->GetErrorCode() == 0;
    vtkObject::SetGlobalWarningDisplay(warnings);
    if (!written) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw ScriptError("dump vtk: cannot write '" + target + "' (does its directory exist?)");
    }
    rename_or_throw(temporary, target);
  }

  /// A collection already on disk (a run continued from a restart file, with the same dump)
  /// keeps the files it lists that still exist and come before the current time, so that
  /// ParaView sees the whole series.
  static void keep_earlier_entries(const std::string& collection, std::vector<Entry>& entries, double now) {
    std::ifstream in(collection);
    if (!in) return;
    const fs::path directory = fs::path(collection).parent_path();
    std::string line;
    while (std::getline(in, line)) {
      const auto time_at = line.find("timestep=\""), file_at = line.find("file=\"");
      if (time_at == std::string::npos || file_at == std::string::npos) continue;
      const auto time_end = line.find('"', time_at + 10), file_end = line.find('"', file_at + 6);
      if (time_end == std::string::npos || file_end == std::string::npos) continue;
      const auto time = parse_double(line.substr(time_at + 10, time_end - time_at - 10));
      const std::string file = line.substr(file_at + 6, file_end - file_at - 6);
      if (!time || !(*time < now) || file.find_first_of("&<>\"'") != std::string::npos) continue;
      if (!fs::exists(directory / file)) continue;
      entries.push_back({*time, file, -1});
    }
  }

  void set_fields(Arguments& args) {
    std::vector<std::string> chosen;
    while (!args.done()) {
      const std::string name = args.word("vtk field");
      for (const auto& earlier : chosen)
        if (earlier == name) throw ScriptError("dump vtk field '" + name + "' is listed twice");
      if (name.rfind("v_", 0) == 0) {
        check_atom_variable(in_, name.substr(2));
        chosen.push_back(name);
        continue;
      }
      bool known = false;
      for (const auto& field : vtk_fields()) known = known || field == name;
      if (!known)
        throw ScriptError(unknown_name_message("dump vtk field", name, vtk_fields()) +
                          ", or v_NAME (atom-style variable)");
      chosen.push_back(name);
    }
    fields_ = chosen.empty()
                  ? std::vector<std::string>{"id", "type", "diameter", "velocity", "omega", "force"}
                  : chosen;
  }

  /// A real-valued array (one or three components) in the chosen precision.
  void add_real_array(vtkPolyData* data, const std::string& field, const std::vector<std::size_t>& chosen,
                      const ParticleStore& p) const {
    const std::vector<Vec3>* vector = field == "velocity" ? &p.v
                                      : field == "omega"  ? &p.omega
                                      : field == "force"  ? &p.f
                                      : field == "torque" ? &p.torque
                                                          : nullptr;
    vtkSmartPointer<vtkDataArray> array = new_real_array(field);
    array->SetNumberOfComponents(vector != nullptr ? 3 : 1);
    array->SetNumberOfTuples(static_cast<vtkIdType>(chosen.size()));
    for (std::size_t k = 0; k < chosen.size(); ++k) {
      const std::size_t i = chosen[k];
      const auto row = static_cast<vtkIdType>(k);
      if (vector != nullptr) {
        const Vec3& v = (*vector)[i];
        array->SetComponent(row, 0, v.x);
        array->SetComponent(row, 1, v.y);
        array->SetComponent(row, 2, v.z);
      } else {
        const double value = field == "diameter" ? 2.0 * p.radius[i]
                             : field == "radius" ? p.radius[i]
                             : field == "mass"   ? p.mass[i]
                                                 : p.density[i];
        array->SetComponent(row, 0, value);
      }
    }
    data->GetPointData()->AddArray(array);
  }

  /// An empty real array named `name` in the chosen precision.
  vtkSmartPointer<vtkDataArray> new_real_array(const std::string& name) const {
    vtkSmartPointer<vtkDataArray> array;
    if (single_)
      array = vtkSmartPointer<vtkFloatArray>::New();
    else
      array = vtkSmartPointer<vtkDoubleArray>::New();
    array->SetName(name.c_str());
    return array;
  }

  /// `text` with the five XML special characters escaped (for attribute values).
  static std::string xml_escaped(const std::string& text) {
    std::string escaped;
    for (const char c : text) {
      switch (c) {
        case '&': escaped += "&amp;"; break;
        case '<': escaped += "&lt;"; break;
        case '>': escaped += "&gt;"; break;
        case '"': escaped += "&quot;"; break;
        case '\'': escaped += "&apos;"; break;
        default: escaped += c;
      }
    }
    return escaped;
  }

  static void rename_or_throw(const std::string& from, const std::string& to) {
    std::error_code error;
    fs::rename(from, to, error);
    if (error)
      throw ScriptError("dump vtk: cannot rename '" + from + "' to '" + to + "': " + error.message());
  }

  /// The ParaView collection: every file written so far with its simulated time.
  static void write_collection(const std::string& collection, const std::vector<Entry>& entries,
                               const std::string& last_file) {
    const std::string temporary = collection + ".tmp";
    {
      std::ofstream out(temporary);
      if (!out) throw ScriptError("dump vtk: cannot write '" + collection + "'");
      // The .vtp files are named relative to the .pvd, which ParaView expects in the same directory.
      const fs::path relative =
          fs::path(last_file).parent_path().lexically_relative(fs::path(collection).parent_path());
      out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
             "byte_order=\"LittleEndian\">\n"
             "  <Collection>\n";
      char time[64];
      for (const auto& entry : entries) {
        std::snprintf(time, sizeof time, "%.17g", entry.time);
        const fs::path name =
            relative.empty() || relative == "." ? fs::path(entry.file) : relative / entry.file;
        out << "    <DataSet timestep=\"" << time << "\" group=\"\" part=\"0\" file=\""
            << xml_escaped(name.string()) << "\"/>\n";
      }
      out << "  </Collection>\n</VTKFile>\n";
      out.flush();
      if (!out) throw ScriptError("dump vtk: writing '" + collection + "' failed");
    }
    rename_or_throw(temporary, collection);
  }

  Interpreter& in_;
  std::vector<std::string> fields_;
  std::string collection_, fluid_stem_, fluid_collection_;
  std::vector<Entry> entries_, fluid_entries_;
  bool single_ = false, include_frozen_ = true, compress_ = true, write_fluid_ = true;
};

}  // namespace

std::unique_ptr<Dump> make_dump_vtk(DumpContext& context) {
  return std::make_unique<DumpVtk>(context);
}

}  // namespace talus
