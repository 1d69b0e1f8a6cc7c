/// \brief `read_data FILE` and `write_data FILE` in the LAMMPS data format for atom style
/// sphere/granular: a header (N atoms, N atom types, lo hi xlo xhi ...), an Atoms section with
/// `id type diameter density x y z [ix iy iz]`, and an optional Velocities section with
/// `id vx vy vz wx wy wz`.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "core/error.h"
#include "core/simulation.h"
#include "core/strings.h"
#include "particles/particle_commands.h"
#include "script/interpreter.h"

namespace talus {
namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::string text = line.substr(0, line.find('#'));
  std::istringstream stream(text);
  std::vector<std::string> words;
  for (std::string word; stream >> word;) words.push_back(word);
  return words;
}

void read_data(Interpreter& in, Arguments& args) {
  Simulation& sim = in.simulation();
  const std::string path = args.word("data file name");
  args.finish();
  in.require_unsafe("read_data");
  std::ifstream file(path);
  if (!file) throw ScriptError("cannot open data file '" + path + "'");
  int line_number = 0;
  std::string line;
  auto fail = [&](const std::string& what) -> void {
    throw ScriptError("data file " + path + ":" + std::to_string(line_number) + ": " + what);
  };
  auto number = [&](const std::string& word, const char* what) {
    const auto value = parse_double(word);
    if (!value) fail(std::string(what) + " must be a number, got '" + word + "'");
    return *value;
  };
  auto integer = [&](const std::string& word, const char* what) {
    const auto value = parse_integer(word);
    if (!value) fail(std::string(what) + " must be an integer, got '" + word + "'");
    return *value;
  };

  std::getline(file, line);  // the first line is a title
  ++line_number;
  long long atoms = -1;
  int ntypes = -1;
  Vec3 lo, hi;
  int bounds_seen = 0;
  std::string section;
  while (std::getline(file, line)) {
    ++line_number;
    const auto words = tokens(line);
    if (words.empty()) continue;
    if (words.size() >= 2 && words[1] == "atoms")
      atoms = integer(words[0], "atom count");
    else if (words.size() >= 3 && words[1] == "atom" && words[2] == "types")
      ntypes = static_cast<int>(integer(words[0], "atom type count"));
    else if (words.size() >= 4 && (words[2] == "xlo" || words[2] == "ylo" || words[2] == "zlo")) {
      const int d = words[2][0] - 'x';
      lo[d] = number(words[0], "box lower bound");
      hi[d] = number(words[1], "box upper bound");
      ++bounds_seen;
    } else if (words[0] == "Atoms" || words[0] == "Velocities") {
      section = words[0];
      break;
    } else {
      fail("unknown header line '" + line + "'");
    }
  }
  if (atoms < 0) fail("the header does not give 'N atoms'");
  if (ntypes < 1) fail("the header does not give 'N atom types'");
  if (bounds_seen != 3) fail("the header must give xlo xhi, ylo yhi and zlo zhi");
  if (section != "Atoms") fail("the Atoms section must come first");
  if (!sim.domain.created)
    set_box(sim, lo, hi, ntypes);
  else if (ntypes > sim.domain.ntypes)
    fail("more atom types than the existing box has");

  ParticleStore& p = sim.particles;
  const std::size_t first = p.size();
  long long read = 0;
  std::unordered_set<long long> ids(p.id.begin(), p.id.end());
  while (read < atoms && std::getline(file, line)) {
    ++line_number;
    const auto w = tokens(line);
    if (w.empty()) continue;
    if (w.size() != 7 && w.size() != 10)
      fail("an Atoms line needs id type diameter density x y z [ix iy iz], got " + std::to_string(w.size()) +
           " values");
    const long long id = integer(w[0], "atom id");
    const long long type = integer(w[1], "atom type");
    if (id < 1) fail("atom id must be >= 1");
    if (type < 1 || type > ntypes)
      fail("atom type " + w[1] + " is out of range 1.." + std::to_string(ntypes));
    const double diameter = number(w[2], "diameter");
    const double density = number(w[3], "density");
    if (!(diameter > 0.0) || !(density > 0.0)) fail("diameter and density must be > 0");
    Vec3 x{number(w[4], "x"), number(w[5], "y"), number(w[6], "z")};
    if (w.size() == 10)
      for (int d = 0; d < 3; ++d)
        x[d] += static_cast<double>(integer(w[7 + d], "image flag")) * sim.domain.length(d);
    if (!ids.insert(id).second) fail("atom id " + w[0] + " is used twice (or is already in use)");
    p.add(id, static_cast<int>(type), diameter, density, x);
    ++read;
  }
  if (read != atoms)
    fail("the Atoms section ends after " + std::to_string(read) + " of " + std::to_string(atoms) + " atoms");
  // Optional sections.
  while (std::getline(file, line)) {
    ++line_number;
    const auto words = tokens(line);
    if (words.empty()) continue;
    if (words[0] != "Velocities")
      fail("unknown section '" + words[0] + "' (Talus reads Atoms and Velocities)");
    long long count = 0;
    while (count < atoms && std::getline(file, line)) {
      ++line_number;
      const auto w = tokens(line);
      if (w.empty()) continue;
      if (w.size() != 7) fail("a Velocities line needs id vx vy vz wx wy wz");
      const long long index = p.local_index(integer(w[0], "atom id"));
      if (index < static_cast<long long>(first))
        fail("Velocities names atom " + w[0] + ", which the Atoms section lacks");
      p.v[index] = Vec3{number(w[1], "vx"), number(w[2], "vy"), number(w[3], "vz")};
      p.omega[index] = Vec3{number(w[4], "wx"), number(w[5], "wy"), number(w[6], "wz")};
      ++count;
    }
    if (count != atoms)
      fail("the Velocities section has " + std::to_string(count) + " of " + std::to_string(atoms) + " lines");
  }
  in.output().print("Read " + std::to_string(read) + " particles of " + std::to_string(ntypes) +
                    " types from " + path + "\n");
}

void write_data(Interpreter& in, Arguments& args) {
  const Simulation& sim = in.simulation();
  sim.require_box("write_data");
  const std::string path = args.word("data file name");
  args.finish();
  in.require_unsafe("write_data");
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary);
    if (!file) throw ScriptError("cannot open '" + path + "' for writing");
    const ParticleStore& p = sim.particles;
    file << "Talus data file (atom style sphere), step " << sim.step << "\n\n";
    file << p.size() << " atoms\n" << sim.domain.ntypes << " atom types\n\n";
    char line[512];
    const char* names[] = {"x", "y", "z"};
    for (int d = 0; d < 3; ++d) {
      std::snprintf(line, sizeof line, "%.17g %.17g %slo %shi\n", sim.domain.lo[d], sim.domain.hi[d],
                    names[d], names[d]);
      file << line;
    }
    file << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      std::snprintf(line, sizeof line, "%lld %d %.17g %.17g %.17g %.17g %.17g\n",
                    static_cast<long long>(p.id[i]), p.type[i], 2.0 * p.radius[i], p.density[i], p.x[i].x,
                    p.x[i].y, p.x[i].z);
      file << line;
    }
    file << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      std::snprintf(line, sizeof line, "%lld %.17g %.17g %.17g %.17g %.17g %.17g\n",
                    static_cast<long long>(p.id[i]), p.v[i].x, p.v[i].y, p.v[i].z, p.omega[i].x, p.omega[i].y,
                    p.omega[i].z);
      file << line;
    }
    if (!file.flush()) throw ScriptError("writing '" + path + "' failed");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    throw ScriptError("cannot rename '" + temporary + "' to '" + path + "'");
}

}  // namespace

void register_data_commands(Interpreter& interpreter) {
  interpreter.add_command("read_data", read_data);
  interpreter.add_command("write_data", write_data, Interpreter::Effect::KeepsState);
}

}  // namespace talus
